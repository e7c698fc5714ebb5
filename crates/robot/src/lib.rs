//! # aaria-robot
//!
//! A robot and how it is set up, as a spec file describes it — everything the environments, the
//! dataset generator and the pictures share:
//!
//! - [`RobotDescription`]: the concrete robot JSON of the design contract (one MDH row per joint,
//!   explicit or geometric inertia), parsed with the path of any bad field and turned into an
//!   [`aaria_dynamics::Model`]; exported as MJCF or URDF ([`to_mjcf`], [`to_urdf`]).
//! - [`RobotSpec`]: a robot in which any number may be a distribution, parsed once and
//!   [sampled](RobotSpec::sample) per seed; [`Stream`] names the independent random streams of a
//!   seed (structure, initial state, excitation, noise, task, estimation).
//! - [`Setup`]: the `simulation` and `action` sections (step, integrator, duration, effort scales,
//!   motion control).
//! - [`SpecFile`]: a whole spec file parsed once, its top-level sections checked; every reader
//!   of a section (here, in `aaria-env`, in `aaria-dataset`) reads it from the parsed tree.
//! - Where a spec's robot comes from ([`resolve_spec`]): the shipped presets of published arms
//!   ([`preset_names`], [`preset_robot`]), URDF files, and the robot and observation a user gives
//!   beside a spec ([`SpecOverrides`]), resolved into the `nominal` robot the readers read.
//! - Sensors on a robot: [`ImuConfig`] (the `imu` section), the default mounts along the links
//!   ([`default_mounts`]), the IMU suite of one episode ([`SensorSetup`], [`SensorSuite`]) and the
//!   exact ideal readings ([`ideal_readings`]).
//! - [`MAX_DOF`], the most joint rows a robot of an environment or dataset has, and
//!   [`MIN_JOINT_SLOTS`], the fewest joint slots a padded layout has.
//!
//! Errors are [`SpecError`]s naming the offending field.

mod description;
mod error;
mod export;
mod imu_suite;
mod motors;
mod mounts;
mod nominal;
mod resolve;
mod sections;
mod setup;
mod spec;
mod urdf;

/// The most joint rows (bodies) a robot of an environment or a dataset has: the capacity of the
/// fixed-size per-joint arrays of the episode state (and the exponential integrator's limit).
/// Layouts are not padded to it: they have [`RobotSpec::joint_slots`] slots. One constant with
/// the dynamics' ([`aaria_dynamics::exponential::MAX_DOF`]).
pub const MAX_DOF: usize = aaria_dynamics::exponential::MAX_DOF;

/// The fewest joint slots of a padded observation or action: the thesis's six, so that every spec
/// of up to six joint rows keeps the layout (and the bytes) it has always had.
pub const MIN_JOINT_SLOTS: usize = 6;

pub use description::{
    Control, JointDescription, JointType, LinkDescription, PayloadDescription, RobotDescription, ToolDescription,
};
pub use error::{SpecError, closest, from_json_text, unknown_message, with_suggestion};
pub use export::{to_mjcf, to_urdf};
pub use imu_suite::{ImuConfig, SensorProgress, SensorSetup, SensorSuite};
pub use motors::{NoLoadSpeed, with_added_damping};
pub use mounts::{
    DEFAULT_SECTION, Placement, body_motion, default_mounts, each_ideal_reading, ideal_readings, link_box,
};
pub use resolve::{
    LEADING_BLANK, SpecOverrides, preset_names, preset_robot, preset_text, read_text_file, real_robot_imu,
    resolve_spec, robot_section, urdf_text,
};
pub use sections::{SPEC_SECTIONS, SpecFile, check_sections};
pub use setup::{ActionConfig, MAX_EPISODE_STEPS, MotionTargets, Setup, SimulationConfig};
pub use spec::{RobotSpec, Stream, check_choices, check_choices_of, sample_robot, sample_value};
pub use urdf::{MAX_URDF_BYTES, MAX_URDF_DEPTH, from_urdf};
