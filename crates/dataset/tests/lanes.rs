//! The exponential integrator's lanes of the dataset generator: an episode's record is the
//! same bits alone and beside any others (whatever the group, shard or thread count), and it
//! is the physical system's: it matches an independent fine-step RK4 integration.

use aaria_dataset::Generator;
use serde_json::{Value, json};

const SYSID: &str = include_str!("../../../python/aaria/specs/aaria-v0.json");

fn spec_with(edit: impl FnOnce(&mut Value)) -> String {
    let mut spec: Value = serde_json::from_str(SYSID).unwrap();
    spec["simulation"]["duration"] = json!(1.0);
    edit(&mut spec);
    spec.to_string()
}

/// aaria-v0 with what the lanes must carry besides the dynamics: gravity compensation (efforts
/// held per substep), Coulomb friction, position limits that are reached and a motion-controlled
/// second joint.
fn with_everything() -> String {
    spec_with(|s| {
        s["action"]["gravity_compensation"] = json!(true);
        let joints = s["robot"]["joints"].as_array_mut().unwrap();
        joints[0]["friction"] = json!(0.3);
        joints[0]["limits"] = json!([-0.2, 0.2]);
        joints[1] = json!({"type": "revolute", "control": "motion", "a": 0.3, "alpha": std::f64::consts::FRAC_PI_2,
            "damping": 0.2, "link": {"density": 2700, "width": 0.04, "height": 0.04, "radius": 0.02}});
    })
}

fn records(generator: &Generator, first: u64, count: usize) -> Vec<f32> {
    generator.generate(11, first, count).unwrap().clean
}

#[test]
fn an_episode_is_the_same_bits_alone_and_in_any_group() {
    for spec in [spec_with(|_| ()), with_everything()] {
        let generator = Generator::new(&spec).unwrap();
        let len = generator.record_len();
        let together = records(&generator, 0, 9);
        for i in 0..9 {
            let alone = records(&generator, i as u64, 1);
            assert!(alone == together[i * len..(i + 1) * len], "episode {i} differs alone");
        }
        let pool = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
        let threads = pool.install(|| records(&generator, 2, 5));
        assert!(threads == together[2 * len..7 * len], "episodes 2..7 differ on 3 threads from a later start");
        assert!(together.iter().any(|&v| v != 0.0) && together.iter().all(|v| v.is_finite()));
    }
}

/// The largest difference of each joint channel over the episode, relative to its range in the
/// reference; the worst of all of them.
fn worst_channel_error(generator: &Generator, got: &[f32], want: &[f32]) -> (f64, String) {
    let width = generator.channels().channels.len();
    let mut worst = (0.0, String::new());
    for (c, channel) in generator.channels().channels.iter().enumerate() {
        let column = |r: &[f32]| r.iter().skip(c).step_by(width).map(|&v| f64::from(v)).collect::<Vec<_>>();
        let (g, w) = (column(got), column(want));
        let range = w.iter().cloned().fold(f64::MIN, f64::max) - w.iter().cloned().fold(f64::MAX, f64::min);
        if range < 1e-6 {
            continue;
        }
        let error = g.iter().zip(&w).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / range;
        if error > worst.0 {
            worst = (error, channel.name.clone());
        }
    }
    worst
}

/// Removes every position limit of a spec's joints (a limit's inelastic impact lands in the
/// step it happens in: its time, and so the velocities after it, depend on the step).
fn without_limits(value: &mut Value) {
    match value {
        Value::Object(map) => {
            map.remove("limits");
            map.values_mut().for_each(without_limits);
        }
        Value::Array(items) => items.iter_mut().for_each(without_limits),
        _ => {}
    }
}

/// The shipped step's records of `spec` against the same robots, excitations and output
/// samples integrated by 160 RK4 steps of 62.5 µs per 10 ms: the worst channel error of 8
/// episodes, as a fraction of the channel's range, must stay below `bound`.
fn records_match_fine_rk4(edit: impl Fn(&mut Value), bound: f64) {
    let shipped = Generator::new(&spec_with(|s| {
        without_limits(&mut s["robot"]);
        edit(s);
    }))
    .unwrap();
    let fine = Generator::new(&spec_with(|s| {
        without_limits(&mut s["robot"]);
        edit(s);
        s["simulation"]["integrator"] = json!("rk4");
        s["simulation"]["dt"] = json!(0.0000625);
        s["simulation"]["substeps"] = json!(160);
    }))
    .unwrap();
    let (got, want) = (records(&shipped, 0, 8), records(&fine, 0, 8));
    let len = shipped.record_len();
    for e in 0..8 {
        let (error, channel) =
            worst_channel_error(&shipped, &got[e * len..(e + 1) * len], &want[e * len..(e + 1) * len]);
        assert!(error < bound, "episode {e}: {channel} off by {error:.1e} of its range");
    }
}

#[test]
fn the_records_are_those_of_a_fine_rk4_integration() {
    // Ideal effort sources: within 1e-4 of each channel's range.
    records_match_fine_rk4(|s| s["excitation"] = json!({}), 1e-4);
}

#[test]
fn the_motor_driven_records_are_those_of_a_fine_rk4_integration() {
    // The shipped motors' back-EMF makes light links stiff (time constants near 0.2 ms) and the
    // exponential step freezes its damping operator over a control step: within the documented
    // accuracy of the records, 1e-3 of each channel's range (measured: 1.4e-4).
    records_match_fine_rk4(|_| {}, 1e-3);
}
