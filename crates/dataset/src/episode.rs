//! One dataset episode: a robot drawn from the spec, simulated from rest once per copy under
//! the copy's excitation, its exact signals written at the output rate (one sample per control
//! step, `t = 0, Δ, …, (T−1)·Δ`).

use super::config::DatasetConfig;
use super::drive::ProfileDrive;
use super::excitation::Profile;
use super::layout::{ChannelLayout, LabelLayout};
use aaria_dynamics::{
    Actuation, Data, DynamicsError, Integrator, JointKind, LaneRobot, Model, State, StepOptions, evaluate_state, rnea,
    set_effort,
};
use aaria_robot::MAX_DOF;
use aaria_robot::Setup;
use aaria_robot::SpecError;
use aaria_robot::ideal_readings;
use aaria_robot::{JointType, RobotDescription};
use aaria_robot::{RobotSpec, Stream};
use aaria_robot::{SensorSetup, SensorSuite};

/// What every episode of a dataset shares.
#[derive(Debug)]
pub(crate) struct EpisodeContext<'a> {
    /// The spec's robot section, read once.
    pub robots: &'a RobotSpec,
    /// Simulation and actuation.
    pub setup: &'a Setup,
    /// Copies and sensing.
    pub dataset: &'a DatasetConfig,
    /// IMUs, when the spec has them.
    pub sensors: Option<&'a SensorSetup>,
    /// Channels.
    pub channels: &'a ChannelLayout,
    /// Output samples per episode.
    pub samples: usize,
}

/// One episode's robot, realised excitations and sensors.
#[derive(Debug)]
pub(crate) struct Episode {
    /// The concrete robot (what the labels describe).
    pub robot: RobotDescription,
    /// The robot with its motors' back-EMF added to the joints' damping: what is simulated.
    model: Model,
    /// By dof, the motors' back-EMF coefficient `E/ω₀` (N·m·s/rad or N·s/m; 0 for none): the
    /// joint receives the excitation's effort less `back_emf·qd`.
    back_emf: [f64; MAX_DOF],
    /// Per copy, per joint.
    profiles: Vec<[Profile; MAX_DOF]>,
    /// The IMUs (mounts, noise seed), when the spec has them.
    pub sensors: Option<SensorSuite>,
    /// The episode's noise seed (63 bits).
    pub noise_seed: u64,
}

impl Episode {
    /// Draws robot, excitations and sensor mounts of `seed`.
    pub(crate) fn new(ctx: &EpisodeContext<'_>, seed: u64) -> Result<Self, SpecError> {
        let robot = ctx.robots.sample(seed)?;
        let bare = robot.to_model()?;
        if bare.nv() > ctx.channels.joints {
            return Err(SpecError::invalid("robot.joints", "a robot has more joints than the channels hold"));
        }
        let back_emf = ctx.dataset.no_load_speed.back_emf(&ctx.setup.action, &bare);
        let model = aaria_robot::with_added_damping(bare, &back_emf)?;
        let mut rng = Stream::Excitation.rng(seed);
        let mut profiles = Vec::with_capacity(ctx.dataset.copies.len());
        for (c, copy) in ctx.dataset.copies.iter().enumerate() {
            let mut realised = [Profile::Zero; MAX_DOF];
            for (k, (path, spec)) in copy.sample(c, model.nv(), &mut rng)?.into_iter().enumerate() {
                let joint = model.joint_of_dof(k);
                let motion = joint.actuation == Actuation::Motion;
                if motion && !spec.is_smooth() {
                    return Err(SpecError::invalid(
                        path,
                        "a motion-controlled joint needs sine, fourier, random or zero",
                    ));
                }
                let default_peak = match (motion, joint.kind) {
                    (false, JointKind::Prismatic) => ctx.setup.action.prismatic_effort,
                    (false, _) => ctx.setup.action.revolute_effort,
                    (true, JointKind::Prismatic) => 0.1,
                    (true, _) => 0.5,
                };
                realised[k] = spec.realise(&path, default_peak, ctx.setup.simulation.duration, &mut rng)?;
            }
            profiles.push(realised);
        }
        let rate_hz = 1.0 / ctx.setup.control_dt();
        let sensors =
            ctx.sensors.map(|s| SensorSuite::new(s, &robot, seed, rate_hz, ctx.channels.joints)).transpose()?;
        let noise_seed = match &sensors {
            Some(s) => s.noise_seed(),
            None => super::sensing::noise_seed(seed),
        };
        Ok(Self { robot, model, back_emf, profiles, sensors, noise_seed })
    }

    /// The episode's dynamics model.
    pub(crate) fn model(&self) -> &Model {
        &self.model
    }

    /// What dof `k` receives from its motor commanded `effort` at velocity `qd`: the effort less
    /// the back-EMF (N·m or N).
    pub(crate) fn received_effort(&self, k: usize, effort: f64, qd: f64) -> f64 {
        effort - self.back_emf[k] * qd
    }

    /// The realised excitation of joint `k` in copy `c`.
    pub(crate) fn profile(&self, c: usize, k: usize) -> &Profile {
        &self.profiles[c][k]
    }

    fn write_sample(
        &self,
        ctx: &EpisodeContext<'_>,
        c: usize,
        data: &mut Data,
        state: &State,
        imu: &mut [f64],
        row: &mut [f32],
    ) -> Result<(), DynamicsError> {
        let n = self.model.nv();
        let layout = ctx.channels;
        let qdd: [f64; MAX_DOF] = std::array::from_fn(|k| if k < n { data.qdd[k] } else { 0.0 });
        for k in 0..n {
            let tau = self.received_effort(k, data.tau[k], state.qd[k]);
            for (q, v) in [tau, state.q[k], state.qd[k], qdd[k]].into_iter().enumerate() {
                row[layout.joint_channel(c, q, k)] = v as f32;
            }
        }
        if let Some(at) = layout.tool_channel(c) {
            // `evaluate_state`'s sweep left every body's placement at `state.q`.
            let tool = self.model.tool();
            let p = data.world_m_body[tool.body].compose(&tool.placement).trans;
            row[at..at + 3].copy_from_slice(&[p.x as f32, p.y as f32, p.z as f32]);
        }
        let Some(suite) = &self.sensors else { return Ok(()) };
        let m = suite.mounts().len();
        let (rate, force) = imu.split_at_mut(3 * m);
        ideal_readings(&self.model, data, [&state.q, &state.qd, &qdd[..n]], suite.mounts(), rate, force)?;
        for (k, &slot) in suite.slots().iter().enumerate() {
            let at = layout.imu_channel(c, slot);
            for a in 0..3 {
                row[at + a] = rate[3 * k + a] as f32;
                row[at + 3 + a] = force[3 * k + a] as f32;
            }
        }
        Ok(())
    }

    /// Writes the labels (see [`LabelLayout::new`]) into the episode's int and float buffers.
    pub(crate) fn write_labels(
        &self,
        labels: &LabelLayout,
        seed: u64,
        diverged: bool,
        ints: &mut [i64],
        floats: &mut [f64],
    ) {
        ints.fill(0);
        floats.fill(0.0);
        let mut int = |name: &str, k: usize, v: i64| ints[labels.get(name).offset + k] = v;
        int("seed", 0, seed as i64);
        int("noise_seed", 0, self.noise_seed as i64);
        int("dof", 0, self.model.nv() as i64);
        int("diverged", 0, i64::from(diverged));
        for (k, j) in self.robot.joints.iter().enumerate() {
            let code = match j.kind {
                JointType::Revolute => 1,
                JointType::Prismatic => 2,
                JointType::Fixed => 3,
            };
            int("joint_type", k, code);
            int("motion_controlled", k, i64::from(j.control == aaria_robot::Control::Motion));
        }
        if let Some(suite) = &self.sensors {
            for (&slot, mount) in suite.slots().iter().zip(suite.mounts()) {
                int("imu_mask", slot, 1);
                let p = mount.position.to_array();
                floats[labels.get("imu_position").offset + 3 * slot..][..3].copy_from_slice(&p);
            }
        }
        super::labels::write_float_labels(&self.robot, &self.model, labels, floats);
    }
}

/// One copy of an episode while it is recorded: the robot's state, its work space, drive and
/// the efforts held over the current (sub)step.
pub(crate) struct CopyRun<'e> {
    episode: &'e Episode,
    /// The copy.
    c: usize,
    data: Data,
    state: State,
    drive: ProfileDrive<'e>,
    /// Held efforts by dof (N·m or N): the profiles' values plus gravity compensation.
    effort: [f64; MAX_DOF],
    /// The ideal gyro and accelerometer readings of the sample, `6 × mounts`.
    imu: Vec<f64>,
}

impl<'e> CopyRun<'e> {
    /// Copy `c` of `episode` at rest at `t = 0`.
    pub(crate) fn new(ctx: &EpisodeContext<'_>, episode: &'e Episode, c: usize) -> Self {
        let model = &episode.model;
        let mut motion = [false; MAX_DOF];
        for (k, m) in motion.iter_mut().enumerate().take(model.nv()) {
            *m = model.joint_of_dof(k).actuation == Actuation::Motion;
        }
        let continuous_effort = !ctx.setup.action.gravity_compensation;
        let mounts = episode.sensors.as_ref().map_or(0, |s| s.mounts().len());
        Self {
            episode,
            c,
            data: Data::new(model),
            state: State::zeros(model),
            drive: ProfileDrive::new(
                &episode.profiles[c],
                motion,
                continuous_effort,
                2 * ctx.setup.simulation.substeps + 1,
            ),
            effort: [0.0; MAX_DOF],
            imu: vec![0.0; 6 * mounts],
        }
    }

    /// Sample `i` (`t = i·Δ`, Δ the control step) of the copy into its `row`: the efforts then,
    /// the state's accelerations and actuator efforts, the IMUs' ideal readings.
    pub(crate) fn sample(&mut self, ctx: &EpisodeContext<'_>, i: usize, row: &mut [f32]) -> Result<(), DynamicsError> {
        let model = &self.episode.model;
        self.state.t = i as f64 * ctx.setup.control_dt();
        self.drive.prepare(self.state.t, 0.5 * ctx.setup.simulation.dt);
        self.hold_effort(ctx);
        set_effort(model, &mut self.data, &self.effort[..model.nv()])?;
        evaluate_state(model, &mut self.data, &mut self.state, &self.drive)?;
        self.episode.write_sample(ctx, self.c, &mut self.data, &self.state, &mut self.imu, row)
    }

    /// The efforts to hold from the state's time on: the profiles' values, plus the gravity
    /// compensation at the state when the spec has it.
    pub(crate) fn hold_effort(&mut self, ctx: &EpisodeContext<'_>) {
        let model = &self.episode.model;
        let n = model.nv();
        self.effort = self.drive.values(self.state.t);
        if ctx.setup.action.gravity_compensation {
            let zeros = [0.0; MAX_DOF];
            if let Ok(g) = rnea(model, &mut self.data, &self.state.q, &zeros[..n], &zeros[..n]) {
                for (e, g) in self.effort.iter_mut().zip(g) {
                    *e += g;
                }
            }
        }
    }

    /// The copy as a robot of [`aaria_dynamics::advance_lanes`].
    pub(crate) fn lane_robot(&mut self) -> LaneRobot<'_> {
        let model = &self.episode.model;
        LaneRobot {
            model,
            data: &mut self.data,
            state: &mut self.state,
            effort: &self.effort[..model.nv()],
            drive: &self.drive,
        }
    }
}

/// How a control step of the spec is integrated: the calls per control step and their options.
/// The exponential integrator freezes its damping operator over one call, so with the torque
/// profiles as the efforts (no gravity compensation) one call takes the whole control step;
/// otherwise one call per substep, the efforts (the compensation) held anew before each.
pub(crate) fn integration_calls(ctx: &EpisodeContext<'_>) -> (usize, StepOptions) {
    let sim = &ctx.setup.simulation;
    let whole = sim.integrator == Integrator::Exponential && !ctx.setup.action.gravity_compensation;
    let (calls, substeps) = if whole { (1, sim.substeps) } else { (sim.substeps, 1) };
    (calls, StepOptions { dt: sim.dt, substeps, integrator: sim.integrator })
}
