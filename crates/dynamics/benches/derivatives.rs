//! Criterion benchmarks of the derivatives: of inverse dynamics (`rnea_derivatives`), of forward
//! dynamics (`actuated_forward_derivatives`, the ∂ABA of Pinocchio's `computeABADerivatives`),
//! beside the plain ABA of the same chain, and the Jacobian of one RK4 step (`step_jacobian`,
//! every column: state, efforts, inertial parameters, damping), for 6- and 7-joint chains.
use aaria_dynamics::{
    Columns, Data, Integrator, Model, State, StepOptions, aba, actuated_forward_derivatives, rnea_derivatives,
    step_jacobian,
};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;

#[path = "../tests/common/mod.rs"]
mod common;

fn bench_derivatives(c: &mut Criterion) {
    for n in [6, 7] {
        let model: Model = common::chain(n, 7 + n as u64);
        let mut data = Data::new(&model);
        let q: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 - 0.5).collect();
        let qd: Vec<f64> = (0..n).map(|i| 0.7 - 0.2 * i as f64).collect();
        let tau: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let (mut a, mut b, mut m) = (vec![0.0; n * n], vec![0.0; n * n], vec![0.0; n * n]);
        let mut g = c.benchmark_group(format!("derivatives{n}"));
        g.bench_function(BenchmarkId::new("aba", n), |bench| {
            bench.iter(|| aba(&model, &mut data, black_box(&q), &qd, &tau).unwrap()[0])
        });
        g.bench_function(BenchmarkId::new("rnea_derivatives", n), |bench| {
            bench.iter(|| rnea_derivatives(&model, &mut data, (black_box(&q), &qd, &tau), &mut a, &mut b).unwrap())
        });
        g.bench_function(BenchmarkId::new("forward_derivatives", n), |bench| {
            bench.iter(|| {
                actuated_forward_derivatives(&model, &mut data, (black_box(&q), &qd, &tau), [&mut a, &mut b, &mut m])
                    .unwrap()
            })
        });
        let opts = StepOptions { dt: 1e-3, substeps: 1, integrator: Integrator::Rk4 };
        let mut jacobian = vec![0.0; 2 * n * Columns::new(&model, true).len()];
        g.bench_function(BenchmarkId::new("step_jacobian_rk4", n), |bench| {
            bench.iter(|| {
                let mut state = State { t: 0.0, q: q.clone(), qd: qd.clone() };
                step_jacobian(&model, &mut data, &mut state, black_box(&tau), &opts, &mut jacobian).unwrap()
            })
        });
        g.finish();
    }
}

criterion_group!(benches, bench_derivatives);
criterion_main!(benches);
