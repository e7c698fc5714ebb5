//! One environment: a robot drawn from the spec, its state, the task, and the observation.
//!
//! The observation is float32, padded to the spec's joint slots whatever the robot has, laid out by
//! [`ObsLayout`] (see [`crate::observation`]). Actions of torque-controlled joints are efforts over
//! the action scale; actions of motion-controlled joints are position targets (see
//! [`crate::motion`]).

use crate::config::{EnvConfig, TaskConfig};
use crate::memory::EpisodeMemory;
use crate::motion::JointTargets;
use crate::observation::{EntrySlice, OBS_BOUND, ObsLayout};
use crate::part::Part;
use crate::task::TaskState;
use crate::task::excite::{Estimator, Nominal};
use crate::task::sysid::{Prior, n_estimates};
use crate::work::with_work;
use aaria_dynamics::glam::DVec3;
use aaria_dynamics::{Actuation, Data, DynamicsError, JointKind, Model, State, Transform, rnea};
use aaria_robot::MotionTargets;
use aaria_robot::RobotDescription;
use aaria_robot::SpecError;
use aaria_robot::{NoLoadSpeed, with_added_damping};
use aaria_robot::{RobotSpec, Stream};
use aaria_robot::{SensorSetup, SensorSuite};
use rand::RngExt;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

use aaria_robot::MAX_DOF;

mod initial;
mod snapshot;
mod stepping;
pub use initial::InitialState;
pub use snapshot::SimState;
pub(crate) use stepping::{Member, step_group};

/// Length of the action vector of `task` with `slots` joint slots: `slots` efforts, then the
/// [`n_estimates`] of `sysid`.
pub fn action_dim(task: &TaskConfig, slots: usize) -> usize {
    match task {
        TaskConfig::Reach { .. } | TaskConfig::Excite { .. } | TaskConfig::Active { .. } => slots,
        TaskConfig::Sysid { .. } => slots + n_estimates(slots),
    }
}

/// What every environment of a batch shares.
#[derive(Clone, Debug)]
pub struct Shared {
    /// The environment settings of the spec.
    pub config: EnvConfig,
    /// The IMU setup, when the spec has IMUs.
    pub sensors: Option<SensorSetup>,
    /// The parameter prior, for the identification task.
    pub prior: Option<Prior>,
    /// The spec's mean unknowns, for the excitation task.
    pub nominal: Option<Nominal>,
    /// The motors between the actions and the joints, for the active task.
    pub motors: Option<NoLoadSpeed>,
    /// The observation layout (and the spec's joint slots, `layout.slots`).
    pub layout: ObsLayout,
}

/// What one step reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StepOutcome {
    /// Reward of the step: `reward_task + reward_ctrl`.
    pub reward: f64,
    /// The task's term: minus the tool's distance to the target (m, reach) or minus the
    /// normalised estimate error (identification).
    pub reward_task: f64,
    /// The control cost term: minus `effort_cost` times the mean squared action.
    pub reward_ctrl: f64,
    /// The task reached a terminal state.
    pub terminated: bool,
    /// The episode was cut: time limit or divergence.
    pub truncated: bool,
    /// The simulation diverged; the state is the last finite one.
    pub diverged: bool,
}

/// One environment.
#[derive(Debug)]
pub struct Sim {
    /// What every env of the spec shares (settings, prior, layout): one copy per batch.
    shared: Arc<Shared>,
    /// The robot spec this episode's robot was drawn from, and the seed: the robot's description
    /// is drawn again from the two when asked for (labels, pictures), not kept.
    robots: Arc<RobotSpec>,
    seed: u64,
    /// The robot, with its motors' back-EMF `E/ω₀` added to the joints' damping (active task).
    model: Model,
    /// By dof, the motors' back-EMF coefficient (N·m·s/rad or N·s/m; 0 for an ideal effort
    /// source): the joint receives the commanded effort less `back_emf·qd`.
    back_emf: [f64; MAX_DOF],
    state: State,
    /// Joint accelerations and the efforts the joints received (the motors' back-EMF taken off) at
    /// the last evaluation (the first `nv` entries).
    qdd: [f64; MAX_DOF],
    tau: [f64; MAX_DOF],
    /// The state before the last step, restored if the step diverges (preallocated).
    backup: State,
    effort: [f64; MAX_DOF],
    /// Prescribed motion of the motion-controlled joints over the current control step.
    targets: JointTargets,
    /// Tool pose at the current state, `world_m_tool` (m).
    tool: Transform,
    target: DVec3,
    steps: usize,
    /// Joint slots of the spec's layouts.
    slots: usize,
    sensors: Option<SensorSuite>,
    /// The history and running statistics the observation shows.
    memory: EpisodeMemory,
    /// What the spec's task keeps for this episode.
    task: TaskState,
}

impl Sim {
    /// Normalised estimate error of the last step (identification task) or of the current
    /// least-squares estimate (excitation task); 0 for a task without an estimate.
    pub fn estimate_error(&self) -> f64 {
        self.task.estimate_error()
    }

    /// Draws the robot (from `robots`), initial state, target (and sensors, with `sensors`) of
    /// `seed`.
    pub fn new(robots: &Arc<RobotSpec>, shared: &Arc<Shared>, seed: u64) -> Result<Self, SpecError> {
        Self::with_start(robots, shared, seed, None)
    }

    /// As [`Sim::new`], starting at `initial = (q, qd)` instead of the drawn initial state when
    /// given (each of the robot's length, finite). A concrete robot spec draws itself.
    pub fn with_start(
        robots: &Arc<RobotSpec>,
        shared: &Arc<Shared>,
        seed: u64,
        initial: Option<&InitialState>,
    ) -> Result<Self, SpecError> {
        let (sensors, config) = (shared.sensors.as_ref(), &shared.config);
        let robot = robots.sample(seed)?;
        let model = robot.to_model()?;
        let slots = shared.layout.slots;
        if model.n_bodies() > slots {
            let message = format!("an environment's robot has at most {slots} joint rows");
            return Err(SpecError::invalid("robot.joints", message));
        }
        let back_emf = shared.motors.map_or([0.0; MAX_DOF], |m| m.back_emf(&config.action, &model));
        let model = with_added_damping(model, &back_emf)?;
        let rate_hz = 1.0 / config.control_dt();
        let suite = sensors.map(|s| SensorSuite::new(s, &robot, seed, rate_hz, slots)).transpose()?;
        let state = State::zeros(&model);
        let mut motion = [false; MAX_DOF];
        for (k, m) in motion.iter_mut().enumerate().take(model.nv()) {
            *m = model.joint_of_dof(k).actuation == Actuation::Motion;
        }
        let targets = JointTargets::new(motion, config.action.motion_bandwidth);
        let effort_scale = std::array::from_fn(|k| if k < model.nv() { effort_scale(&model, config, k) } else { 1.0 });
        let task = TaskState::new(&config.task, shared.nominal.as_ref(), (&robot, &model), slots, effort_scale, seed)?;
        let mut sim = Self {
            shared: Arc::clone(shared),
            robots: Arc::clone(robots),
            seed,
            model,
            back_emf,
            qdd: [0.0; MAX_DOF],
            tau: [0.0; MAX_DOF],
            backup: state.clone(),
            state,
            effort: [0.0; MAX_DOF],
            targets,
            tool: Transform::IDENTITY,
            target: DVec3::ZERO,
            steps: 0,
            slots,
            sensors: suite,
            memory: EpisodeMemory::new(&shared.layout.memory),
            task,
        };
        with_work(&mut sim, |sim| &sim.model, |sim, data| sim.start_episode(data, seed, initial))?;
        Ok(sim)
    }

    /// The episode's initial state (drawn or given), target and first evaluation.
    fn start_episode(&mut self, data: &mut Data, seed: u64, initial: Option<&InitialState>) -> Result<(), SpecError> {
        self.draw_episode(data, seed).map_err(|e| SpecError::invalid("robot", e.to_string()))?;
        if let Some(start) = initial {
            self.set_initial_state(start)?;
        }
        self.evaluate_at_rest(data).map_err(|e| SpecError::invalid("robot", e.to_string()))?;
        self.remember();
        Ok(())
    }

    /// Adds the current state and efforts to the excitation task's estimate; the reward term is
    /// the step's reduction of the logarithm of the estimate's error, `ln(e_before / e_after)`.
    fn update_estimate(&mut self) -> f64 {
        let Some(estimator) = self.task.estimator_mut() else { return 0.0 };
        let before = estimator.error;
        let (q, qd, n) = (&self.state.q, &self.state.qd, self.model.nv());
        // On failure the estimate, and its error, stay as they were.
        let _ = estimator.add_sample(&self.model, q, qd, &self.qdd[..n], &self.tau[..n]);
        let floor = f64::MIN_POSITIVE;
        (before.max(floor) / estimator.error.max(floor)).ln()
    }

    /// The excitation task's estimator, when the task is `excite`.
    pub fn estimator(&self) -> Option<&Estimator> {
        self.task.estimator()
    }

    /// Initial state near q = 0 and the episode's target ([`crate::task::reach::draw_target`]).
    fn draw_episode(&mut self, data: &mut Data, seed: u64) -> Result<(), DynamicsError> {
        let mut init = Stream::InitialState.rng(seed);
        for k in 0..self.model.nv() {
            let joint = self.model.joint_of_dof(k);
            self.state.q[k] = init.random_range(-0.1..=0.1_f64).clamp(joint.limits[0], joint.limits[1]);
        }
        self.state.qd.fill(0.0);
        self.state.t = 0.0;
        self.target = crate::task::reach::draw_target(&self.model, data, seed)?;
        self.effort = [0.0; MAX_DOF];
        self.targets.hold(0.0, &self.state.q);
        self.steps = 0;
        Ok(())
    }

    /// Accelerations and the first sensor sample at the initial state, under the efforts of a
    /// zero action with motion-controlled joints held.
    fn evaluate_at_rest(&mut self, data: &mut Data) -> Result<(), DynamicsError> {
        let effort = self.efforts(data, &[0.0; MAX_DOF]).0;
        let n = self.model.nv();
        aaria_dynamics::set_effort(&self.model, data, &effort[..n])?;
        aaria_dynamics::evaluate_state(&self.model, data, &mut self.state, &self.targets)?;
        self.record_evaluation(data);
        self.read_sensors(data)?;
        self.update_tool(data)
    }

    /// Keeps the accelerations and actuator efforts of the last evaluation (`data.qdd`,
    /// `data.tau`), and the efforts over their action scales.
    fn record_evaluation(&mut self, data: &Data) {
        let n = self.model.nv();
        self.qdd[..n].copy_from_slice(&data.qdd);
        for k in 0..n {
            self.tau[k] = data.tau[k] - self.back_emf[k] * self.state.qd[k];
            self.effort[k] = self.tau[k] / self.effort_scale(k).max(f64::MIN_POSITIVE);
        }
    }

    fn read_sensors(&mut self, data: &mut Data) -> Result<(), DynamicsError> {
        let Some(suite) = self.sensors.as_mut() else { return Ok(()) };
        let n = self.model.nv();
        let mut qdd = [0.0; MAX_DOF];
        qdd[..n].copy_from_slice(&data.qdd);
        suite.sample(&self.model, data, [&self.state.q, &self.state.qd, &qdd[..n]])
    }

    /// Joint efforts for an action (gravity compensation included) and the mean squared action.
    fn efforts(&self, data: &mut Data, action: &[f32]) -> ([f64; MAX_DOF], f64) {
        let n = self.model.nv();
        let mut effort = [0.0; MAX_DOF];
        if self.shared.config.action.gravity_compensation {
            let zeros = [0.0; MAX_DOF];
            if let Ok(g) = rnea(&self.model, data, &self.state.q, &zeros[..n], &zeros[..n]) {
                effort[..n].copy_from_slice(g);
            }
        }
        let mut action_sq = 0.0;
        for k in 0..n {
            let a = f64::from(action[k]).clamp(-1.0, 1.0);
            action_sq += a * a;
            if !self.targets.motion[k] {
                effort[k] += a * self.effort_scale(k);
            }
        }
        (effort, action_sq / n as f64)
    }

    /// Starts the prescribed motion of the motion-controlled joints towards the position targets
    /// of `action`, within the joint's range (its limits within ±the action config's range):
    /// absolute targets put -1 and 1 at the ends of the range, relative ones move the target
    /// from the joint's position by the action times the step.
    fn start_targets(&mut self, action: &[f32]) {
        if !self.targets.any() {
            return;
        }
        let mut target = [0.0; MAX_DOF];
        for (k, t) in target.iter_mut().enumerate().take(self.model.nv()) {
            let joint = self.model.joint_of_dof(k);
            let c = &self.shared.config.action;
            let (range, step) = match joint.kind {
                JointKind::Prismatic => (c.prismatic_range, c.prismatic_step),
                _ => (c.revolute_range, c.revolute_step),
            };
            let (lo, hi) = (joint.limits[0].max(-range), joint.limits[1].min(range));
            let a = f64::from(action[k]).clamp(-1.0, 1.0);
            *t = match c.motion_targets {
                MotionTargets::Absolute => lo + 0.5 * (a + 1.0) * (hi - lo),
                MotionTargets::Relative => (self.state.q[k] + a * step).clamp(lo, hi),
            };
        }
        self.targets.start(self.state.t, &self.state.q, &self.state.qd, &target);
    }

    /// The concrete robot of this episode, drawn again from its spec and seed at each call (about
    /// 25–35 µs for `aaria-v0`; the draw cannot fail after the one that made the episode).
    pub fn robot(&self) -> Result<RobotDescription, SpecError> {
        self.robots.sample(self.seed)
    }

    /// The concrete robot of this episode as JSON text (made at each call, for the labels).
    pub fn robot_json(&self) -> Result<String, SpecError> {
        Ok(self.robot()?.to_json())
    }

    /// The dynamics model of this episode's robot.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// A fresh work space holding the body poses at the current state (forward kinematics;
    /// allocates: for pictures, not for stepping).
    pub fn posed(&self) -> Data {
        let mut data = Data::new(&self.model);
        // The state is finite and of the model's length (a step restores the last finite one).
        let _ = aaria_dynamics::forward_kinematics(&self.model, &mut data, &self.state.q);
        data
    }

    /// The tool's pose at the current state, `world_m_tool` (m).
    pub fn tool_pose(&self) -> Transform {
        self.tool
    }

    /// Degrees of freedom of this episode's robot.
    pub fn dof(&self) -> usize {
        self.model.nv()
    }

    /// The target, m, world frame.
    pub fn target(&self) -> DVec3 {
        self.target
    }

    fn effort_scale(&self, k: usize) -> f64 {
        effort_scale(&self.model, &self.shared.config, k)
    }

    /// The task's reward term; `log_reduction` is the excitation task's (see
    /// `update_estimate`).
    fn task_reward(&mut self, action: &[f32], log_reduction: f64) -> f64 {
        match (&self.task, &self.shared.prior) {
            (TaskState::Reach, _) => crate::task::reach::reward(self.tool.trans, self.target),
            (TaskState::Sysid { .. }, Some(prior)) => self.task.identification_reward(prior, &action[self.slots..]),
            (TaskState::Excite { .. }, _) => log_reduction,
            (TaskState::Active { .. } | TaskState::Sysid { .. }, _) => 0.0,
        }
    }

    /// The episode's sensors (mounts and noise seed), when the spec has IMUs.
    pub fn sensors(&self) -> Option<&SensorSuite> {
        self.sensors.as_ref()
    }

    /// True values of the identified quantities and which exist (see
    /// [`crate::task::sysid::truth`]), the [`n_estimates`] of the spec's joint slots.
    pub fn truth(&self) -> (&[f64], &[bool]) {
        let n = n_estimates(self.slots);
        self.task.truth().map_or((&[], &[]), |(values, valid)| (&values[..n], &valid[..n]))
    }

    /// Forward kinematics at the current state, once per step: the tool position the reward and
    /// the observation read.
    fn update_tool(&mut self, data: &mut Data) -> Result<(), DynamicsError> {
        aaria_dynamics::forward_kinematics(&self.model, data, &self.state.q)?;
        self.tool = data.world_m_tool;
        Ok(())
    }

    /// Records the current sample in the episode memory.
    fn remember(&mut self) {
        if self.memory.is_empty() {
            return;
        }
        let mut memory = std::mem::take(&mut self.memory);
        memory.record(|part, out| self.write_part(part, out));
        self.memory = memory;
    }

    /// Writes the current values of `part`
    /// into `dst` (its size; entries past the robot's joints are left as they are).
    fn write_part(&self, part: Part, dst: &mut [f32]) {
        let n = self.model.nv();
        let joints = |dst: &mut [f32], values: &[f64]| {
            for (d, v) in dst.iter_mut().zip(&values[..n]) {
                *d = *v as f32;
            }
        };
        match part {
            Part::Q => joints(dst, &self.state.q),
            Part::Qd => joints(dst, &self.state.qd),
            Part::Qdd => joints(dst, &self.qdd),
            Part::Effort => joints(dst, &self.effort),
            Part::Mask => dst[..n].fill(1.0),
            Part::Tool => dst.copy_from_slice(&self.tool.trans.to_array().map(|v| v as f32)),
            Part::Target => dst.copy_from_slice(&self.target.to_array().map(|v| v as f32)),
            Part::Imu => dst.copy_from_slice(self.sensors.as_ref().map_or(&[][..], |s| s.readings())),
            Part::ImuMask => dst.copy_from_slice(self.sensors.as_ref().map_or(&[][..], |s| s.mask())),
            Part::Dh => {
                if let TaskState::Excite { kinematics, .. } = &self.task {
                    dst.copy_from_slice(kinematics);
                }
            }
            Part::Information => {
                if let Some(estimator) = self.task.estimator() {
                    estimator.write_information(dst);
                }
            }
        }
    }

    /// Writes the observation, laid out by `layout` (the batch's), into `out`.
    pub fn observe(&self, layout: &ObsLayout, out: &mut [f32]) {
        out.fill(0.0);
        for &EntrySlice { entry, start, end } in layout.entries() {
            let dst = &mut out[start..end];
            if !self.memory.write(entry, dst) {
                self.write_part(entry.part(), dst);
            }
        }
        for v in out.iter_mut() {
            *v = v.clamp(-OBS_BOUND, OBS_BOUND);
        }
    }
}

/// The effort of action 1 on dof `k` of `model` (N·m or N): the spec's revolute or prismatic scale.
fn effort_scale(model: &Model, config: &EnvConfig, k: usize) -> f64 {
    match model.joint_of_dof(k).kind {
        JointKind::Prismatic => config.action.prismatic_effort,
        _ => config.action.revolute_effort,
    }
}
