//! The batch of environments: determinism whatever the batch size and thread count, bad actions
//! refused before anything moves, episodes truncated at the time limit.

use aaria_env::InitialState;
use aaria_env::{Batch, BatchError, History};

/// Joint slots of the shipped specs (six, as for every spec of up to six joint rows).
const SLOTS: usize = aaria_robot::MIN_JOINT_SLOTS;

const SPEC: &str = include_str!("../../../python/aaria/specs/aaria-reach-v0.json");

fn actions(num_envs: usize, step: usize) -> Vec<f32> {
    (0..num_envs * SLOTS).map(|i| (((i * 7 + step * 13) % 17) as f32 / 8.0 - 1.0) * 0.9).collect()
}

#[test]
fn env_i_of_a_batch_equals_a_batch_of_one_seeded_s_plus_i() {
    let mut batch = Batch::new(SPEC, 3, 40).unwrap();
    let mut singles: Vec<Batch> = (0..3).map(|i| Batch::new(SPEC, 1, 40 + i).unwrap()).collect();
    for t in 0..30 {
        let a = actions(3, t);
        batch.step(&a, None).unwrap();
        for (i, single) in singles.iter_mut().enumerate() {
            single.step(&a[i * SLOTS..(i + 1) * SLOTS], None).unwrap();
            let d = single.layout().size;
            assert_eq!(&batch.obs[i * d..(i + 1) * d], &single.obs[..], "env {i} at step {t}");
            assert_eq!(batch.outcomes[i], single.outcomes[0]);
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
            batch.obs.clone()
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn bad_actions_are_refused_and_nothing_moves() {
    let mut batch = Batch::new(SPEC, 2, 1).unwrap();
    let before = batch.obs.clone();
    let mut a = actions(2, 0);
    a[5] = f32::NAN;
    assert_eq!(batch.step(&a, None), Err(BatchError::NonFinite { index: 5 }));
    assert!(matches!(batch.step(&a[..3], None), Err(BatchError::ActionShape { .. })));
    assert_eq!(batch.obs, before);
}

#[test]
fn episodes_truncate_at_the_time_limit_and_reset_draws_a_new_robot() {
    let mut batch = Batch::new(SPEC, 1, 3).unwrap();
    let steps = batch.config().episode_steps();
    assert_eq!(steps, 200);
    for t in 0..steps {
        batch.step(&actions(1, t), None).unwrap();
        assert_eq!(batch.outcomes[0].truncated, t + 1 == steps, "step {t}");
        assert!(batch.obs.iter().all(|v| v.is_finite()));
    }
    let old = batch.sim(0).robot().clone();
    batch.reset(0, 4).unwrap();
    assert_ne!(batch.sim(0).robot(), &old);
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
        a.extend((0..v.len()).map(|k| (2.0 * (v[k] - prior.lo[k]) / (prior.hi[k] - prior.lo[k]) - 1.0) as f32));
        a
    };
    batch.step(&encode(&truth), None).unwrap();
    let exact = batch.outcomes[0].reward;
    assert!(exact.abs() < 1e-6, "true parameters score about 0: {exact}");
    let off: Vec<f64> = truth.iter().zip(&prior.hi).map(|(t, h)| 0.5 * (t + h)).collect();
    batch.step(&encode(&off), None).unwrap();
    assert!(batch.outcomes[0].reward < exact - 0.01);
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
        assert!(batch.obs.iter().all(|v| v.is_finite()), "NaN in the observation at step {t}");
        assert!(batch.outcomes[0].reward.is_finite());
        if batch.outcomes[0].diverged {
            assert!(batch.outcomes[0].truncated, "divergence ends the episode");
            diverged_at = Some(t);
            break;
        }
    }
    assert!(diverged_at.is_some(), "the coarse step must diverge before the time limit");
}

#[test]
fn a_batch_restored_from_its_histories_continues_bit_for_bit() {
    let mut batch = Batch::new(SPEC, 3, 11).unwrap();
    for t in 0..15 {
        batch.step(&actions(3, t), None).unwrap();
    }
    let robot = aaria_robot::sample_robot(SPEC, 999).unwrap();
    let n = robot.joints.len();
    let initial = InitialState { q: vec![0.2; n], qd: vec![-0.5; n] };
    batch.reset_with(1, 42, Some(&robot.to_json()), Some(&initial)).unwrap();
    for t in 15..22 {
        batch.step(&actions(3, t), Some(&[true, true, false])).unwrap();
    }
    let histories: Vec<History> = batch.histories().to_vec();
    assert_eq!(histories[1].seed, 42);
    assert_eq!(histories[1].initial.as_ref(), Some(&initial));
    assert_eq!(histories[2].actions.len(), 15 * SLOTS, "an inactive env records nothing");
    let mut restored = Batch::restore(SPEC, histories).unwrap();
    assert_eq!(restored.obs, batch.obs);
    assert_eq!(restored.outcomes, batch.outcomes);
    assert_eq!(restored.sim(1).robot_json(), robot.to_json());
    for t in 22..40 {
        batch.step(&actions(3, t), None).unwrap();
        restored.step(&actions(3, t), None).unwrap();
        assert_eq!(restored.obs, batch.obs, "step {t}");
    }
}

#[test]
fn a_bad_history_is_refused() {
    let bad = vec![History { seed: 0, actions: vec![0.0; SLOTS + 1], ..History::default() }];
    assert!(matches!(Batch::restore(SPEC, bad), Err(BatchError::ActionShape { .. })));
    let nan = vec![History { seed: 0, actions: vec![f32::NAN; SLOTS], ..History::default() }];
    assert!(matches!(Batch::restore(SPEC, nan), Err(BatchError::NonFinite { .. })));
}
