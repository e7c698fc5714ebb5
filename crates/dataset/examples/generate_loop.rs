//! Generates episodes of the shipped `aaria-v0` spec on one thread, for profilers
//! (`valgrind --tool=callgrind target/release/examples/generate_loop [episodes]`) and a rough
//! rate: `cargo run --release -p aaria-dataset --example generate_loop -- 64`.

use aaria_dataset::Generator;

const SYSID: &str = include_str!("../../../python/aaria/specs/aaria-v0.json");

fn main() {
    let episodes: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(16);
    let generator = Generator::new(SYSID).expect("the shipped spec is valid");
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a pool of one thread");
    let start = std::time::Instant::now();
    let records = pool.install(|| generator.generate(0, 0, episodes)).expect("the episodes are valid");
    let seconds = start.elapsed().as_secs_f64();
    let checksum: f64 = records.clean.iter().map(|&v| f64::from(v)).sum();
    println!(
        "{episodes} episodes in {seconds:.3} s on one thread: {:.1} episodes/s (checksum {checksum:.6e})",
        episodes as f64 / seconds
    );
}
