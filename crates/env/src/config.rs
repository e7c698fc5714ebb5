//! The environment part of a spec file: the task, with the simulation and action settings of
//! [`aaria_robot::Setup`].
//!
//! ```json
//! {"robot": {...},
//!  "simulation": {"dt": 0.001, "substeps": 10, "integrator": "rk4", "duration": 5.0},
//!  "action": {"revolute_effort": 20.0, "prismatic_effort": 100.0, "gravity_compensation": true},
//!  "task": {"kind": "reach", "effort_cost": 0.01}}
//! ```

use aaria_robot::{ActionConfig, Setup, SimulationConfig, SpecError, SpecFile};
use serde::Deserialize;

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
    /// Excite the robot for an estimator outside the environment (active identification): the
    /// action is the efforts only, each through the motor of the spec's
    /// `excitation.no_load_speed` (required; see [`aaria_robot::NoLoadSpeed`]); reward
    /// −effort_cost·mean(a²), the estimator's reward added by whoever runs it at the episode end.
    Active {
        /// Weight of the mean squared action in the reward.
        #[serde(default = "default_effort_cost")]
        effort_cost: f64,
    },
    /// Excite the robot so that least squares identifies it (the kinematics are known): the
    /// action is the efforts only; the environment keeps a regularised least-squares estimate of
    /// the inertial parameters and damping (see [`crate::task::excite`]); reward `ln(e_before/e_after)`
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
            | TaskConfig::Active { effort_cost }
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
            TaskConfig::Sysid { .. } | TaskConfig::Active { .. } | TaskConfig::Excite { .. } => {
                ["reward_estimate", "reward_ctrl"]
            }
        }
    }
}

impl TaskConfig {
    /// Whether the environment keeps an estimate whose error it reports (identification and
    /// excitation; the active task's estimator runs outside it).
    pub fn keeps_estimate(&self) -> bool {
        matches!(self, TaskConfig::Sysid { .. } | TaskConfig::Excite { .. })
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

impl EnvConfig {
    /// Reads the environment settings of a spec file, after checking its sections (see
    /// [`aaria_robot::check_sections`]); errors name the field.
    pub fn from_spec(spec: &str) -> Result<Self, SpecError> {
        Self::from_file(&SpecFile::parse(spec)?)
    }

    /// Reads the environment settings of a parsed spec file and checks them.
    pub fn from_file(file: &SpecFile) -> Result<Self, SpecError> {
        let config: Self = file.read()?;
        config.validate()?;
        Ok(config)
    }

    /// The simulation and action settings, as the dataset generator reads them too.
    pub fn setup(&self) -> Setup {
        Setup { simulation: self.simulation, action: self.action }
    }

    fn validate(&self) -> Result<(), SpecError> {
        self.setup().validate()?;
        let effort_cost = self.task.effort_cost();
        if !(effort_cost.is_finite() && effort_cost >= 0.0) {
            return Err(SpecError::invalid("task.effort_cost", "must be finite and >= 0"));
        }
        if let TaskConfig::Excite { effort_noise, validation_states, .. } = self.task {
            if !(effort_noise.is_finite() && effort_noise > 0.0) {
                return Err(SpecError::invalid("task.effort_noise", "must be finite and > 0"));
            }
            if !(1..=crate::task::excite::MAX_VALIDATION_STATES).contains(&validation_states) {
                let message = format!("must be 1 to {}", crate::task::excite::MAX_VALIDATION_STATES);
                return Err(SpecError::invalid("task.validation_states", message));
            }
        }
        Ok(())
    }

    /// Control step, s.
    pub fn control_dt(&self) -> f64 {
        self.setup().control_dt()
    }

    /// Control steps per episode.
    pub fn episode_steps(&self) -> usize {
        self.setup().episode_steps()
    }
}
