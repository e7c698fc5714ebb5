//! The dataset part of a spec file: excitation copies and the sensing model.
//!
//! ```json
//! "excitation": {"copies": [
//!     {"name": "ramp", "joints": {"kind": "ramp", "peak": 50}},
//!     {"name": "sine", "joints": [{"kind": "sine", "peak": 50}, {"kind": "zero"}]}],
//!     "no_load_speed": {"revolute": 6.283, "prismatic": 1.0}},
//! "sensing": {"encoder_resolution": 1e-4, "encoder_noise": 0.0, "derivatives": "differentiated",
//!             "effort_noise": 0.5, "imu_noise": true}
//! ```
//!
//! Every copy simulates the same sampled robot under its own excitation (the thesis's three
//! identical beams). `joints` is one profile for every joint or a list, one per joint of the
//! robot (missing ones are `zero`). Profile fields may be distributions, drawn per episode from
//! the excitation stream. Without an `excitation` section a dataset has one copy, `random`:
//! band-limited random efforts on every joint up to the action config's effort scale.
//!
//! `no_load_speed` puts a motor's torque–speed line between the excitation and each
//! effort-driven joint: the joint receives `e(t) − (E/ω₀)·qd`, `E` the action config's effort
//! scale of the joint (its stall effort), `ω₀` the no-load speed (rad/s or m/s) of its kind. A
//! joint driven at `E` with nothing to move runs at `ω₀`. Without it (or for a kind it leaves
//! out) the excitation is an ideal effort source.

use super::excitation::ProfileSpec;
use aaria_robot::NoLoadSpeed;
use aaria_robot::SpecError;
use aaria_robot::sample_value;
use rand_pcg::Pcg64;
use serde::Deserialize;
use serde_json::Value;

/// One copy of the robot and its excitation, as written in the spec (distributions unsampled).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct CopyConfig {
    /// Channel-name prefix, unique among the copies.
    pub name: String,
    /// The `joints` value: a profile, or an array of profiles by joint.
    pub joints: Value,
}

/// How sensors turn the exact signals into measurements (all off by default but the IMUs'
/// own noise, which follows the spec's IMU preset).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensingConfig {
    /// Encoder count, rad (revolute) or m (prismatic); 0 = no quantisation.
    pub encoder_resolution: f64,
    /// Standard deviation of white noise on the angle before quantisation, rad or m.
    pub encoder_noise: f64,
    /// `exact` joint velocities and accelerations, or `differentiated` from the measured angle
    /// (central differences at the output rate, as a controller without tachometers gets them).
    pub derivatives: Derivatives,
    /// Standard deviation of white noise on the efforts, N·m or N.
    pub effort_noise: f64,
    /// Apply the IMU preset's noise (bias, white noise, random walks) to the IMU channels.
    pub imu_noise: bool,
    /// Record the tool frame's origin in the world frame (m, exact, as a motion-capture system
    /// or the envs' observation gives it): channels `{copy}.tool_{x|y|z}` after the IMUs.
    pub tool_position: bool,
}

/// Where joint velocities and accelerations come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Derivatives {
    /// The simulation's exact values.
    #[default]
    Exact,
    /// Central differences of the measured angle.
    Differentiated,
}

impl Default for SensingConfig {
    fn default() -> Self {
        Self {
            encoder_resolution: 0.0,
            encoder_noise: 0.0,
            derivatives: Derivatives::Exact,
            effort_noise: 0.0,
            imu_noise: true,
            tool_position: false,
        }
    }
}

impl SensingConfig {
    /// True when the joint channels are measured exactly.
    pub fn joints_exact(&self) -> bool {
        self.encoder_resolution == 0.0
            && self.encoder_noise == 0.0
            && self.derivatives == Derivatives::Exact
            && self.effort_noise == 0.0
    }

    /// Checks every value; errors name the field under `sensing.`.
    pub fn validate(&self) -> Result<(), SpecError> {
        for (name, v) in [
            ("sensing.encoder_resolution", self.encoder_resolution),
            ("sensing.encoder_noise", self.encoder_noise),
            ("sensing.effort_noise", self.effort_noise),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SpecError::invalid(name, "must be finite and >= 0"));
            }
        }
        Ok(())
    }
}

/// The dataset settings of a spec file.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct DatasetConfig {
    /// The copies, in channel order.
    pub copies: Vec<CopyConfig>,
    /// The motors' no-load speeds.
    pub no_load_speed: NoLoadSpeed,
    /// The sensing model.
    pub sensing: SensingConfig,
}

#[derive(Deserialize)]
struct Sections {
    #[serde(default)]
    excitation: Option<Value>,
    #[serde(default)]
    sensing: SensingConfig,
}

impl DatasetConfig {
    /// Reads the `excitation` and `sensing` sections; errors name the field.
    pub(crate) fn from_file(file: &aaria_robot::SpecFile) -> Result<Self, SpecError> {
        let sections: Sections = file.read()?;
        sections.sensing.validate()?;
        let empty = serde_json::Map::new();
        let excitation = match &sections.excitation {
            None => &empty,
            Some(v) => v.as_object().ok_or_else(|| SpecError::invalid("excitation", "must be an object"))?,
        };
        if let Some(k) = excitation.keys().find(|k| !["copies", "no_load_speed"].contains(&k.as_str())) {
            return Err(SpecError::unknown_field("excitation", k, &["copies", "no_load_speed"]));
        }
        let copies = match excitation.get("copies") {
            None => vec![CopyConfig { name: "random".into(), joints: serde_json::json!({"kind": "random"}) }],
            Some(v) => parse_copies(v)?,
        };
        let no_load_speed =
            excitation.get("no_load_speed").map(NoLoadSpeed::from_value).transpose()?.unwrap_or_default();
        Ok(Self { copies, no_load_speed, sensing: sections.sensing })
    }
}

fn parse_copies(v: &Value) -> Result<Vec<CopyConfig>, SpecError> {
    let list = v
        .as_array()
        .filter(|a| !a.is_empty())
        .ok_or_else(|| SpecError::invalid("excitation.copies", "must be a non-empty array"))?;
    let mut copies: Vec<CopyConfig> = Vec::with_capacity(list.len());
    for (i, c) in list.iter().enumerate() {
        let path = format!("excitation.copies[{i}]");
        let name = c.get("name").and_then(Value::as_str).map_or_else(|| format!("copy{i}"), str::to_string);
        let valid_name =
            !name.is_empty() && name.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-');
        if !valid_name || copies.iter().any(|o| o.name == name) {
            return Err(SpecError::invalid(format!("{path}.name"), "must be unique, letters, digits, _ or -"));
        }
        if let Some(k) = c.as_object().and_then(|o| o.keys().find(|k| !["name", "joints"].contains(&k.as_str()))) {
            return Err(SpecError::unknown_field(&path, k, &["name", "joints"]));
        }
        let joints = c.get("joints").cloned().ok_or_else(|| SpecError::invalid(format!("{path}.joints"), "missing"))?;
        copies.push(CopyConfig { name, joints });
    }
    Ok(copies)
}

impl CopyConfig {
    /// Samples the copy's distributions and returns the profile of each of `n` joints;
    /// `index` is the copy's position (for error paths).
    pub(crate) fn sample(
        &self,
        index: usize,
        n: usize,
        rng: &mut Pcg64,
    ) -> Result<Vec<(String, ProfileSpec)>, SpecError> {
        let path = format!("excitation.copies[{index}].joints");
        let sampled = sample_value(&self.joints, &path, rng)?;
        let parse = |v: &Value, p: String| -> Result<(String, ProfileSpec), SpecError> {
            let spec = ProfileSpec::deserialize(v).map_err(|e| SpecError::invalid(&p, e.to_string()))?;
            Ok((p, spec))
        };
        match &sampled {
            Value::Array(items) => {
                if items.len() > n.max(1) && items.len() > aaria_robot::MAX_DOF {
                    return Err(SpecError::invalid(&path, format!("at most {} profiles", aaria_robot::MAX_DOF)));
                }
                (0..n)
                    .map(|k| match items.get(k) {
                        Some(v) => parse(v, format!("{path}[{k}]")),
                        None => Ok((format!("{path}[{k}]"), ProfileSpec::Zero)),
                    })
                    .collect()
            }
            one => (0..n).map(|_| parse(one, path.clone())).collect(),
        }
    }
}
