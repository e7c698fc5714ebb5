//! 100 steps of 16 `aaria-v0` environments on one thread: a deterministic target for
//! instruction counts (`RAYON_NUM_THREADS=1 valgrind --tool=callgrind
//! target/release/examples/step_loop`), which this noisy machine's timings are not.

fn main() {
    let spec = include_str!("../../../python/aaria/specs/aaria-v0.json");
    let mut batch = aaria_env::Batch::new(spec, 16, 0).expect("the shipped spec builds");
    let actions: Vec<f32> = (0..16 * batch.action_dim()).map(|i| ((i % 7) as f32 - 3.0) / 4.0).collect();
    for _ in 0..100 {
        batch.step(&actions, None).expect("actions of the batch's shape");
    }
    println!("observation checksum {}", batch.observations().iter().map(|&v| f64::from(v)).sum::<f64>());
}
