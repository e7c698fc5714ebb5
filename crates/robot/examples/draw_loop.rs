//! Draws robots of the shipped `aaria-v0` spec in a loop, for profiling the draw:
//! `cargo run --release -p aaria-robot --example draw_loop [draws]`.

fn main() {
    let spec = include_str!("../../../python/aaria/specs/aaria-v0.json");
    let robots = aaria_robot::RobotSpec::parse(spec).unwrap();
    let draws: u64 = std::env::args().nth(1).map_or(2000, |a| a.parse().unwrap());
    let start = std::time::Instant::now();
    let joints: usize = (0..draws).map(|seed| robots.sample(seed).unwrap().joints.len()).sum();
    let per = start.elapsed().as_secs_f64() / draws as f64 * 1e6;
    println!("{draws} draws, {joints} joints, {per:.1} µs per draw");
}
