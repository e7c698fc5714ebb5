//! The excitation task's estimator: the measured rows are the physics' (with almost no noise the
//! estimate finds the true efforts), the prior is the nominal robot, rewards sum to the error's
//! reduction, and the information part grows.

use aaria_env::{Batch, Part};

/// Joint slots of the shipped specs (six, as for every spec of up to six joint rows).
const SLOTS: usize = aaria_robot::MIN_JOINT_SLOTS;

const SPEC: &str = include_str!("../../../python/aaria/specs/aaria-excite-v0.json");

fn with_task(fields: &str) -> String {
    let mut spec: serde_json::Value = serde_json::from_str(SPEC).unwrap();
    spec["task"] = serde_json::from_str(fields).unwrap();
    spec.to_string()
}

/// Deterministic swinging torques, different per joint.
fn swing(num_envs: usize, t: usize) -> Vec<f32> {
    (0..num_envs * SLOTS)
        .map(|i| {
            let k = (i % SLOTS) as f32;
            (0.9 * (0.07 * t as f32 * (1.0 + 0.3 * k) + k).sin()).clamp(-1.0, 1.0)
        })
        .collect()
}

#[test]
fn nearly_noiseless_measurements_identify_the_efforts() {
    let spec = with_task(r#"{"kind": "excite", "effort_noise": 1e-7}"#);
    let mut batch = Batch::new(&spec, 6, 11).unwrap();
    let start: Vec<f64> = (0..6).map(|i| batch.sim(i).estimate_error()).collect();
    for t in 0..200 {
        batch.step(&swing(6, t), None).unwrap();
        for i in 0..6 {
            let (e, reward) = (batch.sim(i).estimate_error(), batch.outcomes()[i].reward);
            assert!(e.is_finite() && e >= 0.0 && reward.is_finite(), "env {i}, step {t}: error {e}, reward {reward}");
        }
    }
    for (i, e0) in start.iter().enumerate() {
        let e = batch.sim(i).estimate_error();
        assert!(*e0 > 0.01, "env {i}: the nominal robot is not the truth (e0 = {e0})");
        assert!(e < 1e-4, "env {i}: exact rows must identify the efforts, e = {e} (e0 = {e0})");
    }
}

#[test]
fn the_prior_is_the_nominal_robot_and_rewards_sum_to_the_reduction() {
    let mut batch = Batch::new(SPEC, 4, 3).unwrap();
    let start: Vec<f64> = (0..4).map(|i| batch.sim(i).estimate_error()).collect();
    let mut rewards = [0.0; 4];
    for t in 0..50 {
        batch.step(&swing(4, t), None).unwrap();
        for (r, o) in rewards.iter_mut().zip(batch.outcomes()) {
            *r += o.reward_task;
        }
    }
    for i in 0..4 {
        let estimator = batch.sim(i).estimator().expect("the excite task keeps an estimator");
        let model = batch.sim(i).model();
        let expected = model.n_bodies() * 10 + model.nv();
        assert_eq!(estimator.n_params(), expected);
        assert_eq!(estimator.truth().len(), expected);
        let e = batch.sim(i).estimate_error();
        assert!(((start[i] / e).ln() - rewards[i]).abs() < 1e-9, "env {i}: rewards sum to ln(e0 / e)");
        assert!(e < start[i], "env {i}: 50 steps of data improve the estimate ({} -> {e})", start[i]);
    }
}

#[test]
fn the_information_part_starts_at_zero_and_grows() {
    let mut batch = Batch::new(SPEC, 1, 5).unwrap();
    let start = batch.layout().start(Part::Information).unwrap();
    let read = |b: &Batch| b.observations()[start..start + 66].to_vec();
    let before = read(&batch);
    assert!(before.iter().all(|&v| v == 0.0));
    batch.step(&swing(1, 0), None).unwrap();
    let after_one = read(&batch);
    for t in 1..20 {
        batch.step(&swing(1, t), None).unwrap();
    }
    let after = read(&batch);
    assert!(after_one.iter().zip(&after).all(|(a, b)| b >= a));
    assert!(after.iter().sum::<f32>() > after_one.iter().sum::<f32>());
}

#[test]
fn the_kinematics_part_shows_the_dh_table() {
    let batch = Batch::new(SPEC, 1, 9).unwrap();
    let start = batch.layout().start(Part::Dh).unwrap();
    let robot = batch.sim(0).robot().unwrap();
    let dh = &batch.observations()[start..start + 34];
    for (k, joint) in robot.joints.iter().enumerate() {
        assert_eq!(dh[5 * k + 2], joint.a as f32);
        assert_eq!(dh[5 * k + 4], joint.d as f32);
    }
    assert_eq!(dh[5 * robot.joints.len()], 0.0, "a slot without a joint is zeros");
    assert_eq!(dh[31], robot.tool.unwrap().a as f32);
}

#[test]
fn bad_task_settings_name_the_field() {
    for (task, path) in [
        (r#"{"kind": "excite", "effort_noise": 0}"#, "task.effort_noise"),
        (r#"{"kind": "excite", "validation_states": 0}"#, "task.validation_states"),
    ] {
        let err = Batch::new(&with_task(task), 1, 0).unwrap_err();
        assert!(err.to_string().contains(path), "{err}");
    }
    let mut spec: serde_json::Value = serde_json::from_str(SPEC).unwrap();
    spec["observation"] = serde_json::json!({"parts": ["dh"]});
    spec["task"] = serde_json::json!({"kind": "sysid"});
    let err = Batch::new(&spec.to_string(), 1, 0).unwrap_err();
    assert!(err.to_string().contains("excitation task"), "{err}");
}
