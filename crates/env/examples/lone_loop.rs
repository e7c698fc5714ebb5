//! One `aaria-v0` environment stepped alone, for timing a lone env's step without Python:
//! `cargo run --release -p aaria-env --example lone_loop`.

fn main() {
    let spec = include_str!("../../../python/aaria/specs/aaria-v0.json");
    let mut batch = aaria_env::Batch::new(spec, 1, 0).expect("the shipped spec builds");
    let actions: Vec<f32> = (0..batch.action_dim()).map(|i| ((i % 7) as f32 - 3.0) / 4.0).collect();
    let steps = 20_000;
    let start = std::time::Instant::now();
    for _ in 0..steps {
        batch.step(&actions, None).expect("actions of the batch's shape");
        if batch.outcomes()[0].truncated {
            batch.reset(0, 1).expect("reset");
        }
    }
    println!("{:.2} µs per step", start.elapsed().as_secs_f64() / steps as f64 * 1e6);
}
