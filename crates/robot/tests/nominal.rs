//! Randomisation around a nominal robot (`{"nominal": ..., "randomise": ...}`, src/nominal.rs):
//! draws stay within their spreads and keep bodies physical; bad spreads name their field.

use aaria_robot::RobotSpec;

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
    let spread =
        masses.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - masses.iter().cloned().fold(f64::INFINITY, f64::min);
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
        // A drawn payload the model refuses names the spread that drew it, not the drawn robot.
        (r#"{"payload": {"mass": {"uniform": [-2, -1]}}}"#, "robot.randomise.payload"),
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

#[test]
fn spreads_need_explicit_bodies() {
    let geometric = r#"{"joints": [{"type": "revolute", "d": 0.1,
        "link": {"density": 2700, "width": 0.04, "height": 0.04, "radius": 0.02}}], "tool": {"a": 0.3}}"#;
    let text = format!(r#"{{"robot": {{"nominal": {geometric}, "randomise": {{"mass": 0.1}}}}}}"#);
    let err = RobotSpec::parse(&text).unwrap_err();
    assert_eq!(err.path(), "robot.randomise", "{err}");
    let only_damping = format!(r#"{{"robot": {{"nominal": {geometric}, "randomise": {{"damping": 0.1}}}}}}"#);
    assert!(RobotSpec::parse(&only_damping).unwrap().sample(0).is_ok());
}
