//! The tasks: what each keeps for one episode, its reward term and the parts only it shows.
//! A [`Sim`](crate::Sim) holds the one task its spec names ([`TaskState`]); the task is chosen
//! once, when the episode is drawn.
//!
//! - [`reach`]: the tool to the episode's target.
//! - [`sysid`]: identification — the agent's estimate of the payload mass, link masses and link
//!   lengths against their prior ranges; the active task keeps the same truth for its labels.
//! - [`excite`]: excitation for identification — the nominal robot and the least-squares
//!   estimator whose error the agent reduces.

pub(crate) mod excite;
pub(crate) mod reach;
pub(crate) mod sysid;

use crate::config::TaskConfig;
use aaria_dynamics::Model;
use aaria_robot::{RobotDescription, SpecError};
use excite::{Estimator, EstimatorSettings, Nominal};
use sysid::{N_ESTIMATES, Prior};

/// The true values of the identified quantities of one robot and which exist
/// ([`sysid::truth`]).
pub(crate) type Truth = ([f64; N_ESTIMATES], [bool; N_ESTIMATES]);

/// What the task of one episode keeps.
#[derive(Debug)]
pub(crate) enum TaskState {
    /// Reach the episode's target: nothing beyond the target every episode draws.
    Reach,
    /// Identification: the robot's truth and the normalised error of the last estimate.
    Sysid { truth: Truth, error: f64 },
    /// Active identification: the truth (the estimator reads the record outside the env).
    Active { truth: Truth },
    /// Excitation: the known kinematics the `dh` part shows, and the least-squares estimator.
    Excite { kinematics: Box<[f32]>, estimator: Box<Estimator> },
}

impl TaskState {
    /// The `task` of an episode with `robot` (its dynamics `model`) in a layout of `slots` joint
    /// slots; `nominal` the spec's mean unknowns (excitation), `effort_scale` per dof, `seed` the
    /// episode's.
    pub(crate) fn new(
        task: &TaskConfig,
        nominal: Option<&Nominal>,
        (robot, model): (&RobotDescription, &Model),
        slots: usize,
        effort_scale: [f64; aaria_robot::MAX_DOF],
        seed: u64,
    ) -> Result<Self, SpecError> {
        Ok(match *task {
            TaskConfig::Reach { .. } => TaskState::Reach,
            TaskConfig::Sysid { .. } => TaskState::Sysid { truth: sysid::truth(robot, model, slots), error: 0.0 },
            TaskConfig::Active { .. } => TaskState::Active { truth: sysid::truth(robot, model, slots) },
            TaskConfig::Excite { effort_noise, validation_states, .. } => {
                let nominal = nominal.ok_or_else(|| SpecError::invalid("task", "no nominal robot"))?;
                let mut kinematics = vec![0.0; excite::kinematics_size(slots)].into_boxed_slice();
                excite::write_kinematics(robot, &mut kinematics);
                let settings = EstimatorSettings { effort_noise, validation_states, effort_scale };
                let estimator = Estimator::new(model, &nominal.robot(robot).to_model()?, &settings, seed)?;
                TaskState::Excite { kinematics, estimator: Box::new(estimator) }
            }
        })
    }

    /// The normalised error of the task's estimate: the agent's last one (identification), the
    /// least-squares one (excitation), 0 for a task without one.
    pub(crate) fn estimate_error(&self) -> f64 {
        match self {
            TaskState::Sysid { error, .. } => *error,
            TaskState::Excite { estimator, .. } => estimator.error,
            TaskState::Reach | TaskState::Active { .. } => 0.0,
        }
    }

    /// The truth of the identified quantities (identification and active tasks).
    pub(crate) fn truth(&self) -> Option<&Truth> {
        match self {
            TaskState::Sysid { truth, .. } | TaskState::Active { truth } => Some(truth),
            TaskState::Reach | TaskState::Excite { .. } => None,
        }
    }

    /// The excitation task's estimator.
    pub(crate) fn estimator(&self) -> Option<&Estimator> {
        match self {
            TaskState::Excite { estimator, .. } => Some(estimator),
            TaskState::Reach | TaskState::Sysid { .. } | TaskState::Active { .. } => None,
        }
    }

    /// The excitation task's estimator, to add samples or restore it.
    pub(crate) fn estimator_mut(&mut self) -> Option<&mut Estimator> {
        match self {
            TaskState::Excite { estimator, .. } => Some(estimator),
            TaskState::Reach | TaskState::Sysid { .. } | TaskState::Active { .. } => None,
        }
    }

    /// Sets the identification task's last error (a restored state's).
    pub(crate) fn set_estimate_error(&mut self, value: f64) {
        if let TaskState::Sysid { error, .. } = self {
            *error = value;
        }
    }

    /// The identification task's reward term: minus [`sysid::estimate_error`] of the estimate
    /// the `estimates` part of the action gives, which the task keeps.
    pub(crate) fn identification_reward(&mut self, prior: &Prior, estimates: &[f32]) -> f64 {
        let TaskState::Sysid { truth, error } = self else { return 0.0 };
        *error = sysid::estimate_error(prior, truth, estimates);
        -*error
    }
}
