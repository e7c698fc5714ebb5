//! One control step of a batch of the Aaria-v0 benchmark variant (6 revolute joints, 24 ADIS16485
//! IMUs, 5 × 2 ms semi-implicit Euler steps): per env and thread, and for the whole batch on the
//! global rayon pool; and a reset of one env of the shipped `aaria-v0` spec, with the draw of its
//! robot description that the labels make again.

use aaria_env::Batch;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

const SPEC: &str = include_str!("../../../benches/aaria-v0-bench.json");

fn actions(num_envs: usize, dim: usize) -> Vec<f32> {
    (0..num_envs * dim).map(|i| ((i * 7919) % 2001) as f32 / 1000.0 - 1.0).collect()
}

fn bench_batch(c: &mut Criterion) {
    let mut group = c.benchmark_group("batch_step");
    for num_envs in [1usize, 64] {
        let mut batch = Batch::new(SPEC, num_envs, 0).unwrap();
        let a = actions(num_envs, batch.action_dim());
        group.throughput(Throughput::Elements(num_envs as u64));
        group.bench_function(format!("aaria_v0_bench_{num_envs}_envs"), |b| {
            b.iter(|| batch.step(black_box(&a), None).unwrap());
        });
    }
    group.finish();
}

const SHIPPED: &str = include_str!("../../../python/aaria/specs/aaria-v0.json");

fn bench_reset(c: &mut Criterion) {
    let mut group = c.benchmark_group("env_reset");
    let mut batch = Batch::new(SHIPPED, 1, 0).unwrap();
    let mut seed = 0;
    group.bench_function("aaria_v0_reset", |b| {
        b.iter(|| {
            seed += 1;
            batch.reset(0, black_box(seed)).unwrap()
        });
    });
    group.bench_function("aaria_v0_robot_description", |b| b.iter(|| batch.sim(0).robot().unwrap()));
    group.finish();
}

criterion_group!(benches, bench_batch, bench_reset);
criterion_main!(benches);
