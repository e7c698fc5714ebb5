//! # aaria-env
//!
//! Robot descriptions and randomised robot specs.
//!
//! - [`RobotDescription`] is the concrete robot JSON of the design contract (one MDH row per
//!   joint, explicit or geometric inertia), parsed with the path of any bad field and turned into
//!   an [`aaria_dynamics::Model`].
//! - [`sample_robot`] draws a concrete robot from a spec in which any number may be a
//!   distribution (see [`spec`]).

pub mod batch;
pub mod config;
pub mod dataset;
pub mod error;
pub mod excite;
pub mod export;
pub mod memory;
pub mod motion;
pub mod observation;
mod robot;
pub mod sensor_suite;
pub mod sensors;
pub mod sim;
pub mod spec;
pub mod sysid;

pub use error::SpecError;
pub use robot::{
    Control, JointDescription, JointType, LinkDescription, PayloadDescription, RobotDescription, ToolDescription,
};
pub use spec::{RobotSpec, Stream, sample_robot};

/// Checks a whole spec file (JSON text) as every consumer reads it: its sections, the
/// environment settings, IMUs, observation parts, and the dataset generator's excitation and
/// sensing with one episode's draws (seed 0). The first problem is returned, with the path of
/// the offending field.
pub fn check_spec(spec: &str) -> Result<(), SpecError> {
    let env = config::EnvConfig::from_spec(spec)?;
    let imu = config::ImuConfig::from_spec(spec)?;
    let per_link = imu.as_ref().map(sensor_suite::SensorSetup::new).transpose()?.map(|s| s.per_link);
    observation::ObsLayout::new(&env.task, per_link, &observation::ObsConfig::from_spec(spec)?)?;
    dataset::Generator::new(spec).map(|_| ())
}
