//! Which of an IMU's error terms are simulated.

use serde::{Deserialize, Serialize};

/// Which error terms are applied (all on by default). Turning one off regenerates the readings
/// without it; every other term keeps exactly its draws, because each has its own streams.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Components {
    /// White noise (noise_density).
    pub white_noise: bool,
    /// Bias instability (the Gauss–Markov sum).
    pub bias_instability: bool,
    /// Rate random walk.
    pub rate_random_walk: bool,
    /// Constant turn-on bias.
    pub turn_on_bias: bool,
    /// Linear in-run bias drift.
    pub bias_drift: bool,
    /// Scale-factor errors (diagonal of S).
    pub scale_factor: bool,
    /// Cross-axis coupling (off-diagonal M).
    pub cross_axis: bool,
    /// Gyro sensitivity to specific force.
    pub g_sensitivity: bool,
    /// Rounding to the resolution.
    pub quantisation: bool,
    /// Clamping to the range.
    pub saturation: bool,
}

impl Components {
    /// Every term on.
    pub const ALL: Components = Components {
        white_noise: true,
        bias_instability: true,
        rate_random_walk: true,
        turn_on_bias: true,
        bias_drift: true,
        scale_factor: true,
        cross_axis: true,
        g_sensitivity: true,
        quantisation: true,
        saturation: true,
    };
    /// Every term off: the output is the decimated ideal signal.
    pub const NONE: Components = Components {
        white_noise: false,
        bias_instability: false,
        rate_random_walk: false,
        turn_on_bias: false,
        bias_drift: false,
        scale_factor: false,
        cross_axis: false,
        g_sensitivity: false,
        quantisation: false,
        saturation: false,
    };
}

impl Default for Components {
    fn default() -> Self {
        Components::ALL
    }
}
