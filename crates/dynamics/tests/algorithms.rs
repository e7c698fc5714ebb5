//! Cross-checks of the algorithms on random chains (proptest): RNEA∘ABA round trip, mass matrix
//! symmetric positive definite, ABA = M⁻¹(tau − bias), hybrid dynamics against a dense solve.

mod common;

use aaria_dynamics::{Actuation, Data, aba, cholesky_in_place, cholesky_solve, crba, hybrid_dynamics, rnea};
use proptest::prelude::*;

fn state(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut rng = common::Rng(seed ^ 0xABCD);
    let mut v = |s: f64| (0..n).map(|_| rng.uniform(-s, s)).collect::<Vec<_>>();
    (v(3.0), v(2.0), v(5.0))
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn rnea_inverts_aba(n in 1usize..=6, seed in any::<u64>()) {
        let model = common::chain(n, seed);
        let mut data = Data::new(&model);
        let (q, qd, tau) = state(n, seed);
        let qdd = aba(&model, &mut data, &q, &qd, &tau).unwrap().to_vec();
        let tau2 = rnea(&model, &mut data, &q, &qd, &qdd).unwrap().to_vec();
        prop_assert!(max_abs_diff(&tau, &tau2) < 1e-9 * (1.0 + tau.iter().map(|x| x.abs()).fold(0.0, f64::max)));
    }

    #[test]
    fn mass_matrix_is_spd_and_aba_is_its_inverse(n in 1usize..=6, seed in any::<u64>()) {
        let model = common::chain(n, seed);
        let mut data = Data::new(&model);
        let (q, qd, tau) = state(n, seed);
        let m = crba(&model, &mut data, &q).unwrap().to_vec();
        for i in 0..n { for j in 0..n {
            prop_assert!((m[i * n + j] - m[j * n + i]).abs() < 1e-12);
        }}
        let mut l = m.clone();
        cholesky_in_place(&mut l, n).unwrap();
        // bias = rnea(q, qd, 0); qdd = M⁻¹ (tau − bias).
        let zeros = vec![0.0; n];
        let bias = rnea(&model, &mut data, &q, &qd, &zeros).unwrap().to_vec();
        let mut x: Vec<f64> = tau.iter().zip(&bias).map(|(t, b)| t - b).collect();
        cholesky_solve(&l, n, &mut x);
        let qdd = aba(&model, &mut data, &q, &qd, &tau).unwrap().to_vec();
        prop_assert!(max_abs_diff(&x, &qdd) < 1e-8 * (1.0 + x.iter().map(|v| v.abs()).fold(0.0, f64::max)));
        // CRBA columns equal RNEA(q, 0, e_k) − g(q).
        let g = rnea(&model, &mut data, &q, &zeros, &zeros).unwrap().to_vec();
        for k in 0..n {
            let mut e = zeros.clone();
            e[k] = 1.0;
            let col = rnea(&model, &mut data, &q, &zeros, &e).unwrap().to_vec();
            for i in 0..n { prop_assert!((col[i] - g[i] - m[i * n + k]).abs() < 1e-10); }
        }
    }

    #[test]
    fn hybrid_matches_dense_partitioned_solve(n in 2usize..=6, seed in any::<u64>(), mask in 1u32..63) {
        let model = common::chain_with(n, seed, |i, j| {
            if mask & (1 << i) != 0 { j.actuation = Actuation::Motion; }
        });
        let mut data = Data::new(&model);
        let (q, qd, u) = state(n, seed);
        hybrid_dynamics(&model, &mut data, &q, &qd, &u).unwrap();
        let (qdd, tau) = (data.qdd.clone(), data.tau.clone());
        // The full solution must satisfy the equations of motion, with prescribed qdd and given tau.
        let tau_check = rnea(&model, &mut data, &q, &qd, &qdd).unwrap().to_vec();
        prop_assert!(max_abs_diff(&tau, &tau_check) < 1e-8 * (1.0 + tau.iter().map(|x| x.abs()).fold(0.0, f64::max)));
        for k in 0..n {
            if mask & (1 << k) != 0 { prop_assert_eq!(qdd[k], u[k]); } else { prop_assert_eq!(tau[k], u[k]); }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    /// The four-lane batch path equals the scalar reference row by row.
    #[test]
    fn batch_aba_matches_scalar(n in 1usize..=6, seed in any::<u64>(), rows in 1usize..=11) {
        let model = common::chain(n, seed);
        let mut data = Data::new(&model);
        let mut batch = aaria_dynamics::BatchData::new(&model);
        let mut q = Vec::new();
        let mut qd = Vec::new();
        let mut tau = Vec::new();
        for r in 0..rows {
            let (a, b, c) = state(n, seed.wrapping_add(r as u64));
            q.extend(a);
            qd.extend(b);
            tau.extend(c);
        }
        let mut qdd = vec![0.0; rows * n];
        aaria_dynamics::aba_batch(&model, &mut batch, &q, &qd, &tau, &mut qdd).unwrap();
        for r in 0..rows {
            let s = r * n..(r + 1) * n;
            let reference = aba(&model, &mut data, &q[s.clone()], &qd[s.clone()], &tau[s.clone()]).unwrap().to_vec();
            let scale = 1.0 + reference.iter().map(|x| x.abs()).fold(0.0, f64::max);
            prop_assert!(max_abs_diff(&qdd[s], &reference) < 1e-10 * scale);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    /// Fixed joints (welded bodies, no degree of freedom) anywhere in the chain: the algorithms
    /// still agree with each other, and the lane path with the scalar one.
    #[test]
    fn fixed_joints_keep_the_algorithms_consistent(n in 2usize..=6, seed in any::<u64>(), mask in 1u32..63) {
        let fixed = |i: usize| mask & (1 << i) != 0 && i + 1 < n; // keep at least the last joint movable
        let model = common::chain_with(n, seed, |i, j| if fixed(i) { j.kind = aaria_dynamics::JointKind::Fixed; });
        let nv = model.nv();
        prop_assert_eq!(nv, (0..n).filter(|&i| !fixed(i)).count());
        let mut data = Data::new(&model);
        let (q, qd, tau) = state(nv, seed);
        let qdd = aba(&model, &mut data, &q, &qd, &tau).unwrap().to_vec();
        let tau2 = rnea(&model, &mut data, &q, &qd, &qdd).unwrap().to_vec();
        let scale = 1.0 + tau.iter().map(|x| x.abs()).fold(0.0, f64::max);
        prop_assert!(max_abs_diff(&tau, &tau2) < 1e-9 * scale);
        let mut batch = aaria_dynamics::BatchData::new(&model);
        let mut lanes = vec![0.0; nv];
        aaria_dynamics::aba_batch(&model, &mut batch, &q, &qd, &tau, &mut lanes).unwrap();
        prop_assert!(max_abs_diff(&lanes, &qdd) < 1e-10 * (1.0 + qdd.iter().map(|x| x.abs()).fold(0.0, f64::max)));
    }
}

/// Four different robots of one structure in the lanes: each lane equals the scalar ABA of its
/// own robot, and a lane's result does not depend on what the other lanes hold.
#[test]
fn lanes_hold_four_different_robots_of_one_structure() {
    use aaria_dynamics::{BatchData, LANES, Model, aba_lanes};
    for n in 1..=8 {
        for seed in 0..20u64 {
            let reference = common::chain(n, seed);
            let kinds: Vec<_> = reference.joints().iter().map(|j| j.kind).collect();
            let models: Vec<Model> = (0..LANES as u64)
                .map(|l| common::chain_with(n, 1000 * seed + l + 1, |i, j| j.kind = kinds[i]))
                .collect();
            let mut batch = BatchData::new(&reference);
            batch.set_lanes(&reference, [&models[0], &models[1], &models[2], &models[3]]).unwrap();
            let states: Vec<_> = (0..LANES as u64).map(|l| state(n, seed * 7 + l)).collect();
            let lane = |part: usize, k: usize| -> [f64; LANES] {
                std::array::from_fn(|l| [&states[l].0, &states[l].1, &states[l].2][part][k])
            };
            let q: Vec<[f64; LANES]> = (0..n).map(|k| lane(0, k)).collect();
            let qd: Vec<[f64; LANES]> = (0..n).map(|k| lane(1, k)).collect();
            let tau: Vec<[f64; LANES]> = (0..n).map(|k| lane(2, k)).collect();
            let mut qdd = vec![[0.0; LANES]; n];
            aba_lanes(&reference, &mut batch, &q, &qd, &tau, &mut qdd).unwrap();
            for (l, model) in models.iter().enumerate() {
                let mut data = Data::new(model);
                let (a, b, c) = &states[l];
                let reference_qdd = aba(model, &mut data, a, b, c).unwrap().to_vec();
                let got: Vec<f64> = qdd.iter().map(|x| x[l]).collect();
                let scale = 1.0 + reference_qdd.iter().map(|x| x.abs()).fold(0.0, f64::max);
                assert!(max_abs_diff(&got, &reference_qdd) < 1e-10 * scale, "n {n} seed {seed} lane {l}");
            }
            // Lane 0 alone (the others zero) gives the same bits.
            let zero_others =
                |v: &[[f64; LANES]]| -> Vec<[f64; LANES]> { v.iter().map(|x| [x[0], 0.0, 0.0, 0.0]).collect() };
            let mut alone = vec![[0.0; LANES]; n];
            aba_lanes(&reference, &mut batch, &zero_others(&q), &zero_others(&qd), &zero_others(&tau), &mut alone)
                .unwrap();
            assert!(alone.iter().zip(&qdd).all(|(a, b)| a[0].to_bits() == b[0].to_bits()));
        }
    }
}

/// Armature adds to the joint's inertia: for one joint, qdd·(D + a) = qdd₀·D with D = M(q).
#[test]
fn lane_armature_adds_to_the_diagonal_and_structure_is_checked() {
    use aaria_dynamics::{BatchData, aba_lanes, crba};
    let model = common::chain_with(1, 3, |_, j| j.kind = aaria_dynamics::JointKind::Revolute);
    let mut batch = BatchData::new(&model);
    batch.set_lanes(&model, [&model; 4]).unwrap();
    let (q, qd, tau) = ([[0.3, -0.2, 1.0, 2.0]], [[0.5, 0.0, -1.0, 0.1]], [[1.0, 2.0, -3.0, 0.0]]);
    let mut free = [[0.0; 4]];
    aba_lanes(&model, &mut batch, &q, &qd, &tau, &mut free).unwrap();
    batch.set_armature(&model, &[[0.0, 0.1, 0.5, 2.0]]).unwrap();
    let mut damped = [[0.0; 4]];
    aba_lanes(&model, &mut batch, &q, &qd, &tau, &mut damped).unwrap();
    let mut data = Data::new(&model);
    for (l, a) in [0.0, 0.1, 0.5, 2.0].into_iter().enumerate() {
        let d = crba(&model, &mut data, &[q[0][l]]).unwrap()[0];
        assert!((damped[0][l] * (d + a) - free[0][l] * d).abs() < 1e-10 * (1.0 + free[0][l].abs() * d));
    }
    let other = common::chain_with(2, 3, |_, _| {});
    assert!(batch.set_lanes(&model, [&model, &model, &other, &model]).is_err());
}
