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
mod error;
pub mod motion;
pub mod observation;
mod robot;
pub mod sensor_suite;
pub mod sensors;
pub mod sim;
pub mod spec;
pub mod sysid;

pub use error::SpecError;
pub use robot::{JointDescription, LinkDescription, PayloadDescription, RobotDescription, ToolDescription};
pub use spec::{Stream, sample_robot};
