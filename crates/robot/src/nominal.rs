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

use crate::description::{PayloadDescription, RobotDescription};
use crate::error::SpecError;
use crate::spec::sample_value;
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
        Ok(Some(Self { robot, spreads }))
    }

    /// The nominal robot.
    pub(crate) fn robot(&self) -> &RobotDescription {
        &self.robot
    }

    /// The robot of one draw from `rng` (the structure stream of a seed).
    pub(crate) fn sample(&self, rng: &mut Pcg64, path: &str) -> Result<RobotDescription, SpecError> {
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
        if let Some(payload) = &s.payload {
            let at =
                if path.is_empty() { "randomise.payload".to_string() } else { format!("{path}.randomise.payload") };
            let drawn = sample_value(payload, &at, rng)?;
            let payload: PayloadDescription =
                crate::error::from_json_text(&drawn.to_string()).map_err(|e| e.within(&at))?;
            robot.payload = Some(payload);
        }
        robot.to_model().map_err(|e| if path.is_empty() { e } else { e.within(path) })?;
        Ok(robot)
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

#[cfg(test)]
mod tests {
    use crate::spec::RobotSpec;

    const NOMINAL: &str = r#"{"joints": [
        {"type": "revolute", "alpha": 0.0, "a": 0.0, "d": 0.3, "mass": 2.0, "com": [0.0, 0.0, -0.1],
         "inertia": [[0.02, 0.001, 0.0], [0.001, 0.025, 0.0], [0.0, 0.0, 0.01]], "damping": 0.5},
        {"type": "revolute", "alpha": 1.5707963267948966, "a": 0.4, "d": 0.0, "mass": 1.0,
         "com": [0.2, 0.0, 0.0], "inertia": [[0.001, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]],
         "friction": 0.2}]}"#;

    fn spec(randomise: &str) -> RobotSpec {
        RobotSpec::parse(&format!(r#"{{"robot": {{"nominal": {NOMINAL}, "randomise": {randomise}}}}}"#)).unwrap()
    }

    #[test]
    fn draws_stay_within_their_spreads_and_keep_the_body_physical() {
        let robots = spec(
            r#"{"mass": 0.2, "com": 0.01, "damping": 0.3, "friction": 0.1, "payload": {"mass": {"uniform": [0, 2]}}}"#,
        );
        let nominal = robots.nominal().unwrap().clone();
        let mut masses = Vec::new();
        for seed in 0..200 {
            let robot = robots.sample(seed).unwrap();
            assert_eq!(robot, robots.sample(seed).unwrap(), "same seed, same robot");
            for (j, n) in robot.joints.iter().zip(&nominal.joints) {
                let f = j.mass.unwrap() / n.mass.unwrap();
                assert!((0.8..=1.2).contains(&f), "mass factor {f}");
                // The inertia scales with the mass: the same body at another density.
                for (row, nrow) in j.inertia.unwrap().iter().zip(&n.inertia.unwrap()) {
                    for (v, nv) in row.iter().zip(nrow) {
                        assert!((v - nv * f).abs() <= 1e-15 * nv.abs().max(1.0));
                    }
                }
                for (c, nc) in j.com.unwrap().iter().zip(&n.com.unwrap()) {
                    assert!((c - nc).abs() <= 0.01);
                }
                assert_eq!((j.alpha, j.a, j.theta, j.d), (n.alpha, n.a, n.theta, n.d), "kinematics fixed");
                assert!(j.damping >= 0.7 * n.damping && j.damping <= 1.3 * n.damping);
            }
            let payload = robot.payload.unwrap().mass;
            assert!((0.0..=2.0).contains(&payload));
            masses.push(robot.joints[0].mass.unwrap());
        }
        let spread = masses.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - masses.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(spread > 0.7, "the draws cover the spread: {spread}");
    }

    #[test]
    fn kinematic_tolerances_move_the_rows() {
        let robots = spec(r#"{"a": 0.001, "alpha": 0.002}"#);
        let nominal = robots.nominal().unwrap().joints[1].clone();
        let drawn = robots.sample(3).unwrap().joints[1].clone();
        assert!(drawn.a != nominal.a && (drawn.a - nominal.a).abs() <= 0.001);
        assert!(drawn.alpha != nominal.alpha && (drawn.alpha - nominal.alpha).abs() <= 0.002);
        assert_eq!(drawn.mass, nominal.mass);
    }

    #[test]
    fn bad_spreads_and_nominals_name_their_field() {
        let cases = [
            (r#"{"mass": 1.5}"#, "robot.randomise.mass"),
            (r#"{"com": -0.1}"#, "robot.randomise.com"),
            (r#"{"mass_": 0.1}"#, "robot.randomise.mass_"),
            (r#"{"payload": {"mass": {"uniform": [1, 0]}}}"#, "robot.randomise.payload.mass.uniform"),
        ];
        for (randomise, path) in cases {
            let text = format!(r#"{{"robot": {{"nominal": {NOMINAL}, "randomise": {randomise}}}}}"#);
            let err = RobotSpec::parse(&text).and_then(|s| s.sample(0)).unwrap_err();
            assert_eq!(err.path(), path, "{err}");
        }
        let bad = NOMINAL.replace("\"mass\": 2.0", "\"mass\": -2.0");
        let err = RobotSpec::parse(&format!(r#"{{"robot": {{"nominal": {bad}}}}}"#)).unwrap_err();
        assert!(err.path().starts_with("robot.nominal.joints[0]"), "{err}");
        let err = RobotSpec::parse(&format!(r#"{{"robot": {{"nominal": {NOMINAL}, "extra": 1}}}}"#)).unwrap_err();
        assert_eq!(err.path(), "robot.extra", "{err}");
    }
}
