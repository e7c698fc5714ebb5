//! # aaria-env
//!
//! Aaria's environments: a robot drawn per episode from a spec (see [`aaria_robot`]), its state,
//! task, reward and observation, and batches of them stepped in parallel.
//!
//! - [`config`]: the `task` section, with the simulation and action settings
//!   ([`config::EnvConfig`]).
//! - [`sim`]: one environment ([`sim::Sim`]); [`batch`]: many ([`batch::Batch`], rayon).
//! - [`observation`] and [`memory`]: the observation layout and the episode memory behind it.
//! - [`motion`]: motion-controlled joints following position targets.
//! - [`task`]: the identification prior and the excitation task's estimator.

pub mod batch;
pub mod config;
pub mod memory;
pub mod motion;
pub mod observation;
pub mod sim;
pub mod task;

pub use task::{excite, sysid};

use aaria_robot::{ImuConfig, SensorSetup, SpecError, SpecFile};

/// Checks the environment part of a parsed spec file as the environments read it: its
/// sections, the simulation, action and task settings, the IMUs and the observation parts. The
/// first problem is returned, with the path of the offending field. (The dataset generator's
/// sections are checked by `aaria_dataset::Generator::new`.)
pub fn check_env_spec(file: &SpecFile) -> Result<(), SpecError> {
    let env = config::EnvConfig::from_file(file)?;
    let imu = ImuConfig::from_file(file)?;
    let per_link = imu.as_ref().map(SensorSetup::new).transpose()?.map(|s| s.per_link);
    observation::ObsLayout::new(&env.task, per_link, &observation::ObsConfig::from_file(file)?)?;
    Ok(())
}
