//! The analytic derivatives of inverse dynamics ([`rnea_derivatives`]) equal central finite
//! differences of [`rnea`] to their truncation error, on random chains of revolute, prismatic and
//! fixed joints with a payload-free tool, and `∂τ/∂q̇` is linear in the velocities as it must be.

mod common;

use aaria_dynamics::{
    Actuation, Data, JointKind, Model, actuated_forward, actuated_forward_derivatives, actuated_hybrid,
    actuated_hybrid_derivatives, rnea, rnea_derivatives,
};
use common::Rng;

fn chain(seed: u64) -> Model {
    let mut rng = Rng(seed ^ 0xd1ff);
    let n = 1 + (rng.next_u64() % 8) as usize;
    common::chain_with(n, seed, |i, j| {
        if i > 0 && rng.uniform(0.0, 1.0) < 0.15 {
            j.kind = JointKind::Fixed;
        }
    })
}

/// Central differences of `rnea` in `q` (`by_q`) or `qd`, column by column, row-major `n × n`.
fn finite_differences(model: &Model, x: [&[f64]; 3], by_q: bool) -> Vec<f64> {
    let n = model.nv();
    let mut data = Data::new(model);
    let h = 1e-6;
    let mut out = vec![0.0; n * n];
    for j in 0..n {
        let mut tau = [vec![], vec![]];
        for (s, sign) in [1.0, -1.0].into_iter().enumerate() {
            let (mut q, mut qd) = (x[0].to_vec(), x[1].to_vec());
            if by_q {
                q[j] += sign * h
            } else {
                qd[j] += sign * h
            }
            tau[s] = rnea(model, &mut data, &q, &qd, x[2]).unwrap().to_vec();
        }
        for k in 0..n {
            out[k * n + j] = (tau[0][k] - tau[1][k]) / (2.0 * h);
        }
    }
    out
}

#[test]
fn derivatives_equal_finite_differences_of_rnea() {
    for seed in 0..60 {
        let model = chain(seed);
        let n = model.nv();
        if n == 0 {
            continue;
        }
        let mut rng = Rng(seed + 1000);
        let mut draw = || (0..n).map(|_| rng.uniform(-1.5, 1.5)).collect::<Vec<f64>>();
        let (q, qd, qdd) = (draw(), draw(), draw());
        let mut data = Data::new(&model);
        let (mut dq, mut dqd) = (vec![0.0; n * n], vec![0.0; n * n]);
        rnea_derivatives(&model, &mut data, (&q, &qd, &qdd), &mut dq, &mut dqd).unwrap();
        for (name, analytic, by_q) in [("dq", &dq, true), ("dqd", &dqd, false)] {
            let numeric = finite_differences(&model, [&q, &qd, &qdd], by_q);
            let scale = numeric.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            for (e, (a, f)) in analytic.iter().zip(&numeric).enumerate() {
                assert!((a - f).abs() <= 1e-6 * scale, "seed {seed} {name}[{}][{}]: {a} vs {f}", e / n, e % n);
            }
        }
        let mass = data.mass_matrix.clone();
        let crba = aaria_dynamics::crba(&model, &mut Data::new(&model), &q).unwrap().to_vec();
        for (a, b) in mass.iter().zip(&crba) {
            assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "seed {seed}: the mass matrix left in data is crba's");
        }
        let tau = rnea(&model, &mut data, &q, &qd, &qdd).unwrap().to_vec();
        assert_eq!(data.tau, tau, "rnea's results stay in data");
    }
}

#[test]
fn velocity_derivatives_vanish_at_rest() {
    let model = chain(7);
    let n = model.nv();
    let zeros = vec![0.0; n];
    let mut data = Data::new(&model);
    let (mut dq, mut dqd) = (vec![0.0; n * n], vec![0.0; n * n]);
    rnea_derivatives(&model, &mut data, (&vec![0.3; n], &zeros, &zeros), &mut dq, &mut dqd).unwrap();
    assert!(dqd.iter().all(|v| v.abs() < 1e-12), "Coriolis terms are quadratic in qd: no slope at rest");
    assert!(rnea_derivatives(&model, &mut data, (&zeros, &zeros, &zeros), &mut dq[..1], &mut dqd).is_err() || n == 1);
}

/// Central differences of `actuated_forward` in argument `which` (0: q, 1: qd, 2: effort).
fn forward_differences(model: &Model, x: [&[f64]; 3], which: usize) -> Vec<f64> {
    let n = model.nv();
    let mut data = Data::new(model);
    let h = 1e-6;
    let mut out = vec![0.0; n * n];
    for j in 0..n {
        let mut qdd = [vec![], vec![]];
        for (s, sign) in [1.0, -1.0].into_iter().enumerate() {
            let mut args = [x[0].to_vec(), x[1].to_vec(), x[2].to_vec()];
            args[which][j] += sign * h;
            qdd[s] = actuated_forward(model, &mut data, &args[0], &args[1], &args[2]).unwrap().to_vec();
        }
        for k in 0..n {
            out[k * n + j] = (qdd[0][k] - qdd[1][k]) / (2.0 * h);
        }
    }
    out
}

#[test]
fn forward_dynamics_derivatives_equal_finite_differences() {
    for seed in 0..40 {
        let mut rng = Rng(seed + 77);
        let base = chain(seed);
        let n = base.nv();
        let model = {
            let mut edit = Rng(seed + 5);
            common::chain_with(base.n_bodies(), seed, |i, j| {
                if i > 0 && base.joints()[i].kind == JointKind::Fixed {
                    j.kind = JointKind::Fixed;
                }
                j.damping = edit.uniform(0.0, 3.0);
                j.friction = edit.uniform(0.0, 0.5);
            })
        };
        assert_eq!(model.nv(), n);
        let mut draw = || (0..n).map(|_| rng.uniform(-1.5, 1.5)).collect::<Vec<f64>>();
        let (q, qd, effort) = (draw(), draw(), draw());
        let mut data = Data::new(&model);
        let (mut dq, mut dqd, mut de) = (vec![0.0; n * n], vec![0.0; n * n], vec![0.0; n * n]);
        actuated_forward_derivatives(&model, &mut data, (&q, &qd, &effort), [&mut dq, &mut dqd, &mut de]).unwrap();
        let qdd = actuated_forward(&model, &mut Data::new(&model), &q, &qd, &effort).unwrap().to_vec();
        assert_eq!(data.qdd, qdd, "the accelerations stay in data");
        for (which, analytic) in [&dq, &dqd, &de].into_iter().enumerate() {
            let numeric = forward_differences(&model, [&q, &qd, &effort], which);
            let scale = numeric.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            for (e, (a, f)) in analytic.iter().zip(&numeric).enumerate() {
                assert!((a - f).abs() <= 1e-5 * scale, "seed {seed} arg {which} [{}][{}]: {a} vs {f}", e / n, e % n);
            }
        }
    }
}

/// Central differences of `actuated_hybrid`'s accelerations and efforts in `q`, `qd` or `u`
/// (`by` 0, 1, 2): `(dqdd, dtau)`, row-major `n × n`.
fn hybrid_differences(model: &Model, x: [&[f64]; 3], by: usize) -> (Vec<f64>, Vec<f64>) {
    let n = model.nv();
    let mut data = Data::new(model);
    let h = 1e-6;
    let (mut dqdd, mut dtau) = (vec![0.0; n * n], vec![0.0; n * n]);
    for j in 0..n {
        let mut ends = vec![];
        for sign in [1.0, -1.0] {
            let mut args = [x[0].to_vec(), x[1].to_vec(), x[2].to_vec()];
            args[by][j] += sign * h;
            actuated_hybrid(model, &mut data, &args[0], &args[1], &args[2]).unwrap();
            ends.push((data.qdd.clone(), data.tau.clone()));
        }
        for k in 0..n {
            dqdd[k * n + j] = (ends[0].0[k] - ends[1].0[k]) / (2.0 * h);
            dtau[k * n + j] = (ends[0].1[k] - ends[1].1[k]) / (2.0 * h);
        }
    }
    (dqdd, dtau)
}

#[test]
fn hybrid_derivatives_equal_finite_differences_with_motion_controlled_joints() {
    for seed in 0..40 {
        let mut rng = Rng(seed ^ 0xa1b2);
        let model = common::chain_with(1 + (seed % 6) as usize, seed, |_, j| {
            j.damping = rng.uniform(0.0, 1.0);
            if rng.uniform(0.0, 1.0) < 0.4 {
                j.actuation = Actuation::Motion;
            }
        });
        let n = model.nv();
        let mut draw = || (0..n).map(|_| rng.uniform(-1.5, 1.5)).collect::<Vec<f64>>();
        let (q, qd, u) = (draw(), draw(), draw());
        let mut out: Vec<Vec<f64>> = (0..6).map(|_| vec![0.0; n * n]).collect();
        let mut data = Data::new(&model);
        let [a, b, c, d, e, f] = &mut out[..] else { unreachable!() };
        actuated_hybrid_derivatives(&model, &mut data, (&q, &qd, &u), [a, b, c, d, e, f]).unwrap();
        for by in 0..3 {
            let (dqdd, dtau) = hybrid_differences(&model, [&q, &qd, &u], by);
            for (name, analytic, numeric) in [("qdd", &out[by], &dqdd), ("tau", &out[3 + by], &dtau)] {
                let scale = numeric.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
                for (i, (x, y)) in analytic.iter().zip(numeric).enumerate() {
                    assert!(
                        (x - y).abs() <= 1e-6 * scale,
                        "seed {seed} d{name}/d{by}[{}][{}]: {x} vs {y}",
                        i / n,
                        i % n
                    );
                }
            }
        }
    }
}
