#![doc = include_str!("../README.md")]

mod allan;
mod channel;
mod components;
mod error;
mod imu;
mod kinematics;
mod model;
mod mount;
mod noise;
mod plan;
mod presets;
mod rig;
mod slow;
mod spec;
mod stream;

pub use allan::{allan_deviation, allan_deviation_curve, octave_cluster_sizes};
pub use channel::ChannelConstants;
pub use components::Components;
pub use error::ImuError;
pub use imu::{Imu, ImuOptions, Progress};
pub use kinematics::{BodyMotion, IdealReading, ideal_reading};
pub use model::{
    ChannelModel, FLOOR_END_S, MIN_GM_COUNT, MIN_T0_S, NoiseModel, bias_time_constants, gauss_markov_allan_variance,
    recipe_rate_random_walk,
};
pub use mount::{
    LinkBox, Mount, THESIS_FRACTIONS, misalignment, mounts_at_distances, mounts_at_fractions, thesis_mounts,
};
pub use noise::{Reading, SensorConstants, Sensors};
pub use plan::NoisePlan;
pub use presets::PRESET_NAMES;
pub use rig::Rig;
pub use slow::{GM_STEPS_PER_TIME_CONSTANT, RRW_KNOT_FACTOR};
pub use spec::{ChannelSpec, ImuSpec};

pub use glam;
