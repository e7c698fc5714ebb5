//! # aaria-env
//!
//! Aaria's environments: a robot drawn per episode from a spec (see [`aaria_robot`]), its state,
//! task, reward and observation, and batches of them stepped in parallel.
//!
//! - [`EnvConfig`]: the `task` section ([`TaskConfig`]), with the simulation and action settings.
//! - [`Sim`]: one environment; [`Batch`]: many, stepped in parallel (rayon), independent of the
//!   thread count; an [`EnvState`] rebuilds an environment bit for bit.
//! - [`ObsLayout`]: the observation's named parts ([`ObsConfig`]: parts, history, statistics).
//! - The tasks: reach (in `sim.rs`), identification (`task/sysid.rs`: the prior over the
//!   [`N_ESTIMATES`] estimated quantities), excitation (`task/excite.rs`: the least-squares
//!   [`Estimator`]).
//!
//! The modules are private; this list is the crate's surface.

mod batch;
mod built;
mod config;
mod memory;
mod motion;
mod observation;
mod parameters;
mod part;
mod sim;
mod task;
mod work;

pub use aaria_robot::MAX_DOF;
pub use batch::{Batch, BatchError, EnvState, Episode, MAX_ENVS};
pub use config::{EnvConfig, TaskConfig};
pub use observation::{EntrySlice, HistoryConfig, OBS_BOUND, ObsConfig, ObsLayout};
pub use part::{Entry, Part};
pub use sim::{InitialState, Sim, SimState, StepOutcome, action_dim};
pub use task::excite::{Estimator, MAX_VALIDATION_STATES, information_size, kinematics_size};
pub use task::sysid::{N_ESTIMATES, n_estimates};

use aaria_robot::{ImuConfig, SensorSetup, SpecError, SpecFile};

/// Checks the environment part of a parsed spec file as the environments read it: its
/// sections, the simulation, action and task settings, the IMUs and the observation parts. The
/// first problem is returned, with the path of the offending field. (The dataset generator's
/// sections are checked by `aaria_dataset::Generator::new`.)
pub fn check_env_spec(file: &SpecFile) -> Result<(), SpecError> {
    let env = config::EnvConfig::from_file(file)?;
    let imu = ImuConfig::from_file(file)?;
    let per_link = imu.as_ref().map(SensorSetup::new).transpose()?.map(|s| s.per_link);
    let slots = aaria_robot::RobotSpec::from_file(file)?.joint_slots()?;
    observation::ObsLayout::new(&env.task, per_link, slots, &observation::ObsConfig::from_file(file)?)?;
    Ok(())
}
