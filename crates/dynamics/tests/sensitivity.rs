//! The derivatives of the step ([`step_jacobian`]) and of a rollout ([`rollout_sensitivities`])
//! equal central finite differences of [`advance`] and [`rollout`] in every column (state, held
//! efforts, standard inertial parameters, damping), under RK4 and semi-implicit Euler; the
//! sensitivities' states are the rollout's bit for bit; impulse phases are reported as events.

mod common;

use aaria_dynamics::{
    BodyInertia, Columns, Data, Integrator, Model, NoDrive, PARAMS_PER_BODY, State, StepOptions, advance,
    inertial_parameters, rollout, rollout_sensitivities, step_jacobian,
};
use common::Rng;
use glam::{DMat3, DVec3};
use std::sync::atomic::AtomicBool;

const INTEGRATORS: [Integrator; 2] = [Integrator::Rk4, Integrator::SemiImplicitEuler];

/// A random chain of 1–6 joints with damping from 0 to 1.5 (N·m·s/rad or N·s/m).
fn damped_chain(seed: u64) -> Model {
    let mut rng = Rng(seed ^ 0x5e45);
    let n = 1 + (rng.next_u64() % 6) as usize;
    common::chain_with(n, seed, |_, j| j.damping = rng.uniform(0.0, 1.5))
}

/// The body of standard parameters `p` (`[m, m·c, I about the origin]`).
fn body_of(p: &[f64]) -> BodyInertia {
    let c = DVec3::new(p[1], p[2], p[3]) / p[0];
    let origin = DMat3::from_cols_array(&[p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9]]);
    let shift = (DMat3::IDENTITY * c.length_squared() - DMat3::from_cols(c * c.x, c * c.y, c * c.z)) * p[0];
    BodyInertia::new(p[0], c, origin - shift)
}

/// `model` with its parameters `pi` (no payload) and joint damping `damping` (by dof).
fn with_values(model: &Model, pi: &[f64], damping: &[f64]) -> Model {
    let mut joints = model.joints().to_vec();
    for (i, j) in joints.iter_mut().enumerate() {
        j.body = body_of(&pi[PARAMS_PER_BODY * i..PARAMS_PER_BODY * (i + 1)]);
        if let Some(k) = model.dof_of(i) {
            j.damping = damping[k];
        }
    }
    Model::new(joints, model.gravity(), Some(model.tool()), model.payload()).expect("a nearby valid model")
}

/// The state after `advance` with column `c` of [`Columns::new`]`(model, true)` moved by `e`.
fn advanced(model: &Model, x: (&[f64], &[f64], &[f64]), opts: &StepOptions, c: usize, e: f64) -> Vec<f64> {
    let columns = Columns::new(model, true);
    let (mut q, mut qd, mut effort) = (x.0.to_vec(), x.1.to_vec(), x.2.to_vec());
    let mut pi = inertial_parameters(model);
    let mut damping: Vec<f64> = model.joints().iter().map(|j| j.damping).collect();
    let at = |r: std::ops::Range<usize>| r.contains(&c).then(|| c - r.start);
    if let Some(k) = at(columns.q()) {
        q[k] += e;
    } else if let Some(k) = at(columns.qd()) {
        qd[k] += e;
    } else if let Some(k) = at(columns.effort()) {
        effort[k] += e;
    } else if let Some(p) = at(columns.parameters()) {
        pi[p] += e;
    } else if let Some(k) = at(columns.damping()) {
        damping[k] += e;
    }
    let moved = with_values(model, &pi, &damping);
    let mut state = State { t: 0.0, q, qd };
    advance(&moved, &mut Data::new(&moved), &mut state, &effort, &NoDrive, opts).unwrap();
    [state.q, state.qd].concat()
}

#[test]
fn step_jacobians_equal_finite_differences_in_every_column() {
    for seed in 0..24 {
        let model = damped_chain(seed);
        let n = model.nv();
        let mut rng = Rng(seed + 77);
        let mut draw = |s: f64| (0..n).map(|_| rng.uniform(-s, s)).collect::<Vec<f64>>();
        let (q, qd, effort) = (draw(1.5), draw(1.5), draw(5.0));
        for integrator in INTEGRATORS {
            let opts = StepOptions { dt: 2e-3, substeps: 3, integrator };
            let columns = Columns::new(&model, true);
            let m = columns.len();
            let mut jacobian = vec![0.0; 2 * n * m];
            let mut state = State { t: 0.0, q: q.clone(), qd: qd.clone() };
            let event =
                step_jacobian(&model, &mut Data::new(&model), &mut state, &effort, &opts, &mut jacobian).unwrap();
            assert!(!event, "no friction and no limits: no impulse acts");
            let mut plain = State { t: 0.0, q: q.clone(), qd: qd.clone() };
            advance(&model, &mut Data::new(&model), &mut plain, &effort, &NoDrive, &opts).unwrap();
            assert_eq!(state, plain, "the step advances as `advance` does, bit for bit");
            for c in 0..m {
                let e = 1e-6 * if columns.parameters().contains(&c) { 0.1 } else { 1.0 };
                let plus = advanced(&model, (&q, &qd, &effort), &opts, c, e);
                let minus = advanced(&model, (&q, &qd, &effort), &opts, c, -e);
                let numeric: Vec<f64> = plus.iter().zip(&minus).map(|(p, m)| (p - m) / (2.0 * e)).collect();
                let scale = numeric.iter().fold(1.0_f64, |s, v| s.max(v.abs()));
                for (r, f) in numeric.iter().enumerate() {
                    let a = jacobian[r * m + c];
                    assert!((a - f).abs() <= 1e-6 * scale, "seed {seed} {integrator:?} row {r} column {c}: {a} vs {f}");
                }
            }
        }
    }
}

#[test]
fn rollout_sensitivities_follow_the_rollout_and_its_finite_differences() {
    for seed in [3_u64, 11, 19] {
        let model = damped_chain(seed);
        let n = model.nv();
        let (q0, qd0) = (vec![0.4; n], vec![-0.3; n]);
        let effort: Vec<f64> = (0..60 * n).map(|i| ((i as f64) * 0.37).sin() * 3.0).collect();
        for integrator in INTEGRATORS {
            let opts = StepOptions { dt: 1e-3, substeps: 5, integrator };
            let out =
                rollout_sensitivities(&model, &q0, &qd0, &effort, true, 60, &opts, &AtomicBool::new(false)).unwrap();
            assert_eq!(
                out.trajectory,
                rollout(&model, &q0, &qd0, &effort, true, 60, &opts).unwrap(),
                "the same states"
            );
            assert!(out.events.iter().all(|e| !e));
            let m = out.columns.len();
            let last = 60 * n * m;
            for c in [0, n, out.columns.parameters().start + 1, out.columns.damping().start] {
                let e = 1e-6;
                let end_q = |sign: f64| {
                    let (mut q, mut qd) = (q0.clone(), qd0.clone());
                    let mut pi = inertial_parameters(&model);
                    let mut damping: Vec<f64> = model.joints().iter().map(|j| j.damping).collect();
                    match c {
                        c if c < n => q[c] += sign * e,
                        c if c < 2 * n => qd[c - n] += sign * e,
                        c if out.columns.parameters().contains(&c) => {
                            pi[c - out.columns.parameters().start] += sign * e
                        }
                        c => damping[c - out.columns.damping().start] += sign * e,
                    }
                    let moved = with_values(&model, &pi, &damping);
                    rollout(&moved, &q, &qd, &effort, true, 60, &opts).unwrap().q[60 * n..].to_vec()
                };
                let (plus, minus) = (end_q(1.0), end_q(-1.0));
                for k in 0..n {
                    let numeric = (plus[k] - minus[k]) / (2.0 * e);
                    let analytic = out.dq[last + k * m + c];
                    assert!(
                        (analytic - numeric).abs() <= 1e-6 * numeric.abs().max(1.0),
                        "seed {seed} {integrator:?} q{k} col {c}"
                    );
                }
            }
        }
    }
}

#[test]
fn impulses_are_events_and_the_exponential_integrator_is_refused() {
    let model = common::chain_with(2, 5, |_, j| j.limits = [-0.1, 0.1]);
    let mut state = State { t: 0.0, q: vec![0.09, 0.0], qd: vec![5.0, 0.0] };
    let m = Columns::new(&model, true).len();
    let mut jacobian = vec![0.0; 4 * m];
    let mut data = Data::new(&model);
    let opts = StepOptions { dt: 1e-2, substeps: 1, integrator: Integrator::Rk4 };
    assert!(
        step_jacobian(&model, &mut data, &mut state, &[0.0, 0.0], &opts, &mut jacobian).unwrap(),
        "the limit acted"
    );
    let exponential = StepOptions { integrator: Integrator::Exponential, ..opts };
    let err = step_jacobian(&model, &mut data, &mut state, &[0.0, 0.0], &exponential, &mut jacobian).unwrap_err();
    assert!(err.to_string().contains("exponential"), "{err}");
}
