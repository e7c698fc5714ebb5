//! Heap bytes per environment of the shipped `aaria-v0` spec, and of its parts (the robot
//! description an env draws but does not keep, dynamics model, a dynamics work space, the IMU
//! suite), counted by a counting allocator:
//! `cargo run --release -p aaria-env --example memory_per_env`. (The RSS figures of
//! `benches/envs_vs_mujoco.py` also count the allocator's own overhead.)

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static LIVE: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator, only counting the bytes.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LIVE.fetch_add(layout.size(), Ordering::Relaxed);
        // SAFETY: the caller's contract is passed on.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: the caller's contract is passed on.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn live() -> usize {
    LIVE.load(Ordering::Relaxed)
}

fn kib(bytes: usize, count: usize) -> f64 {
    bytes as f64 / count as f64 / 1024.0
}

fn main() {
    let spec = include_str!("../../../python/aaria/specs/aaria-v0.json");
    drop(aaria_env::Batch::new(spec, 1, 0).unwrap()); // the first batch's one-off allocations
    let n = 2000;
    let before = live();
    let batch = aaria_env::Batch::new(spec, n, 0).unwrap();
    let total = live() - before;
    let sensors: usize = (0..n).map(|i| batch.sim(i).sensors().map_or(0, |s| s.mounts().len())).sum();
    println!(
        "{n} envs of aaria-v0: {:.2} KiB per env on the heap ({} B of it the env itself)",
        kib(total, n),
        size_of::<aaria_env::Sim>()
    );
    println!("{:.2} sensors per env", sensors as f64 / n as f64);
    let robots = aaria_robot::RobotSpec::parse(spec).unwrap();
    let config = aaria_robot::ImuConfig::from_spec(spec).unwrap().expect("aaria-v0 has IMUs");
    let setup = aaria_robot::SensorSetup::new(&config).unwrap();
    let (mut robot_bytes, mut model_bytes, mut data_bytes, mut suite_bytes) = (0, 0, 0, 0);
    let mut kept = Vec::new();
    let draws = 200;
    for seed in 0..draws {
        let start = live();
        let robot = robots.sample(seed).unwrap();
        robot_bytes += live() - start;
        let start = live();
        let model = robot.to_model().unwrap();
        model_bytes += live() - start;
        let start = live();
        let data = aaria_dynamics::Data::new(&model);
        data_bytes += live() - start;
        let start = live();
        let suite = aaria_robot::SensorSuite::new(&setup, &robot, seed, 100.0, 6).unwrap();
        suite_bytes += live() - start;
        kept.push((robot, model, data, suite));
    }
    let d = draws as usize;
    println!(
        "per env: robot description {:.2} KiB (drawn at reset and on request, not kept), model {:.2} KiB, IMU suite {:.2} KiB; a work space (one per thread) {:.2} KiB + {} B",
        kib(robot_bytes, d),
        kib(model_bytes, d),
        kib(suite_bytes, d),
        kib(data_bytes, d),
        size_of::<aaria_dynamics::Data>()
    );
}
