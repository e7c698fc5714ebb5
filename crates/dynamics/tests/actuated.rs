//! Dynamics in actuator efforts (passive forces acting), the rollout, and the lane step, against
//! the rigid-body algorithms and the scalar stepper they are built from.

mod common;

use aaria_dynamics::{
    Actuation, BatchData, Data, Integrator, JointKind, LANES, Model, NoDrive, State, StepOptions, aba,
    actuated_forward, actuated_forward_batch, actuated_hybrid, actuated_inverse, damped_net_lanes, euler_step_lanes,
    passive_forces, rollout, step,
};

/// Five joints of mixed kinds with damping and friction: every passive term is non-zero.
fn passive_chain(seed: u64) -> Model {
    common::chain_with(5, seed, |i, j| {
        j.kind = if i == 2 { JointKind::Prismatic } else { JointKind::Revolute };
        j.damping = 0.3 + 0.2 * i as f64;
        j.friction = 0.1 * (i + 1) as f64;
    })
}

fn state(rng: &mut common::Rng, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut draw = || (0..n).map(|_| rng.uniform(-1.5, 1.5)).collect::<Vec<_>>();
    (draw(), draw(), draw())
}

#[test]
fn forward_is_aba_under_effort_plus_passive_and_inverse_undoes_it() {
    for seed in 1..6 {
        let model = passive_chain(seed);
        let mut data = Data::new(&model);
        let (q, qd, effort) = state(&mut common::Rng(seed * 7), 5);
        let qdd = actuated_forward(&model, &mut data, &q, &qd, &effort).unwrap().to_vec();
        let mut passive = vec![0.0; 5];
        passive_forces(&model, &qd, &mut passive);
        assert!(passive.iter().all(|p| p.abs() > 0.1), "every joint feels damping and friction: {passive:?}");
        let net: Vec<f64> = effort.iter().zip(&passive).map(|(e, p)| e + p).collect();
        assert_eq!(aba(&model, &mut data, &q, &qd, &net).unwrap(), &qdd[..]);
        let back = actuated_inverse(&model, &mut data, &q, &qd, &qdd).unwrap();
        for (b, e) in back.iter().zip(&effort) {
            assert!((b - e).abs() < 1e-9, "seed {seed}: inverse {b} vs effort {e}");
        }
    }
}

#[test]
fn hybrid_gives_the_efforts_the_motion_joints_need() {
    let model = common::chain_with(4, 3, |i, j| {
        j.kind = JointKind::Revolute;
        j.damping = 0.5;
        j.friction = 0.2;
        if i % 2 == 1 {
            j.actuation = Actuation::Motion;
        }
    });
    let mut data = Data::new(&model);
    let (q, qd, u) = state(&mut common::Rng(5), 4);
    actuated_hybrid(&model, &mut data, &q, &qd, &u).unwrap();
    let (qdd, tau) = (data.qdd.clone(), data.tau.clone());
    for k in 0..4 {
        if k % 2 == 1 {
            assert_eq!(qdd[k], u[k], "a motion-controlled joint follows its acceleration");
        } else {
            assert_eq!(tau[k], u[k], "an effort-controlled joint's actuator gives its effort");
        }
    }
    // The same motion from those actuator efforts, every joint effort-controlled.
    let back = actuated_inverse(&model, &mut data, &q, &qd, &qdd).unwrap();
    for (b, t) in back.iter().zip(&tau) {
        assert!((b - t).abs() < 1e-9, "inverse {b} vs hybrid effort {t}");
    }
}

#[test]
fn the_batch_equals_the_scalar_path_row_by_row() {
    let model = common::chain_with(6, 9, |i, j| {
        j.kind = JointKind::Revolute;
        j.damping = 0.1 * i as f64;
        j.friction = 0.05;
    });
    let rows = 7; // not a multiple of the lane count
    let mut rng = common::Rng(11);
    let mut draw = || (0..rows * 6).map(|_| rng.uniform(-2.0, 2.0)).collect::<Vec<_>>();
    let (q, qd, effort) = (draw(), draw(), draw());
    let mut qdd = vec![0.0; rows * 6];
    actuated_forward_batch(&model, &mut BatchData::new(&model), &q, &qd, &effort, &mut qdd).unwrap();
    let mut data = Data::new(&model);
    for r in 0..rows {
        let s = r * 6..(r + 1) * 6;
        let one = actuated_forward(&model, &mut data, &q[s.clone()], &qd[s.clone()], &effort[s.clone()]).unwrap();
        for (a, b) in qdd[s].iter().zip(one) {
            assert!((a - b).abs() < 1e-9 * b.abs().max(1.0), "row {r}: batch {a} vs scalar {b}");
        }
    }
    let err = actuated_forward_batch(&model, &mut BatchData::new(&model), &q, &qd, &effort[1..], &mut qdd);
    assert!(err.is_err(), "a short effort array is an error, not a panic");
}

#[test]
fn rollout_records_the_start_and_every_step() {
    let model = passive_chain(2);
    let opts = StepOptions { dt: 1e-3, substeps: 5, integrator: Integrator::Exponential };
    let (q0, qd0, effort) = state(&mut common::Rng(4), 5);
    let traj = rollout(&model, &q0, &qd0, &effort, false, 20, &opts).unwrap();
    assert_eq!((traj.t.len(), traj.q.len(), traj.tau.len()), (21, 105, 105));
    assert_eq!(&traj.q[..5], &q0[..]);
    let (mut data, mut s) = (Data::new(&model), State { t: 0.0, q: q0.clone(), qd: qd0.clone() });
    for k in 0..20 {
        step(&model, &mut data, &mut s, &effort, &NoDrive, &opts).unwrap();
        assert_eq!(&traj.q[(k + 1) * 5..(k + 2) * 5], &s.q[..], "row {} is the state after step {k}", k + 1);
    }
    assert!((traj.t[20] - 0.1).abs() < 1e-12);
    // Bad sizes and impossible lengths are errors.
    assert!(rollout(&model, &q0, &qd0, &effort, true, 0, &opts).is_err());
    assert!(rollout(&model, &q0, &qd0, &effort[..4], false, 3, &opts).is_err());
    assert!(rollout(&model, &q0, &qd0, &effort, false, usize::MAX, &opts).is_err());
    assert!(rollout(&model, &q0, &qd0, &effort, false, 1 << 60, &opts).is_err());
}

#[test]
fn the_lane_euler_step_is_the_scalar_euler_step_of_each_lane() {
    let models: Vec<Model> = (0..LANES as u64)
        .map(|seed| {
            common::chain_with(3, 20 + seed, |_, j| {
                j.kind = JointKind::Revolute;
                j.damping = 0.0;
            })
        })
        .collect();
    let lanes: [&Model; LANES] = std::array::from_fn(|l| &models[l]);
    let mut data = BatchData::new(lanes[0]);
    data.set_lanes(lanes[0], lanes).unwrap();
    let mut rng = common::Rng(8);
    let mut draw = || (0..3).map(|_| std::array::from_fn(|_| rng.uniform(-1.0, 1.0))).collect::<Vec<[f64; LANES]>>();
    let (mut q, mut qd, effort) = (draw(), draw(), draw());
    let (q0, qd0) = (q.clone(), qd.clone());
    let mut net = vec![[0.0; LANES]; 3];
    damped_net_lanes(&effort, &[[0.0; LANES]; 3], &qd, &mut net);
    let mut qdd = vec![[0.0; LANES]; 3];
    let h = 1e-3;
    euler_step_lanes(lanes[0], &mut data, &mut q, &mut qd, &net, &mut qdd, h).unwrap();
    let opts = StepOptions { dt: h, substeps: 1, integrator: Integrator::SemiImplicitEuler };
    for (l, model) in models.iter().enumerate() {
        let column = |x: &[[f64; LANES]]| x.iter().map(|v| v[l]).collect::<Vec<f64>>();
        let mut s = State { t: 0.0, q: column(&q0), qd: column(&qd0) };
        step(model, &mut Data::new(model), &mut s, &column(&effort), &NoDrive, &opts).unwrap();
        for (a, b) in column(&q).iter().chain(&column(&qd)).zip(s.q.iter().chain(&s.qd)) {
            assert!((a - b).abs() < 1e-12, "lane {l}: {a} vs scalar {b}");
        }
    }
}
