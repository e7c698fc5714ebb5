//! Criterion benchmarks of the hot paths: FK, RNEA, ABA, CRBA for 1–6 joint chains.
use aaria_dynamics::{
    BatchData, Data, Integrator, LANES, LaneData, LaneRobot, Model, NoDrive, State, StepOptions, aba, aba_batch,
    advance, advance_lanes, crba, forward_kinematics, hybrid_lanes, rnea,
};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;

#[path = "../tests/common/mod.rs"]
mod common;

fn bench_all(c: &mut Criterion) {
    for n in 1..=6 {
        let model: Model = common::chain(n, 7 + n as u64);
        let mut data = Data::new(&model);
        let q: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 - 0.5).collect();
        let qd: Vec<f64> = (0..n).map(|i| 0.7 - 0.2 * i as f64).collect();
        let tau: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let mut g = c.benchmark_group(format!("{n}dof"));
        g.bench_function(BenchmarkId::new("fk", n), |b| {
            b.iter(|| forward_kinematics(&model, &mut data, black_box(&q)).unwrap())
        });
        g.bench_function(BenchmarkId::new("rnea", n), |b| {
            b.iter(|| rnea(&model, &mut data, black_box(&q), &qd, &tau).unwrap()[0])
        });
        g.bench_function(BenchmarkId::new("aba", n), |b| {
            b.iter(|| aba(&model, &mut data, black_box(&q), &qd, &tau).unwrap()[0])
        });
        g.bench_function(BenchmarkId::new("crba", n), |b| {
            b.iter(|| crba(&model, &mut data, black_box(&q)).unwrap()[0])
        });
        g.finish();
    }
}

/// ABA over 4096 states of one 6-joint robot: the scalar loop against the four-lane path.
fn bench_batch(c: &mut Criterion) {
    let model: Model = common::chain(6, 13);
    let rows = 4096;
    let mut rng = common::Rng(99);
    let mut gen_rows = || (0..rows * 6).map(|_| rng.uniform(-1.0, 1.0)).collect::<Vec<f64>>();
    let (q, qd, tau) = (gen_rows(), gen_rows(), gen_rows());
    let mut qdd = vec![0.0; rows * 6];
    let mut g = c.benchmark_group("batch4096");
    g.throughput(criterion::Throughput::Elements(rows as u64));
    let mut data = Data::new(&model);
    g.bench_function("aba_scalar_loop", |b| {
        b.iter(|| {
            for r in 0..rows {
                let s = r * 6..(r + 1) * 6;
                let out = aba(&model, &mut data, &q[s.clone()], &qd[s.clone()], &tau[s.clone()]).unwrap();
                qdd[s].copy_from_slice(out);
            }
        })
    });
    let mut batch = BatchData::new(&model);
    g.bench_function("aba_batch_lanes", |b| b.iter(|| aba_batch(&model, &mut batch, &q, &qd, &tau, &mut qdd).unwrap()));
    g.finish();
}

/// One forward-dynamics sweep of 6-joint chains as the environments run them: four robots of
/// different structure in the lanes ([`hybrid_lanes`], per robot), four all-revolute robots of
/// different parameters (the lanes' best case: no per-lane choice), one robot in one lane and the
/// scalar ABA. The lane sweeps alternate between two sets of positions: at the positions of the
/// last sweep the lanes keep their factorisation, which a step's stages never find.
fn bench_mixed(c: &mut Criterion) {
    let models: Vec<Model> = (0..LANES as u64).map(|l| common::chain(6, 40 + l)).collect();
    let mut rng = common::Rng(5);
    let mut draw =
        |w: usize| (0..6).map(|_| (0..w).map(|_| rng.uniform(-1.0, 1.0)).collect::<Vec<f64>>()).collect::<Vec<_>>();
    let (q, qd, tau) = (draw(LANES), draw(LANES), draw(LANES));
    let lanes = |x: &Vec<Vec<f64>>| -> Vec<[f64; LANES]> { x.iter().map(|r| std::array::from_fn(|l| r[l])).collect() };
    let (q4, qd4, tau4) = (lanes(&q), lanes(&qd), lanes(&tau));
    let one = |x: &Vec<Vec<f64>>| -> Vec<[f64; 1]> { x.iter().map(|r| [r[0]]).collect() };
    let (q1, qd1, tau1) = (one(&q), one(&qd), one(&tau));
    let moved = |x: &Vec<[f64; LANES]>| -> Vec<[f64; LANES]> { x.iter().map(|r| r.map(|v| v + 0.1)).collect() };
    let q4s = [q4.clone(), moved(&q4)];
    let q1s = [q1.clone(), q1.iter().map(|r| [r[0] + 0.1]).collect::<Vec<_>>()];
    let mut turn = 0usize;
    let mut next = move || {
        turn ^= 1;
        turn
    };
    let mut g = c.benchmark_group("mixed6");
    let mut four = LaneData::<LANES>::for_chains(6);
    for (l, m) in models.iter().enumerate() {
        four.load_chain(l, m, false).unwrap();
    }
    let mut out4 = vec![[0.0; LANES]; 6];
    g.throughput(criterion::Throughput::Elements(LANES as u64));
    g.bench_function("hybrid_lanes_4", |b| {
        b.iter(|| hybrid_lanes(&mut four, black_box(&q4s[next()]), &qd4, &tau4, &mut out4).unwrap())
    });
    let revolute: Vec<Model> = (0..LANES as u64)
        .map(|l| common::chain_with(6, 40 + l, |_, j| j.kind = aaria_dynamics::JointKind::Revolute))
        .collect();
    let mut uniform = LaneData::<LANES>::for_chains(6);
    for (l, m) in revolute.iter().enumerate() {
        uniform.load_chain(l, m, false).unwrap();
    }
    g.bench_function("hybrid_lanes_4_revolute", |b| {
        b.iter(|| hybrid_lanes(&mut uniform, black_box(&q4s[next()]), &qd4, &tau4, &mut out4).unwrap())
    });
    let mut single = LaneData::<1>::for_chains(6);
    single.load_chain(0, &models[0], false).unwrap();
    let mut out1 = vec![[0.0; 1]; 6];
    g.throughput(criterion::Throughput::Elements(1));
    g.bench_function("hybrid_lanes_1", |b| {
        b.iter(|| hybrid_lanes(&mut single, black_box(&q1s[next()]), &qd1, &tau1, &mut out1).unwrap())
    });
    let mut data = Data::new(&models[0]);
    let (qs, qds, taus): (Vec<f64>, Vec<f64>, Vec<f64>) =
        (q1.iter().map(|x| x[0]).collect(), qd1.iter().map(|x| x[0]).collect(), tau1.iter().map(|x| x[0]).collect());
    g.bench_function("aba_scalar", |b| b.iter(|| aba(&models[0], &mut data, black_box(&qs), &qds, &taus).unwrap()[0]));
    g.finish();
}

/// One control step of the shipped `Aaria-v0` (the exponential integrator, 4 × 2.5 ms, damped
/// joints) for four 6-joint robots of different structure: [`advance_lanes`] (per robot) against
/// the scalar [`advance`] of each.
fn bench_advance(c: &mut Criterion) {
    let models: Vec<Model> = (0..LANES as u64).map(|l| common::chain_with(6, 40 + l, |_, j| j.damping = 2.0)).collect();
    let opts = StepOptions { dt: 2.5e-3, substeps: 4, integrator: Integrator::Exponential };
    let effort = vec![0.5; 6];
    let fresh = |m: &Model| {
        let mut s = State::zeros(m);
        s.qd.fill(0.3);
        s
    };
    let mut g = c.benchmark_group("advance6");
    g.throughput(criterion::Throughput::Elements(LANES as u64));
    let mut datas: Vec<Data> = models.iter().map(Data::new).collect();
    let mut lanes = LaneData::<LANES>::for_chains(6);
    g.bench_function("advance_lanes_4", |b| {
        b.iter(|| {
            let mut states: Vec<State> = models.iter().map(fresh).collect();
            let mut robots: Vec<Option<LaneRobot<'_>>> = models
                .iter()
                .zip(datas.iter_mut())
                .zip(states.iter_mut())
                .map(|((model, data), state)| Some(LaneRobot { model, data, state, effort: &effort, drive: &NoDrive }))
                .collect();
            advance_lanes(&mut lanes, &mut robots, &opts).unwrap()
        })
    });
    g.bench_function("advance_scalar_4", |b| {
        b.iter(|| {
            for (model, data) in models.iter().zip(datas.iter_mut()) {
                let mut state = fresh(model);
                advance(model, data, &mut state, black_box(&effort), &NoDrive, &opts).unwrap();
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench_all, bench_batch, bench_mixed, bench_advance);
criterion_main!(benches);
