//! Motion control from actions and the choice of observation parts.

use aaria_dynamics::{Data, rnea};
use aaria_env::{Batch, BatchError, Part};
use std::f64::consts::PI;

/// Joint slots of the shipped specs (six, as for every spec of up to six joint rows).
const SLOTS: usize = aaria_robot::MIN_JOINT_SLOTS;

/// Two motion-controlled joints: a base yaw joint (no limits) and a horizontal-axis joint limited
/// to ±1 rad that gravity loads.
const MOTION: &str = r#"{
  "robot": {"gravity": [0, 0, -9.81], "joints": [
    {"type": "revolute", "control": "motion", "d": 0.2, "mass": 1.0, "com": [0, 0, -0.1],
     "inertia": [[0.01,0,0],[0,0.01,0],[0,0,0.002]]},
    {"type": "revolute", "control": "motion", "alpha": 1.5707963267948966, "limits": [-1, 1], "damping": 0.5,
     "mass": 2.0, "com": [0.2, 0, 0], "inertia": [[0.001,0,0],[0,0.03,0],[0,0,0.03]]}
  ]},
  "simulation": {"dt": 0.001, "substeps": 10, "integrator": "rk4", "duration": 3.0},
  "action": {"revolute_effort": 20.0, "motion_bandwidth": 10.0},
  "task": {"kind": "reach"}
}"#;

fn column(batch: &Batch, part: Part) -> Vec<f64> {
    let start = batch.layout().start(part).unwrap();
    batch.observations()[start..start + SLOTS].iter().map(|&v| f64::from(v)).collect()
}

#[test]
fn motion_controlled_joints_reach_their_targets_and_report_the_torque_they_need() {
    let mut batch = Batch::new(MOTION, 1, 5).unwrap();
    let action = [0.5, -0.5, 0.9, 0.9, 0.9, 0.9];
    let mut previous_error = f64::INFINITY;
    for t in 0..200 {
        batch.step(&action, None).unwrap();
        let q = column(&batch, Part::Q);
        let error = (q[0] - PI / 2.0).abs() + (q[1] + 0.5).abs();
        assert!(error <= previous_error + 1e-12, "critically damped: no overshoot (step {t})");
        previous_error = error;
    }
    let (q, qd) = (column(&batch, Part::Q), column(&batch, Part::Qd));
    assert!((q[0] - PI / 2.0).abs() < 1e-6, "-1..1 spans ±π without limits: {}", q[0]);
    assert!((q[1] + 0.5).abs() < 1e-6, "-1..1 spans the limits: {}", q[1]);
    assert!(qd[..2].iter().all(|v| v.abs() < 1e-5));
    let model = batch.sim(0).robot().unwrap().to_model().unwrap();
    let mut data = Data::new(&model);
    let gravity = rnea(&model, &mut data, &q[..2], &[0.0; 2], &[0.0; 2]).unwrap().to_vec();
    let effort = column(&batch, Part::Effort);
    assert!(gravity[1].abs() > 1.0, "the test needs a loaded joint");
    for k in 0..2 {
        assert!((effort[k] * 20.0 - gravity[k]).abs() < 1e-4 * (1.0 + gravity[k].abs()), "joint {k}");
    }
}

#[test]
fn observation_parts_choose_and_order_the_slices() {
    let spec = MOTION.replace(r#""task""#, r#""observation": {"parts": ["qdd", "q", "target"]}, "task""#);
    let batch = Batch::new(&spec, 2, 0).unwrap();
    let names: Vec<_> = batch.layout().named().collect();
    assert_eq!(names, [("q", 0, 6), ("qdd", 6, 12), ("target", 12, 15)]);
    assert_eq!(batch.observations().len(), 2 * 15);
    let bad = MOTION.replace(r#""task""#, r#""observation": {"parts": ["q", "imu"]}, "task""#);
    match Batch::new(&bad, 1, 0) {
        Err(BatchError::Spec(e)) => assert_eq!(e.path(), "observation.parts[1]"),
        other => panic!("expected a spec error, got {other:?}"),
    }
}

/// The `qdd` part is the acceleration at the observed state: over a short control step the
/// velocity change matches the trapezoid of the observed accelerations (entries stay inside the
/// ±100 observation bound here).
#[test]
fn observed_accelerations_integrate_to_the_observed_velocities() {
    let spec = MOTION
        .replace(r#""control": "motion", "#, "")
        .replace(r#""substeps": 10"#, r#""substeps": 1"#)
        .replace(r#""dt": 0.001"#, r#""dt": 0.0001"#)
        .replace(r#""task""#, r#""observation": {"parts": ["qd", "qdd"]}, "task""#);
    let mut batch = Batch::new(&spec, 1, 2).unwrap();
    let action = [0.3, -0.1, 0.0, 0.0, 0.0, 0.0];
    batch.step(&action, None).unwrap(); // the reset state's accelerations are those of a zero action
    for _ in 0..100 {
        let (qd0, qdd0) = (column(&batch, Part::Qd), column(&batch, Part::Qdd));
        batch.step(&action, None).unwrap();
        let (qd1, qdd1) = (column(&batch, Part::Qd), column(&batch, Part::Qdd));
        for k in 0..2 {
            let predicted = qd0[k] + 0.5e-4 * (qdd0[k] + qdd1[k]);
            assert!((qd1[k] - predicted).abs() < 1e-3 * (1e-3 + (qd1[k] - qd0[k]).abs()), "joint {k}");
        }
    }
}

#[test]
fn relative_targets_hold_at_zero_and_move_by_at_most_the_step() {
    let spec =
        MOTION.replace(r#""motion_bandwidth": 10.0"#, r#""motion_bandwidth": 10.0, "motion_targets": "relative""#);
    let mut batch = Batch::new(&spec, 1, 3).unwrap();
    let q0 = column(&batch, Part::Q);
    for _ in 0..50 {
        batch.step(&[0.0; SLOTS], None).unwrap();
    }
    assert_eq!(column(&batch, Part::Q), q0, "action 0 holds a joint at rest");
    let mut previous = q0[1];
    for t in 0..300 {
        batch.step(&[0.0, 1.0, 0.0, 0.0, 0.0, 0.0], None).unwrap();
        let q = column(&batch, Part::Q)[1];
        assert!(q >= previous - 1e-9 && q - previous <= 0.2 + 1e-9, "step {t}: {previous} -> {q}");
        assert!(q <= 1.0 + 1e-6, "targets stay within the limits");
        previous = q;
    }
    assert!((previous - 1.0).abs() < 1e-3, "ends on the upper limit: {previous}");
}
