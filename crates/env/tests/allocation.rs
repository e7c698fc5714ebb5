//! A step allocates nothing on the heap: every
//! shipped env spec, a lone env and a batch stepped on the thread pool, counted by a global
//! allocator that tallies every allocation of the process. Resets may allocate (a robot is
//! drawn); steps between them may not. One test in its own binary, so no other test's
//! allocations are counted.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The system allocator, counting allocations and reallocations.
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded unchanged to the system allocator.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const SPECS: [(&str, &str); 4] = [
    ("aaria-v0", include_str!("../../../python/aaria/specs/aaria-v0.json")),
    ("aaria-v1", include_str!("../../../python/aaria/specs/aaria-v1.json")),
    ("aaria-reach-v0", include_str!("../../../python/aaria/specs/aaria-reach-v0.json")),
    ("aaria-excite-v0", include_str!("../../../python/aaria/specs/aaria-excite-v0.json")),
];

/// Allocations made by `steps` steps of a batch of `num_envs` after four warm-up steps, with
/// actions that swing the joints over their efforts' range; an ended episode is reset between
/// steps, and what its reset allocates is not counted.
fn allocations_per_run(spec: &str, num_envs: usize, steps: usize) -> usize {
    let mut batch = aaria_env::Batch::new(spec, num_envs, 7).expect("a shipped spec builds");
    let dim = batch.action_dim();
    let actions: Vec<Vec<f32>> =
        (0..4).map(|s| (0..num_envs * dim).map(|i| (((i + 3 * s) % 9) as f32 - 4.0) / 4.0).collect()).collect();
    for a in &actions {
        batch.step(a, None).expect("actions of the batch's shape");
    }
    let mut count = 0;
    for s in 0..steps {
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        batch.step(&actions[s % actions.len()], None).expect("actions of the batch's shape");
        count += ALLOCATIONS.load(Ordering::Relaxed) - before;
        // An ended episode starts again (a reset draws a robot: not counted).
        for i in 0..num_envs {
            if batch.outcomes()[i].truncated || batch.outcomes()[i].terminated {
                batch.reset(i, 100 + s as u64).expect("reset");
            }
        }
    }
    count
}

/// The shipped specs, and the first one under RK4 (the scalar step's path: every shipped spec
/// runs the exponential integrator on the lanes).
fn specs() -> Vec<(String, String)> {
    let mut specs: Vec<(String, String)> = SPECS.iter().map(|(n, s)| (n.to_string(), s.to_string())).collect();
    let rk4 = SPECS[0].1.replace("\"exponential\"", "\"rk4\"");
    assert_ne!(rk4, SPECS[0].1, "the spec names its integrator");
    specs.push(("aaria-v0 under rk4".into(), rk4));
    specs
}

#[test]
fn stepping_allocates_nothing() {
    // The runs go inside a pool of two threads, so a batch of 64 envs (more than the batch
    // steps in sequence) runs on them. Inside, rayon hands each step's chunks to the other
    // thread through its own deque; a batch stepped from outside the pool (as from Python) is
    // injected, and rayon's injector allocates one block of 63 jobs every 63 steps — rayon's,
    // and amortised, so not counted here. Every pool thread first steps each spec alone, which
    // makes its work spaces (once per thread, not per step).
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().expect("a thread pool");
    let specs = specs();
    for (_, spec) in &specs {
        pool.broadcast(|_| allocations_per_run(spec, 1, 4));
    }
    let runs = specs.iter().flat_map(|(name, spec)| [(name, spec, 1), (name, spec, 64)]);
    let counts: Vec<String> = runs
        .map(|(name, spec, n)| (name, n, pool.install(|| allocations_per_run(spec, n, 300))))
        .filter(|&(_, _, count)| count > 0)
        .map(|(name, n, count)| format!("{name} × {n}: {count} allocations in 300 steps"))
        .collect();
    assert!(counts.is_empty(), "{}", counts.join("; "));
}
