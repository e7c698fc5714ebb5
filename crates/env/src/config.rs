//! The environment part of a spec file: simulation, actuation and task settings.
//!
//! ```json
//! {"robot": {...},
//!  "simulation": {"dt": 0.001, "substeps": 10, "integrator": "rk4", "duration": 5.0},
//!  "action": {"revolute_effort": 20.0, "prismatic_effort": 100.0, "gravity_compensation": true},
//!  "task": {"kind": "reach", "effort_cost": 0.01}}
//! ```

use crate::error::SpecError;
use aaria_dynamics::Integrator;
use serde::Deserialize;

/// Settings of the physics.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationConfig {
    /// Physics step, s.
    pub dt: f64,
    /// Physics steps per control step.
    pub substeps: usize,
    /// `rk4` or `euler`.
    #[serde(with = "integrator_name")]
    pub integrator: Integrator,
    /// Episode length, s (truncation).
    pub duration: f64,
}

impl Default for SimulationConfig {
    fn default() -> Self {
        Self { dt: 1e-3, substeps: 10, integrator: Integrator::Exponential, duration: 5.0 }
    }
}

mod integrator_name {
    use aaria_dynamics::Integrator;
    use serde::{Deserialize, Deserializer};

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Integrator, D::Error> {
        let name = String::deserialize(d)?;
        Integrator::from_name(&name).ok_or_else(|| {
            serde::de::Error::custom(crate::error::unknown_message("integrator", &name, &Integrator::NAMES))
        })
    }
}

/// How actions in [-1, 1] become joint efforts.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActionConfig {
    /// Torque at action 1 of a revolute joint, N·m.
    pub revolute_effort: f64,
    /// Force at action 1 of a prismatic joint, N.
    pub prismatic_effort: f64,
    /// Add the gravity torques g(q) to the commanded efforts (as most robot controllers do).
    pub gravity_compensation: bool,
    /// Bandwidth ω of a motion-controlled joint's critically damped approach to its target, rad/s.
    pub motion_bandwidth: f64,
    /// Half range of a motion-controlled revolute joint's targets (within its limits), rad.
    pub revolute_range: f64,
    /// Half range of a motion-controlled prismatic joint's targets (within its limits), m.
    pub prismatic_range: f64,
    /// How an action entry sets a motion-controlled joint's target.
    pub motion_targets: MotionTargets,
    /// Target change at action 1 of a revolute joint under relative targets, rad.
    pub revolute_step: f64,
    /// Target change at action 1 of a prismatic joint under relative targets, m.
    pub prismatic_step: f64,
}

/// How an action entry sets a motion-controlled joint's position target.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MotionTargets {
    /// -1 and 1 are the ends of the joint's target range.
    #[default]
    Absolute,
    /// The target is the joint's position plus the action times the step (within the range);
    /// action 0 holds the joint where it is.
    Relative,
}

impl Default for ActionConfig {
    fn default() -> Self {
        Self {
            revolute_effort: 20.0,
            prismatic_effort: 100.0,
            gravity_compensation: true,
            motion_bandwidth: 10.0,
            revolute_range: std::f64::consts::PI,
            prismatic_range: 0.5,
            motion_targets: MotionTargets::Absolute,
            revolute_step: 0.2,
            prismatic_step: 0.05,
        }
    }
}

/// What the agent is asked to do.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "lowercase")]
pub enum TaskConfig {
    /// Move the tool to a random reachable target: reward −distance − effort_cost·mean(a²).
    Reach {
        /// Weight of the mean squared action in the reward.
        #[serde(default = "default_effort_cost")]
        effort_cost: f64,
    },
    /// Identify the robot while exciting it: the action is 6 excitation efforts then estimates of
    /// the payload mass, link masses and link lengths in [-1, 1] over their prior ranges; reward
    /// −mean normalised estimate error − effort_cost·mean(excitation²).
    Sysid {
        /// Weight of the mean squared excitation in the reward.
        #[serde(default = "default_effort_cost")]
        effort_cost: f64,
    },
    /// Excite the robot so that least squares identifies it (the kinematics are known): the
    /// action is the efforts only; the environment keeps a regularised least-squares estimate of
    /// the inertial parameters and damping (see [`crate::excite`]); reward `ln(e_before/e_after)`
    /// of the estimate's error `e` − effort_cost·mean(a²).
    Excite {
        /// Weight of the mean squared action in the reward.
        #[serde(default = "default_effort_cost")]
        effort_cost: f64,
        /// Standard deviation of the effort measurement noise, as a fraction of the action scale
        /// (0.025: 0.5 N·m of 20 N·m).
        #[serde(default = "default_effort_noise")]
        effort_noise: f64,
        /// Random joint states on which the estimate's error is measured.
        #[serde(default = "default_validation_states")]
        validation_states: usize,
    },
}

impl TaskConfig {
    /// Weight of the mean squared effort action in the reward.
    pub fn effort_cost(&self) -> f64 {
        match *self {
            TaskConfig::Reach { effort_cost }
            | TaskConfig::Sysid { effort_cost }
            | TaskConfig::Excite { effort_cost, .. } => effort_cost,
        }
    }
}

fn default_effort_cost() -> f64 {
    0.01
}

fn default_effort_noise() -> f64 {
    0.025
}

fn default_validation_states() -> usize {
    32
}

impl TaskConfig {
    /// Names of the reward's terms, as Gymnasium's MuJoCo environments report them in `info`:
    /// the task's term, then the control cost.
    pub fn reward_term_names(&self) -> [&'static str; 2] {
        match self {
            TaskConfig::Reach { .. } => ["reward_dist", "reward_ctrl"],
            TaskConfig::Sysid { .. } | TaskConfig::Excite { .. } => ["reward_estimate", "reward_ctrl"],
        }
    }
}

impl Default for TaskConfig {
    fn default() -> Self {
        TaskConfig::Reach { effort_cost: default_effort_cost() }
    }
}

/// Everything but the robot.
#[derive(Clone, Copy, Debug, PartialEq, Default, Deserialize)]
#[serde(default)]
pub struct EnvConfig {
    /// Physics settings.
    pub simulation: SimulationConfig,
    /// Action scaling.
    pub action: ActionConfig,
    /// The task.
    pub task: TaskConfig,
}

/// The top-level sections a spec file may have; any other key is an error.
pub const SPEC_SECTIONS: [&str; 10] =
    ["name", "description", "robot", "simulation", "action", "task", "imu", "observation", "excitation", "sensing"];

/// Checks that every top-level key of a spec file (JSON text of an object) is one of
/// [`SPEC_SECTIONS`]: a misspelt section would otherwise silently fall back to its defaults.
pub fn check_sections(spec: &str) -> Result<(), SpecError> {
    let de = &mut serde_json::Deserializer::from_str(spec);
    let sections: std::collections::BTreeMap<String, serde::de::IgnoredAny> = serde_path_to_error::deserialize(de)?;
    match sections.keys().find(|k| !SPEC_SECTIONS.contains(&k.as_str())) {
        Some(key) => Err(SpecError::unknown_field("", key, &SPEC_SECTIONS)),
        None => Ok(()),
    }
}

impl EnvConfig {
    /// Reads the environment settings of a spec file, after checking its sections (see
    /// [`check_sections`]); errors name the field.
    pub fn from_spec(spec: &str) -> Result<Self, SpecError> {
        check_sections(spec)?;
        let de = &mut serde_json::Deserializer::from_str(spec);
        let config: Self = serde_path_to_error::deserialize(de)?;
        config.validate()?;
        Ok(config)
    }

    fn validate(&self) -> Result<(), SpecError> {
        let s = &self.simulation;
        if !(s.dt.is_finite() && s.dt > 0.0) {
            return Err(SpecError::invalid("simulation.dt", "must be finite and > 0"));
        }
        if s.substeps == 0 {
            return Err(SpecError::invalid("simulation.substeps", "must be >= 1"));
        }
        if !(s.duration.is_finite() && s.duration >= s.dt * s.substeps as f64) {
            return Err(SpecError::invalid("simulation.duration", "must be finite and at least one control step"));
        }
        for (name, v) in [
            ("action.revolute_effort", self.action.revolute_effort),
            ("action.prismatic_effort", self.action.prismatic_effort),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SpecError::invalid(name, "must be finite and >= 0"));
            }
        }
        for (name, v) in [
            ("action.motion_bandwidth", self.action.motion_bandwidth),
            ("action.revolute_range", self.action.revolute_range),
            ("action.prismatic_range", self.action.prismatic_range),
            ("action.revolute_step", self.action.revolute_step),
            ("action.prismatic_step", self.action.prismatic_step),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(SpecError::invalid(name, "must be finite and > 0"));
            }
        }
        let effort_cost = self.task.effort_cost();
        if !(effort_cost.is_finite() && effort_cost >= 0.0) {
            return Err(SpecError::invalid("task.effort_cost", "must be finite and >= 0"));
        }
        if let TaskConfig::Excite { effort_noise, validation_states, .. } = self.task {
            if !(effort_noise.is_finite() && effort_noise > 0.0) {
                return Err(SpecError::invalid("task.effort_noise", "must be finite and > 0"));
            }
            if !(1..=crate::excite::MAX_VALIDATION_STATES).contains(&validation_states) {
                let message = format!("must be 1 to {}", crate::excite::MAX_VALIDATION_STATES);
                return Err(SpecError::invalid("task.validation_states", message));
            }
        }
        Ok(())
    }

    /// Control step, s.
    pub fn control_dt(&self) -> f64 {
        self.simulation.dt * self.simulation.substeps as f64
    }

    /// Control steps per episode.
    pub fn episode_steps(&self) -> usize {
        (self.simulation.duration / self.control_dt()).round().max(1.0) as usize
    }
}

/// Optional IMUs on the links, read once per control step (the `imu` field of a spec).
///
/// ```json
/// "imu": {"preset": "adis16485", "placement": "distances", "values": [0.05, 0.1, 0.15, 0.2]}
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImuConfig {
    /// Sensor preset (`adis16485`, `bmi088`, `ideal`).
    #[serde(default = "default_preset")]
    pub preset: String,
    /// `fractions` of the link length or `distances` from the joint (m).
    #[serde(default = "default_placement")]
    pub placement: String,
    /// Where along each link; default the thesis's 0.1, 0.4, 0.6, 0.9 (fractions).
    #[serde(default)]
    pub values: Option<Vec<f64>>,
}

fn default_preset() -> String {
    "adis16485".into()
}

fn default_placement() -> String {
    "fractions".into()
}

#[derive(Deserialize)]
struct ImuSection {
    #[serde(default)]
    imu: Option<ImuConfig>,
}

impl ImuConfig {
    /// The `imu` field of a spec file, if any; errors name the field.
    pub fn from_spec(spec: &str) -> Result<Option<Self>, SpecError> {
        let de = &mut serde_json::Deserializer::from_str(spec);
        let section: ImuSection = serde_path_to_error::deserialize(de)?;
        Ok(section.imu)
    }

    /// The placement as [`crate::sensors::Placement`].
    pub fn placement(&self) -> Result<crate::sensors::Placement, SpecError> {
        use crate::sensors::Placement;
        match (self.placement.as_str(), &self.values) {
            ("fractions", v) => {
                Ok(Placement::Fractions(v.clone().unwrap_or_else(|| aaria_imu::THESIS_FRACTIONS.to_vec())))
            }
            ("distances", Some(v)) => Ok(Placement::Distances(v.clone())),
            ("distances", None) => Err(SpecError::invalid("imu.values", "distances need values (m)")),
            (other, _) => {
                Err(SpecError::unknown_name("imu.placement", "placement", other, &["fractions", "distances"]))
            }
        }
    }
}
