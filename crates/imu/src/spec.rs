//! Sensor specifications: the datasheet numbers of one gyro/accelerometer pair, in SI units.
//!
//! A spec is plain data (serde), applied identically to the three axes of a channel. Units: `u` is
//! rad/s for the gyro and m/s² for the accelerometer.

use crate::error::{ImuError, finite, non_negative};
use serde::{Deserialize, Serialize};

/// Error budget of one sensor kind (gyro or accelerometer), per axis.
///
/// Defaults are the ideal sensor: every term 0, no saturation. In JSON a missing field takes its
/// default and `range: null` means no saturation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ChannelSpec {
    /// White-noise density N [u/√Hz]: ARW (rad/√s) or VRW (m/s/√s). Per output sample
    /// σ_d = N/√Δt_out. Allan deviation N/√τ.
    pub noise_density: f64,
    /// In-run bias stability F (u): the target minimum of the Allan deviation (ADI's definition),
    /// realised as a sum of Gauss–Markov processes (see [`crate::ChannelModel`]).
    pub bias_instability: f64,
    /// Rate random walk K [u/√s]: the bias takes a step K·√Δt·w each output sample. Allan
    /// deviation K·√(τ/3).
    pub rate_random_walk: f64,
    /// 1σ of the constant bias drawn once per run (u) (datasheet: bias repeatability).
    pub turn_on_bias_sigma: f64,
    /// Slope of the thesis's slowly rising in-run bias [u/s]: bias += rate·t on every axis.
    pub bias_drift_rate: f64,
    /// 1σ of the relative scale-factor error of each axis (e.g. 0.01 = 1 %).
    pub scale_factor_sigma: f64,
    /// 1σ of each off-diagonal cross-axis coupling [rad, small angle].
    pub cross_axis_sigma: f64,
    /// Saturation: outputs are clamped to ±range (u). `f64::INFINITY` (JSON `null`) = none.
    #[serde(with = "infinite_as_null")]
    pub range: f64,
    /// Quantisation step (LSB) (u); 0 = no quantisation.
    pub resolution: f64,
}

impl Default for ChannelSpec {
    fn default() -> Self {
        ChannelSpec::IDEAL
    }
}

impl ChannelSpec {
    /// The perfect sensor: no error of any kind.
    pub const IDEAL: ChannelSpec = ChannelSpec {
        noise_density: 0.0,
        bias_instability: 0.0,
        rate_random_walk: 0.0,
        turn_on_bias_sigma: 0.0,
        bias_drift_rate: 0.0,
        scale_factor_sigma: 0.0,
        cross_axis_sigma: 0.0,
        range: f64::INFINITY,
        resolution: 0.0,
    };

    /// Checks every field's domain; error fields are named without a prefix (`noise_density`).
    /// Whether the bias-instability floor can be realised is checked by [`ImuSpec::validate`].
    pub fn validate(&self) -> Result<(), ImuError> {
        non_negative("noise_density", self.noise_density)?;
        non_negative("bias_instability", self.bias_instability)?;
        non_negative("rate_random_walk", self.rate_random_walk)?;
        non_negative("turn_on_bias_sigma", self.turn_on_bias_sigma)?;
        finite("bias_drift_rate", self.bias_drift_rate)?;
        non_negative("scale_factor_sigma", self.scale_factor_sigma)?;
        non_negative("cross_axis_sigma", self.cross_axis_sigma)?;
        if self.range.is_nan() || self.range <= 0.0 {
            return Err(ImuError::invalid("range", format!("must be > 0 (or null for none), got {}", self.range)));
        }
        non_negative("resolution", self.resolution)?;
        if self.resolution >= self.range {
            return Err(ImuError::invalid("resolution", format!("must be below range {}", self.range)));
        }
        Ok(())
    }
}

/// A 6-axis IMU: gyro and accelerometer specs plus the cross-terms and the mount error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct ImuSpec {
    /// The rate gyros, in rad/s units.
    pub gyro: ChannelSpec,
    /// The accelerometers, in m/s² units.
    pub accel: ChannelSpec,
    /// Gyro bias per specific force, same axis [(rad/s)/(m/s²)]: gyro_i += g_sensitivity · f_i.
    pub g_sensitivity: f64,
    /// 1σ of each axis-angle component of the random mount misalignment rotation (rad).
    pub mount_misalignment_sigma: f64,
}

impl ImuSpec {
    /// Field checks only (no floor realisation).
    pub(crate) fn check_fields(&self) -> Result<(), ImuError> {
        self.gyro.validate().map_err(|e| e.within("gyro"))?;
        self.accel.validate().map_err(|e| e.within("accel"))?;
        finite("g_sensitivity", self.g_sensitivity)?;
        non_negative("mount_misalignment_sigma", self.mount_misalignment_sigma)
    }
}

/// Serialises an infinite `f64` as `null` and reads `null` back as `+∞` (JSON has no infinity).
mod infinite_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub(super) fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        if x.is_infinite() && *x > 0.0 { s.serialize_none() } else { s.serialize_f64(*x) }
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negative_noise_density_names_the_field() {
        let mut spec = ImuSpec::default();
        spec.gyro.noise_density = -1.0;
        let err = spec.validate().unwrap_err();
        assert_eq!(err.field(), "gyro.noise_density");
        assert!(err.to_string().starts_with("gyro.noise_density: must be finite and >= 0"), "{err}");
    }

    #[test]
    fn nan_and_bad_range_are_refused() {
        let mut spec = ImuSpec::default();
        spec.accel.bias_drift_rate = f64::NAN;
        assert_eq!(spec.validate().unwrap_err().field(), "accel.bias_drift_rate");
        let mut spec = ImuSpec::default();
        spec.accel.range = 0.0;
        assert_eq!(spec.validate().unwrap_err().field(), "accel.range");
        let mut spec = ImuSpec::default();
        spec.accel.range = 1.0;
        spec.accel.resolution = 2.0;
        assert_eq!(spec.validate().unwrap_err().field(), "accel.resolution");
        let spec = ImuSpec { mount_misalignment_sigma: -0.1, ..ImuSpec::default() };
        assert_eq!(spec.validate().unwrap_err().field(), "mount_misalignment_sigma");
    }

    #[test]
    fn infinite_range_round_trips_through_json_as_null() {
        let spec = ImuSpec::default();
        let json = serde_json::to_string(&spec).unwrap();
        assert!(json.contains("\"range\":null"), "{json}");
        let back: ImuSpec = serde_json::from_str(&json).unwrap();
        assert_eq!(back, spec);
        let partial: ChannelSpec = serde_json::from_str(r#"{"noise_density": 1e-4, "range": 5.0}"#).unwrap();
        assert_eq!(partial.noise_density, 1e-4);
        assert_eq!(partial.range, 5.0);
        assert_eq!(partial.resolution, 0.0);
        assert!(serde_json::from_str::<ChannelSpec>(r#"{"noise_densty": 1e-4}"#).is_err());
    }
}
