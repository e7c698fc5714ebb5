//! Randomisation around one nominal robot: the domain randomisation of sim-to-real
//! identification, where every drawn robot is a real arm with its parameters perturbed.
//!
//! ```json
//! "robot": {"nominal": {"joints": [...], "tool": {...}},
//!           "randomise": {"mass": 0.1, "inertia": 0.05, "com": 0.005, "damping": 0.2,
//!                         "friction": 0.2, "a": 0.0005, "d": 0.0005,
//!                         "payload": {"mass": {"uniform": [0, 3]}}}}
//! ```
//!
//! `nominal` is a concrete robot (the Python front resolves `"preset": "panda"` and
//! `"urdf": "arm.urdf"` into it). Per joint, independently:
//!
//! - `mass` r: the body's mass and its inertia about the COM both scale by `1 + U(−r, r)` (the same
//!   factor, so a physical body stays one: the shape is kept, the density changes);
//! - `inertia` r: the inertia about the COM scales by a further `1 + U(−r, r)` (a positive scale of
//!   a physical inertia is physical);
//! - `com` s (m): the COM moves by `U(−s, s)` along each axis of the joint frame;
//! - `damping`, `friction` r: scale by `1 + U(−r, r)`;
//! - `a`, `d` s (m), `alpha`, `theta` s (rad): the MDH row's entry moves by `U(−s, s)` (kinematic
//!   tolerances; 0 by default: the kinematics fixed);
//!
//! and `payload` is a payload section whose numbers may be distributions (docs/spec.md). Relative
//! spreads are below 1, absolute ones finite and ≥ 0. The labels of a drawn robot are its exact
//! parameters.

use crate::description::RobotDescription;
use crate::error::SpecError;
use rand::RngExt;
use rand_pcg::Pcg64;
use serde::Deserialize;
use serde_json::Value;

/// How far each parameter of the nominal robot spreads (module docs).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct Spreads {
    mass: f64,
    inertia: f64,
    com: f64,
    damping: f64,
    friction: f64,
    a: f64,
    d: f64,
    alpha: f64,
    theta: f64,
    payload: Option<Value>,
}

/// A nominal robot and its spreads, checked once.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Nominal {
    robot: RobotDescription,
    spreads: Spreads,
}

impl Nominal {
    /// Reads `{"nominal": ..., "randomise": ...}` (`section`, at `path`), or None when the section
    /// is not of this form.
    pub(crate) fn parse(section: &Value, path: &str) -> Result<Option<Self>, SpecError> {
        let Some(map) = section.as_object().filter(|m| m.contains_key("nominal")) else { return Ok(None) };
        let at = |key: &str| if path.is_empty() { key.to_string() } else { format!("{path}.{key}") };
        if let Some(extra) = map.keys().find(|k| !matches!(k.as_str(), "nominal" | "randomise")) {
            return Err(SpecError::unknown_field(path, extra, &["nominal", "randomise"]));
        }
        let robot = RobotDescription::from_json(&map["nominal"].to_string()).map_err(|e| e.within(&at("nominal")))?;
        robot.to_model().map_err(|e| e.within(&at("nominal")))?;
        let spreads: Spreads = match map.get("randomise") {
            Some(v) => crate::error::from_json_text(&v.to_string()).map_err(|e| e.within(&at("randomise")))?,
            None => Spreads::default(),
        };
        spreads.check(&at("randomise"))?;
        let mut robot = robot;
        if spreads.mass > 0.0 || spreads.inertia > 0.0 || spreads.com > 0.0 {
            for (k, joint) in robot.joints.iter_mut().enumerate() {
                if joint.mass.is_none() || joint.inertia.is_none() {
                    let reason = format!(
                        "the nominal's joints[{k}] has no explicit mass and inertia (link geometry?): give mass, com and inertia to randomise them"
                    );
                    return Err(SpecError::invalid(at("randomise"), reason));
                }
                joint.com.get_or_insert([0.0; 3]);
            }
        }
        Ok(Some(Self { robot, spreads }))
    }

    /// The nominal robot.
    pub(crate) fn robot(&self) -> &RobotDescription {
        &self.robot
    }

    /// The payload section to draw (its numbers may be distributions), if the spreads have one.
    pub(crate) fn payload(&self) -> Option<&Value> {
        self.spreads.payload.as_ref()
    }

    /// The nominal robot with its joints perturbed by one draw from `rng` (the structure stream
    /// of a seed); the caller draws the payload next ([`Nominal::payload`]) and validates.
    pub(crate) fn perturbed(&self, rng: &mut Pcg64) -> RobotDescription {
        let s = &self.spreads;
        let mut robot = self.robot.clone();
        let mut factor = |r: f64| if r > 0.0 { 1.0 + rng.random_range(-r..=r) } else { 1.0 };
        for joint in &mut robot.joints {
            let (f_mass, f_inertia) = (factor(s.mass), factor(s.inertia));
            let (f_damping, f_friction) = (factor(s.damping), factor(s.friction));
            if let Some(m) = joint.mass.as_mut() {
                *m *= f_mass;
            }
            if let Some(inertia) = joint.inertia.as_mut() {
                inertia.iter_mut().flatten().for_each(|v| *v *= f_mass * f_inertia);
            }
            joint.damping *= f_damping;
            joint.friction *= f_friction;
        }
        let mut shift = |spread: f64| if spread > 0.0 { rng.random_range(-spread..=spread) } else { 0.0 };
        for joint in &mut robot.joints {
            if let Some(com) = joint.com.as_mut() {
                com.iter_mut().for_each(|c| *c += shift(s.com));
            }
            (joint.alpha, joint.a) = (joint.alpha + shift(s.alpha), joint.a + shift(s.a));
            (joint.theta, joint.d) = (joint.theta + shift(s.theta), joint.d + shift(s.d));
        }
        robot
    }
}

impl Spreads {
    fn check(&self, path: &str) -> Result<(), SpecError> {
        let relative =
            [("mass", self.mass), ("inertia", self.inertia), ("damping", self.damping), ("friction", self.friction)];
        for (key, r) in relative {
            if !(0.0..1.0).contains(&r) {
                return Err(SpecError::invalid(
                    format!("{path}.{key}"),
                    format!("a relative spread in [0, 1), got {r}"),
                ));
            }
        }
        let absolute = [("com", self.com), ("a", self.a), ("d", self.d), ("alpha", self.alpha), ("theta", self.theta)];
        for (key, s) in absolute {
            if !(s.is_finite() && s >= 0.0) {
                return Err(SpecError::invalid(
                    format!("{path}.{key}"),
                    format!("a spread must be finite and >= 0, got {s}"),
                ));
            }
        }
        Ok(())
    }
}
