//! The exponential integrator on lanes ([`advance_lanes`]) and the evaluation at a step's end
//! ([`evaluate_lanes`]): each robot of a group of mixed structure follows its own scalar
//! [`advance`] and [`evaluate_state`] up to rounding, its bits do not depend on the group (its
//! lane count, its neighbours, their failures, what its lane held before), and a failure stays its
//! own.

mod common;

use aaria_dynamics::{
    Actuation, Data, Drive, Integrator, JointKind, LaneData, LaneRobot, Lanes, Model, State, StepOptions, Width,
    advance, advance_lanes, evaluate_lanes, evaluate_state, hybrid_lanes,
};
use common::Rng;

/// Motion-controlled joints follow `q = 0.3·sin(2t + k)`.
struct Sine;

impl Drive for Sine {
    fn prescribed(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        for k in 0..q.len() {
            if k % 3 == 1 {
                let phase = 2.0 * t + k as f64;
                (q[k], qd[k], qdd[k]) = (0.3 * phase.sin(), 0.6 * phase.cos(), -1.2 * phase.sin());
            }
        }
    }
}

/// A chain of 1-6 joints of mixed kinds, stiff damping on some, friction and limits on others,
/// dof 1 and 4 (when revolute or prismatic) motion-controlled (as [`Sine`] prescribes them).
fn robot(seed: u64) -> Model {
    let mut rng = Rng(seed ^ 0xab);
    let n = 1 + (rng.next_u64() % 6) as usize;
    let mut dof = 0;
    common::chain_with(n, seed, |i, j| {
        if i > 0 && rng.uniform(0.0, 1.0) < 0.15 {
            j.kind = JointKind::Fixed;
            return;
        }
        if dof % 3 == 1 {
            j.actuation = Actuation::Motion;
        }
        dof += 1;
        j.damping = if rng.uniform(0.0, 1.0) < 0.5 { rng.uniform(1.0, 200.0) } else { 0.0 };
        j.friction = if rng.uniform(0.0, 1.0) < 0.3 { rng.uniform(0.01, 0.5) } else { 0.0 };
        if rng.uniform(0.0, 1.0) < 0.3 {
            j.limits = [-0.2, 0.25];
        }
    })
}

const OPTS: StepOptions = StepOptions { dt: 2.5e-3, substeps: 4, integrator: Integrator::Exponential };

fn effort(model: &Model, call: usize) -> Vec<f64> {
    (0..model.nv()).map(|k| ((k * 7 + call * 3) % 11) as f64 - 5.0).collect()
}

/// `calls` advances of `models` grouped `W` at a time (in the given order), from rest.
fn grouped<const W: usize>(models: &[Model], order: &[usize], calls: usize, opts: &StepOptions) -> Vec<State>
where
    Lanes<W>: Width,
{
    let mut states: Vec<State> = models.iter().map(State::zeros).collect();
    let mut datas: Vec<Data> = models.iter().map(Data::new).collect();
    let mut lanes = LaneData::<W>::for_chains(6);
    for call in 0..calls {
        let efforts: Vec<Vec<f64>> = models.iter().map(|m| effort(m, call)).collect();
        for group in order.chunks(W) {
            let mut robots: Vec<Option<LaneRobot<'_>>> = Vec::new();
            let mut picked: Vec<(usize, &mut State, &mut Data)> = states
                .iter_mut()
                .zip(datas.iter_mut())
                .enumerate()
                .filter(|(i, _)| group.contains(i))
                .map(|(i, (s, d))| (i, s, d))
                .collect();
            picked.sort_by_key(|(i, ..)| group.iter().position(|g| g == i));
            for (i, state, data) in picked {
                robots.push(Some(LaneRobot { model: &models[i], data, state, effort: &efforts[i], drive: &Sine }));
            }
            let results = advance_lanes(&mut lanes, &mut robots, opts).unwrap();
            assert!(results.iter().all(Result::is_ok), "{results:?}");
        }
    }
    states
}

fn bits(states: &[State]) -> Vec<u64> {
    states.iter().flat_map(|s| s.q.iter().chain(&s.qd).chain([&s.t]).map(|v| v.to_bits())).collect()
}

#[test]
fn each_lane_follows_its_scalar_advance() {
    let models: Vec<Model> = (0..12).map(robot).collect();
    let calls = 40;
    let lanes = grouped::<4>(&models, &(0..12).collect::<Vec<_>>(), calls, &OPTS);
    for (i, model) in models.iter().enumerate() {
        let (mut state, mut data) = (State::zeros(model), Data::new(model));
        for call in 0..calls {
            advance(model, &mut data, &mut state, &effort(model, call), &Sine, &OPTS).unwrap();
        }
        for (a, b) in state.q.iter().chain(&state.qd).zip(lanes[i].q.iter().chain(&lanes[i].qd)) {
            assert!((a - b).abs() <= 1e-9 * (1.0 + a.abs()), "robot {i}: scalar {a}, lanes {b}");
        }
        assert_eq!(state.t, lanes[i].t);
    }
}

/// Robots whose limits stop several coupled joints at once (each stop changes the others'
/// velocities through the inverse mass matrix the lanes solve with) follow their scalar steps.
#[test]
fn limits_stop_coupled_joints_as_the_scalar_step() {
    let limited = |seed: u64| {
        let mut rng = Rng(seed ^ 0xef);
        common::chain_with(2 + (seed % 5) as usize, seed, |_, j| {
            j.damping = rng.uniform(0.0, 5.0);
            j.limits = [-0.05, 0.05];
        })
    };
    let models: Vec<Model> = (70..78).map(limited).collect();
    let calls = 30;
    let order: Vec<usize> = (0..models.len()).collect();
    let mut at_limits = 0;
    for calls in (5..=calls).step_by(5) {
        let lanes = grouped::<4>(&models, &order, calls, &OPTS);
        for (i, model) in models.iter().enumerate() {
            let (mut state, mut data) = (State::zeros(model), Data::new(model));
            for call in 0..calls {
                advance(model, &mut data, &mut state, &effort(model, call), &Sine, &OPTS).unwrap();
            }
            for (a, b) in state.q.iter().chain(&state.qd).zip(lanes[i].q.iter().chain(&lanes[i].qd)) {
                assert!((a - b).abs() <= 1e-9 * (1.0 + a.abs()), "robot {i} call {calls}: scalar {a}, lanes {b}");
            }
            at_limits += usize::from(lanes[i].q.iter().filter(|q| q.abs() == 0.05).count() >= 2);
        }
    }
    assert!(at_limits >= 20, "the case: robots with two joints on a limit after a step, {at_limits} times");
}

#[test]
fn a_robot_has_the_same_bits_in_any_group() {
    let models: Vec<Model> = (20..31).map(robot).collect();
    let forward: Vec<usize> = (0..11).collect();
    let shuffled = [7, 2, 10, 0, 5, 9, 1, 3, 8, 6, 4];
    let alone = bits(&grouped::<1>(&models, &forward, 15, &OPTS));
    assert_eq!(bits(&grouped::<4>(&models, &forward, 15, &OPTS)), alone, "groups of four (the last of three)");
    assert_eq!(bits(&grouped::<4>(&models, &shuffled, 15, &OPTS)), alone, "other neighbours");
}

#[test]
fn a_diverging_robot_fails_alone() {
    let models: Vec<Model> = (40..44).map(robot).collect();
    let mut lanes = LaneData::<4>::for_chains(6);
    let mut states: Vec<State> = models.iter().map(State::zeros).collect();
    let mut datas: Vec<Data> = models.iter().map(Data::new).collect();
    let efforts: Vec<Vec<f64>> = models
        .iter()
        .enumerate()
        .map(|(i, m)| if i == 2 { vec![f64::INFINITY; m.nv()] } else { effort(m, 0) })
        .collect();
    let mut robots: Vec<Option<LaneRobot<'_>>> = Vec::new();
    for (i, (state, data)) in states.iter_mut().zip(datas.iter_mut()).enumerate() {
        robots.push(Some(LaneRobot { model: &models[i], data, state, effort: &efforts[i], drive: &Sine }));
    }
    let mut opts = OPTS;
    opts.substeps = 1;
    let results = advance_lanes(&mut lanes, &mut robots, &opts).unwrap();
    drop(robots);
    for (i, r) in results.iter().enumerate() {
        assert_eq!(r.is_err(), i == 2, "robot {i}: {r:?}");
    }
    let mut others = models.clone();
    others.remove(2);
    let alone = grouped::<1>(&others, &[0, 1, 2], 1, &opts);
    states.remove(2);
    assert_eq!(bits(&states), bits(&alone), "its neighbours step as if it were not there");
}

/// A robot whose last body has no mass (its joint's articulated inertia is zero at every
/// position: the sweep is singular wherever it is) fails alone, its neighbours step as alone,
/// and so do robots on their limits beside it (their responses from the lanes, not from a
/// scalar fallback the neighbour's failure would force).
#[test]
fn a_singular_robot_fails_alone() {
    let mut models: Vec<Model> =
        (70..73).map(|seed| common::chain_with(3, seed, |_, j| j.limits = [-0.02, 0.02])).collect();
    models.insert(
        1,
        common::chain_with(3, 9, |i, j| {
            if i == 2 {
                j.kind = JointKind::Revolute;
                j.body = aaria_dynamics::BodyInertia::ZERO;
            }
        }),
    );
    let mut lanes = LaneData::<4>::for_chains(6);
    let mut states: Vec<State> = models.iter().map(State::zeros).collect();
    let mut datas: Vec<Data> = models.iter().map(Data::new).collect();
    let efforts: Vec<Vec<f64>> = models.iter().map(|m| effort(m, 0)).collect();
    for _ in 0..3 {
        let mut robots: Vec<Option<LaneRobot<'_>>> = Vec::new();
        for (i, (state, data)) in states.iter_mut().zip(datas.iter_mut()).enumerate() {
            robots.push(Some(LaneRobot { model: &models[i], data, state, effort: &efforts[i], drive: &Sine }));
        }
        let results = advance_lanes(&mut lanes, &mut robots, &OPTS).unwrap();
        for (i, r) in results.iter().enumerate() {
            assert_eq!(r.is_err(), i == 1, "robot {i}: {r:?}");
        }
    }
    let mut others = models.clone();
    others.remove(1);
    let mut alone: Vec<State> = others.iter().map(State::zeros).collect();
    let mut alone_datas: Vec<Data> = others.iter().map(Data::new).collect();
    let mut lane1 = LaneData::<1>::for_chains(6);
    for ((m, s), d) in others.iter().zip(&mut alone).zip(&mut alone_datas) {
        for _ in 0..3 {
            let e = effort(m, 0);
            let mut robots = [Some(LaneRobot { model: m, data: d, state: s, effort: &e, drive: &Sine })];
            assert!(advance_lanes(&mut lane1, &mut robots, &OPTS).unwrap()[0].is_ok());
        }
    }
    // The step's end evaluation: the neighbours' accelerations and efforts as alone.
    let mut robots: Vec<Option<LaneRobot<'_>>> = Vec::new();
    for (i, (state, data)) in states.iter_mut().zip(datas.iter_mut()).enumerate() {
        robots.push(Some(LaneRobot { model: &models[i], data, state, effort: &[], drive: &Sine }));
    }
    let results = evaluate_lanes(&mut lanes, &mut robots).unwrap();
    drop(robots);
    assert!(results[1].is_err() && results.iter().filter(|r| r.is_ok()).count() == 3, "{results:?}");
    for (k, i) in [0, 2, 3].into_iter().enumerate() {
        let (m, s, d) = (&others[k], &mut alone[k], &mut alone_datas[k]);
        let mut robots = [Some(LaneRobot { model: m, data: d, state: s, effort: &[], drive: &Sine })];
        assert!(evaluate_lanes(&mut lane1, &mut robots).unwrap()[0].is_ok());
        let values = |d: &Data| d.qdd.iter().chain(&d.tau).map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(values(&datas[i]), values(&alone_datas[k]), "robot {i}'s evaluation");
    }
    states.remove(1);
    assert!(states.iter().any(|s| s.q.iter().any(|q| q.abs() == 0.02)), "the case: robots on a limit");
    assert_eq!(bits(&states), bits(&alone), "its neighbours step as if it were not there");
}

/// A work space for chains longer than the lanes' rows is an error of the group, not a panic.
#[test]
fn lanes_too_long_are_an_error() {
    let model = robot(3);
    let (mut state, mut data) = (State::zeros(&model), Data::new(&model));
    let e = effort(&model, 0);
    let mut robots = [Some(LaneRobot { model: &model, data: &mut data, state: &mut state, effort: &e, drive: &Sine })];
    let result = advance_lanes(&mut LaneData::<4>::for_chains(10), &mut robots, &OPTS);
    assert!(matches!(result, Err(aaria_dynamics::DynamicsError::BadOption(_))), "{result:?}");
}

/// A chain of 2-6 torque-controlled joints with damping, friction and limits.
fn free_robot(seed: u64) -> Model {
    let mut rng = Rng(seed ^ 0xcd);
    let n = 2 + (rng.next_u64() % 5) as usize;
    common::chain_with(n, seed, |_, j| {
        j.damping = rng.uniform(0.0, 50.0);
        j.friction = if rng.uniform(0.0, 1.0) < 0.5 { rng.uniform(0.01, 0.5) } else { 0.0 };
        j.limits = [-0.3, 0.3];
    })
}

/// Robots 50.. (the odd ones all torque-controlled) advanced `calls` scalar steps from rest (so that every evaluation input is set):
/// their models, states and work spaces.
fn advanced_robots(count: u64, calls: usize) -> (Vec<Model>, Vec<State>, Vec<Data>) {
    let models: Vec<Model> =
        (50..50 + count).map(|seed| if seed % 2 == 0 { robot(seed) } else { free_robot(seed) }).collect();
    let mut states: Vec<State> = models.iter().map(State::zeros).collect();
    let mut datas: Vec<Data> = models.iter().map(Data::new).collect();
    for ((m, s), d) in models.iter().zip(&mut states).zip(&mut datas) {
        for call in 0..calls {
            advance(m, d, s, &effort(m, call), &Sine, &OPTS).unwrap();
        }
    }
    (models, states, datas)
}

/// `evaluate_lanes` of the robots grouped `W` at a time in `order`: per robot its result and
/// its (qdd, tau) bits.
fn evaluated<const W: usize>(
    lanes: &mut LaneData<W>,
    models: &[Model],
    states: &[State],
    datas: &[Data],
    order: &[usize],
) -> Vec<(bool, Vec<u64>)>
where
    Lanes<W>: Width,
{
    let (mut states, mut datas) = (states.to_vec(), datas.to_vec());
    let mut out = vec![(false, Vec::new()); models.len()];
    for group in order.chunks(W) {
        let mut picked: Vec<(usize, &mut State, &mut Data)> = Vec::new();
        for (i, (s, d)) in states.iter_mut().zip(datas.iter_mut()).enumerate() {
            if group.contains(&i) {
                picked.push((i, s, d));
            }
        }
        picked.sort_by_key(|(i, ..)| group.iter().position(|g| g == i));
        let ids: Vec<usize> = picked.iter().map(|p| p.0).collect();
        let mut robots: Vec<Option<LaneRobot<'_>>> = picked
            .into_iter()
            .map(|(i, state, data)| Some(LaneRobot { model: &models[i], data, state, effort: &[], drive: &Sine }))
            .collect();
        let results = evaluate_lanes(lanes, &mut robots).unwrap();
        for (l, r) in robots.iter().enumerate() {
            let r = r.as_ref().expect("present");
            let values = r.data.qdd.iter().chain(&r.data.tau).map(|v| v.to_bits()).collect();
            out[ids[l]] = (results[l].is_ok(), values);
        }
    }
    out
}

#[test]
fn the_lane_evaluation_is_the_scalar_one() {
    let (models, states, datas) = advanced_robots(9, 6);
    assert!(models.iter().any(|m| m.joints().iter().any(|j| j.actuation == Actuation::Motion)));
    assert!(models.iter().any(|m| m.joints().iter().all(|j| j.actuation != Actuation::Motion)));
    let order: Vec<usize> = (0..9).collect();
    let lanes = evaluated(&mut LaneData::<4>::for_chains(6), &models, &states, &datas, &order);
    for (i, model) in models.iter().enumerate() {
        let (mut state, mut data) = (states[i].clone(), datas[i].clone());
        evaluate_state(model, &mut data, &mut state, &Sine).unwrap();
        let (ok, bits) = &lanes[i];
        assert!(ok, "robot {i}");
        for (k, (a, b)) in data.qdd.iter().chain(&data.tau).zip(bits).enumerate() {
            let b = f64::from_bits(*b);
            assert!((a - b).abs() <= 1e-9 * (1.0 + a.abs()), "robot {i} entry {k}: scalar {a}, lanes {b}");
        }
    }
    let alone = evaluated(&mut LaneData::<1>::for_chains(6), &models, &states, &datas, &order);
    let shuffled = [4, 8, 0, 2, 7, 1, 6, 3, 5];
    assert_eq!(lanes, alone, "one lane and four give the same bits");
    assert_eq!(evaluated(&mut LaneData::<4>::for_chains(6), &models, &states, &datas, &shuffled), alone);
}

#[test]
fn a_non_finite_robot_fails_its_evaluation_alone() {
    let (models, mut states, datas) = advanced_robots(4, 3);
    states[1].q.fill(f64::NAN);
    let mut lanes = LaneData::<4>::for_chains(6);
    let got = evaluated(&mut lanes, &models, &states, &datas, &[0, 1, 2, 3]);
    let alone = evaluated(&mut LaneData::<1>::for_chains(6), &models, &states, &datas, &[0, 1, 2, 3]);
    for (i, (ok, bits)) in got.iter().enumerate() {
        assert_eq!(*ok, i != 1, "robot {i}");
        if i != 1 {
            assert_eq!(bits, &alone[i].1, "robot {i} evaluates as if robot 1 were not there");
        }
    }
}

/// The lanes' accelerations of `model` loaded in lane 0 of `lanes` at a fixed state.
fn lane_qdd(lanes: &mut LaneData<1>, model: &Model) -> Vec<u64> {
    lanes.load_chain(0, model, true).unwrap();
    let rows: Vec<[f64; 1]> = (0..6).map(|i| [0.1 * i as f64 - 0.2]).collect();
    let mut qdd = vec![[0.0]; 6];
    hybrid_lanes(lanes, &rows, &rows, &rows, &mut qdd).unwrap();
    qdd.iter().map(|v| v[0].to_bits()).collect()
}

#[test]
fn a_lane_reloads_whatever_it_held() {
    let (a, b) = (robot(3), robot(4));
    let fresh = |m: &Model| lane_qdd(&mut LaneData::for_chains(6), m);
    let mut lanes = LaneData::<1>::for_chains(6);
    assert_eq!(lane_qdd(&mut lanes, &a), fresh(&a));
    assert_eq!(lane_qdd(&mut lanes, &a.clone()), fresh(&a), "a clone is the same robot");
    assert_eq!(lane_qdd(&mut lanes, &b), fresh(&b), "another robot replaces it");
    assert_eq!(lane_qdd(&mut lanes, &a), fresh(&a), "and back");
    let rebuilt = common::chain_with(1, 3, |_, _| {}); // a new model: a new load
    assert_eq!(lane_qdd(&mut lanes, &rebuilt), fresh(&rebuilt));
    lanes.set_armature(&rebuilt, &[[5.0]]).unwrap();
    assert_eq!(lane_qdd(&mut lanes, &rebuilt), fresh(&rebuilt), "loading again clears the armature");
}
