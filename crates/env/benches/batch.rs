//! One control step of a batch of the Aaria-v0 benchmark variant (6 revolute joints, 24 ADIS16485
//! IMUs, 5 × 2 ms semi-implicit Euler steps): per env and thread, and for the whole batch on the
//! global rayon pool.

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

criterion_group!(benches, bench_batch);
criterion_main!(benches);
