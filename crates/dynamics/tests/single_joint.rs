//! The closed form of one-joint robots against ABA and the general exponential integrator.
mod common;

use aaria_dynamics::exponential::ModeWeights;
use aaria_dynamics::{Data, Integrator, JointKind, Model, NoDrive, SingleJoint, State, StepOptions, aba, advance};
use glam::DVec3;

/// One-joint robots of both kinds with random bodies, placements, gravity and damping.
fn one_joint_robots() -> Vec<Model> {
    (0..40)
        .map(|seed| {
            let mut rng = common::Rng(1000 + seed);
            let gravity = DVec3::new(rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), rng.uniform(-12.0, 0.0));
            let damping = rng.uniform(0.0, 60.0);
            let model = common::chain_with(1, seed, |_, j| {
                j.kind = if seed % 3 == 0 { JointKind::Prismatic } else { JointKind::Revolute };
                j.damping = damping;
            });
            Model::new(model.joints().to_vec(), gravity, None, model.payload()).unwrap()
        })
        .collect()
}

#[test]
fn closed_form_acceleration_equals_aba() {
    for model in one_joint_robots() {
        let joint = SingleJoint::new(&model).expect("a one-joint robot has a closed form");
        let mut data = Data::new(&model);
        let mut rng = common::Rng(7);
        for _ in 0..50 {
            let (q, qd, effort) = (rng.uniform(-7.0, 7.0), rng.uniform(-5.0, 5.0), rng.uniform(-40.0, 40.0));
            let net = effort - model.joint_of_dof(0).damping * qd;
            let want = aba(&model, &mut data, &[q], &[qd], &[net]).unwrap()[0];
            let got = joint.acceleration(q, qd, effort);
            assert!((got - want).abs() <= 1e-10 * want.abs().max(1.0), "q {q}: {got} vs ABA {want}");
        }
    }
}

#[test]
fn closed_form_step_equals_the_general_exponential_integrator() {
    // Constant effort over the step: the general integrator holds it, the closed form is told so.
    for model in one_joint_robots() {
        let joint = SingleJoint::new(&model).unwrap();
        let mut data = Data::new(&model);
        // The last case moves more than 0.1 rad per half step (the other branch of the stages).
        for &(h, effort, qd0) in &[(1e-3, 3.0, -1.3), (5e-3, -20.0, 0.7), (2e-2, 11.0, -1.3), (2e-2, 0.0, 30.0)] {
            let mut state = State { t: 0.0, q: vec![0.4], qd: vec![qd0] };
            let weights = ModeWeights::new(joint.damping_rate(), h);
            let (mut q, mut qd) = (0.4, qd0);
            for _ in 0..20 {
                let opts = StepOptions { dt: h, substeps: 1, integrator: Integrator::Exponential };
                advance(&model, &mut data, &mut state, &[effort], &NoDrive, &opts).unwrap();
                (q, qd) = joint.exponential_step(&weights, q, qd, [effort; 3]);
            }
            let scale = state.qd[0].abs().max(1.0);
            assert!((q - state.q[0]).abs() < 1e-11 * scale, "h {h}: q {q} vs {}", state.q[0]);
            assert!((qd - state.qd[0]).abs() < 1e-11 * scale, "h {h}: qd {qd} vs {}", state.qd[0]);
        }
    }
}

#[test]
fn robots_of_more_joints_have_no_closed_form() {
    assert!(SingleJoint::new(&common::chain(2, 3)).is_none());
}
