//! The batch of environments: determinism whatever the batch size and thread count, bad actions
//! refused before anything moves, episodes truncated at the time limit.

use aaria_env::InitialState;
use aaria_env::{Batch, BatchError, EnvState};

/// Joint slots of the shipped specs (six, as for every spec of up to six joint rows).
const SLOTS: usize = aaria_robot::MIN_JOINT_SLOTS;

const SPEC: &str = include_str!("../../../python/aaria/specs/aaria-reach-v0.json");

fn actions(num_envs: usize, step: usize) -> Vec<f32> {
    (0..num_envs * SLOTS).map(|i| (((i * 7 + step * 13) % 17) as f32 / 8.0 - 1.0) * 0.9).collect()
}

#[test]
fn env_i_of_a_batch_equals_a_batch_of_one_seeded_s_plus_i() {
    // Nine envs step in lane groups of four, four and one (three while env 5 idles); alone, each
    // steps in one lane.
    let n = 9;
    let mut batch = Batch::new(SPEC, n, 40).unwrap();
    let mut singles: Vec<Batch> = (0..n as u64).map(|i| Batch::new(SPEC, 1, 40 + i).unwrap()).collect();
    for t in 0..30 {
        let a = actions(n, t);
        let active: Vec<bool> = (0..n).map(|i| i != 5 || t % 3 == 0).collect();
        batch.step(&a, Some(&active)).unwrap();
        for (i, single) in singles.iter_mut().enumerate().filter(|&(i, _)| active[i]) {
            single.step(&a[i * SLOTS..(i + 1) * SLOTS], None).unwrap();
            let d = single.layout().size;
            assert_eq!(&batch.observations()[i * d..(i + 1) * d], single.observations(), "env {i} at step {t}");
            assert_eq!(batch.outcomes()[i], single.outcomes()[0]);
        }
    }
}

#[test]
fn one_and_two_threads_give_the_same_bits() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut batch = Batch::new(SPEC, 8, 7).unwrap();
            for t in 0..20 {
                batch.step(&actions(8, t), None).unwrap();
            }
            batch.observations().to_vec()
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn bad_actions_are_refused_and_nothing_moves() {
    let mut batch = Batch::new(SPEC, 2, 1).unwrap();
    let before = batch.observations().to_vec();
    let mut a = actions(2, 0);
    a[5] = f32::NAN;
    assert_eq!(batch.step(&a, None), Err(BatchError::NonFinite { index: 5 }));
    assert!(matches!(batch.step(&a[..3], None), Err(BatchError::ActionShape { .. })));
    assert_eq!(batch.observations(), before);
}

#[test]
fn episodes_truncate_at_the_time_limit_and_reset_draws_a_new_robot() {
    let mut batch = Batch::new(SPEC, 1, 3).unwrap();
    let steps = batch.config().episode_steps();
    assert_eq!(steps, 200);
    for t in 0..steps {
        batch.step(&actions(1, t), None).unwrap();
        assert_eq!(batch.outcomes()[0].truncated, t + 1 == steps, "step {t}");
        assert!(batch.observations().iter().all(|v| v.is_finite()));
    }
    let old = batch.sim(0).robot().unwrap();
    batch.reset(0, 4).unwrap();
    assert_ne!(batch.sim(0).robot().unwrap(), old);
}

const SYSID: &str = include_str!("../../../python/aaria/specs/aaria-v0.json");

#[test]
fn sysid_rewards_the_true_parameters_most() {
    let mut batch = Batch::new(SYSID, 1, 11).unwrap();
    let dim = batch.action_dim();
    assert_eq!(dim, SLOTS + aaria_env::n_estimates(SLOTS));
    assert_eq!(dim, 19, "the shipped identification action");
    let prior = batch.prior().unwrap().clone();
    let truth = batch.sim(0).truth().0.to_vec();
    let encode = |v: &[f64]| -> Vec<f32> {
        let mut a = vec![0.0f32; SLOTS];
        a.extend(
            (0..v.len()).map(|k| (2.0 * (v[k] - prior.low()[k]) / (prior.high()[k] - prior.low()[k]) - 1.0) as f32),
        );
        a
    };
    batch.step(&encode(&truth), None).unwrap();
    let exact = batch.outcomes()[0].reward;
    assert!(exact.abs() < 1e-6, "true parameters score about 0: {exact}");
    let off: Vec<f64> = truth.iter().zip(prior.high()).map(|(t, h)| 0.5 * (t + h)).collect();
    batch.step(&encode(&off), None).unwrap();
    assert!(batch.outcomes()[0].reward < exact - 0.01);
    assert!(matches!(batch.step(&[0.0; SLOTS], None), Err(BatchError::ActionShape { .. })));
}

/// A spec whose step is far too coarse for its light, fast links: the simulation must blow up.
const UNSTABLE: &str = r#"{
  "robot": {"joints": [
    {"type": "revolute", "alpha": 1.5707963, "mass": 0.01, "com": [0.05, 0, 0], "inertia": [[1e-6,0,0],[0,1e-5,0],[0,0,1e-5]]},
    {"type": "revolute", "alpha": 1.5707963, "a": 0.1, "mass": 0.01, "com": [0.05, 0, 0], "inertia": [[1e-6,0,0],[0,1e-5,0],[0,0,1e-5]]}
  ]},
  "simulation": {"dt": 0.5, "substeps": 1, "integrator": "rk4", "duration": 1000.0},
  "action": {"revolute_effort": 50.0, "gravity_compensation": false},
  "task": {"kind": "reach"}
}"#;

#[test]
fn a_diverging_simulation_truncates_with_a_flag_and_never_emits_nan() {
    let mut batch = Batch::new(UNSTABLE, 1, 0).unwrap();
    let before_episode_end = batch.config().episode_steps() - 1;
    let mut diverged_at = None;
    for t in 0..before_episode_end {
        batch.step(&[1.0, -1.0, 0.0, 0.0, 0.0, 0.0], None).unwrap();
        assert!(batch.observations().iter().all(|v| v.is_finite()), "NaN in the observation at step {t}");
        assert!(batch.outcomes()[0].reward.is_finite());
        if batch.outcomes()[0].diverged {
            assert!(batch.outcomes()[0].truncated, "divergence ends the episode");
            diverged_at = Some(t);
            break;
        }
    }
    assert!(diverged_at.is_some(), "the coarse step must diverge before the time limit");
}

/// The shipped specs of every task: reach; identification with IMUs; excitation (estimator).
const TASK_SPECS: [&str; 3] = [
    SPEC,
    include_str!("../../../python/aaria/specs/aaria-v0.json"),
    include_str!("../../../python/aaria/specs/aaria-excite-v0.json"),
];

/// Steps envs 0 and 1 for 22 steps (env 1 reset with a given robot and start at step 15,
/// env 2 idle after it), the state of a running episode of every kind.
fn ran_batch(spec: &str) -> Batch {
    let mut batch = Batch::new(spec, 3, 11).unwrap();
    let dim = batch.action_dim();
    let acts =
        |t: usize| -> Vec<f32> { (0..3 * dim).map(|i| (((i * 7 + t * 13) % 17) as f32 / 8.0 - 1.0) * 0.9).collect() };
    for t in 0..15 {
        batch.step(&acts(t), None).unwrap();
    }
    let robot = aaria_robot::sample_robot(spec, 999).unwrap();
    let n = robot.joints.len();
    let initial = InitialState { q: vec![0.2; n], qd: vec![-0.5; n] };
    batch.reset_with(1, 42, Some(&robot.to_json()), Some(&initial)).unwrap();
    for t in 15..22 {
        batch.step(&acts(t), Some(&[true, true, false])).unwrap();
    }
    batch
}

/// The reach spec observing every part, with history and statistics (`qdd` is read from the
/// dynamics work space, the memory from the episode so far).
fn spec_observing_everything() -> String {
    let mut spec: serde_json::Value = serde_json::from_str(SPEC).unwrap();
    spec["observation"] = serde_json::json!({
        "parts": ["q", "qd", "qdd", "effort", "mask", "tool", "target", "imu", "imu_mask"],
        "history": {"steps": 3, "parts": ["qdd", "effort", "imu"]},
        "statistics": ["qd", "imu"],
    });
    spec.to_string()
}

#[test]
fn a_batch_restored_from_its_states_continues_bit_for_bit() {
    let everything = spec_observing_everything();
    for spec in TASK_SPECS.into_iter().chain([everything.as_str()]) {
        let mut batch = ran_batch(spec);
        let states: Vec<EnvState> = batch.states();
        assert_eq!(states[1].episode.seed, 42);
        assert!(states[1].episode.initial.is_some() && states[1].episode.robot.is_some());
        let through_json = states.iter().map(|s| EnvState::from_json(&s.to_json()).unwrap()).collect();
        let mut restored = Batch::restore(spec, through_json).unwrap();
        assert_eq!(restored.observations(), batch.observations());
        assert_eq!(restored.outcomes(), batch.outcomes());
        assert_eq!(restored.sim(1).robot_json().unwrap(), batch.sim(1).robot_json().unwrap());
        let dim = batch.action_dim();
        for t in 22..60 {
            let a: Vec<f32> = (0..3 * dim).map(|i| ((i * 5 + t * 3) % 11) as f32 / 5.0 - 1.0).collect();
            batch.step(&a, None).unwrap();
            restored.step(&a, None).unwrap();
            assert_eq!(restored.observations(), batch.observations(), "step {t}");
            assert_eq!(restored.outcomes(), batch.outcomes(), "step {t}");
            assert_eq!(restored.sim(0).estimate_error().to_bits(), batch.sim(0).estimate_error().to_bits());
        }
    }
}

#[test]
fn a_state_does_not_grow_with_the_episode() {
    let mut batch = Batch::new(TASK_SPECS[1], 1, 3).unwrap();
    let size = |b: &Batch| b.state(0).unwrap().to_json().len();
    batch.step(&vec![0.1; batch.action_dim()], None).unwrap();
    let early = size(&batch);
    for _ in 0..200 {
        batch.step(&vec![0.1; batch.action_dim()], None).unwrap();
    }
    assert!(size(&batch) <= early + 64, "{} bytes after 201 steps, {early} after one", size(&batch));
}

#[test]
fn a_bad_state_is_refused_with_its_path() {
    let batch = ran_batch(TASK_SPECS[1]);
    let good = batch.state(0).unwrap().to_json();
    let mut value: serde_json::Value = serde_json::from_str(&good).unwrap();
    value["sim"]["q"].as_array_mut().unwrap().push(0.0.into());
    let short = EnvState::from_json(&value.to_string()).unwrap();
    let err = Batch::restore(TASK_SPECS[1], vec![short]).unwrap_err();
    assert!(err.to_string().contains("states[0].state.q"), "{err}");
    let mut value: serde_json::Value = serde_json::from_str(&good).unwrap();
    value["sim"]["sensors"]["progress"][0]["readings"] = u64::MAX.into();
    let runaway = EnvState::from_json(&value.to_string()).unwrap();
    let err = Batch::restore(TASK_SPECS[1], vec![runaway]).unwrap_err();
    assert!(err.to_string().contains("sensors.progress[0].readings"), "{err}");
    let err = EnvState::from_json(&good.replace("\"steps\"", "\"stpes\"")).unwrap_err();
    assert!(err.to_string().contains("sim"), "{err}");
    assert!(matches!(batch.state(3), Err(BatchError::Index { .. })));
}
