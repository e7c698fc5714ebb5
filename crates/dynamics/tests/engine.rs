//! The engine entry ([`advance_group`], [`evaluate_group`]): under the exponential integrator a
//! robot's bits do not depend on its group (alone on one lane or with three others on four);
//! under the other integrators, and for a chain longer than the lanes take, each robot is the
//! scalar [`advance`] / [`evaluate_state`] bit for bit; a [`StructureGroup`] under
//! semi-implicit Euler follows the scalar Euler step of each of its robots.

mod common;

use aaria_dynamics::{
    Data, GroupWork, Integrator, JointKind, LANES, LaneRobot, Model, NoDrive, State, StepOptions, StructureGroup,
    advance, advance_group, evaluate_group, evaluate_state, set_effort,
};

/// Robot `i`'s start: positions and velocities from its index.
fn start(model: &Model, i: usize) -> State {
    let mut state = State::zeros(model);
    for k in 0..model.nv() {
        state.q[k] = 0.1 * (k as f64 + 1.0) * (i as f64 + 1.0).sin();
        state.qd[k] = 0.2 * ((k + i) as f64).cos();
    }
    state
}

fn effort(model: &Model, i: usize) -> Vec<f64> {
    (0..model.nv()).map(|k| ((k * 7 + i) as f64).sin()).collect()
}

/// The robots `(i, model)` (robot `i`'s start and efforts) advanced by the engine as one group,
/// robot `k` in slot `slots[k]`, and evaluated, three times: each robot's `(q, qd, qdd)`.
fn grouped(robots: &[(usize, &Model)], slots: &[usize], opts: &StepOptions) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let models: Vec<&Model> = robots.iter().map(|r| r.1).collect();
    let mut states: Vec<State> = robots.iter().map(|&(i, m)| start(m, i)).collect();
    let mut datas: Vec<Data> = models.iter().map(|m| Data::new(m)).collect();
    let efforts: Vec<Vec<f64>> = robots.iter().map(|&(i, m)| effort(m, i)).collect();
    let mut work = GroupWork::default();
    for _ in 0..3 {
        let mut members = models.iter().zip(datas.iter_mut()).zip(states.iter_mut()).zip(&efforts);
        let mut lanes: [Option<LaneRobot<'_>>; LANES] = Default::default();
        for &slot in slots {
            let (((model, data), state), effort) = members.next().expect("a robot per slot");
            lanes[slot] = Some(LaneRobot { model, data, state, effort, drive: &NoDrive });
        }
        assert!(advance_group(&mut work, &mut lanes, opts).iter().all(Result::is_ok));
        assert!(evaluate_group(&mut work, &mut lanes, opts.integrator).iter().all(Result::is_ok));
    }
    states.into_iter().zip(datas).map(|(s, d)| (s.q, s.qd, d.qdd)).collect()
}

/// `model` (robot `i`) advanced and evaluated by the scalar engine, as [`grouped`] does.
fn scalar(model: &Model, i: usize, opts: &StepOptions) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (mut state, mut data) = (start(model, i), Data::new(model));
    for _ in 0..3 {
        advance(model, &mut data, &mut state, &effort(model, i), &NoDrive, opts).unwrap();
        evaluate_state(model, &mut data, &mut state, &NoDrive).unwrap();
    }
    (state.q, state.qd, data.qdd)
}

fn options(integrator: Integrator) -> StepOptions {
    StepOptions { dt: 2.5e-3, substeps: 4, integrator }
}

#[test]
fn a_robot_has_the_same_bits_alone_and_in_any_group() {
    let models: Vec<Model> = (0..4).map(|s| common::chain(1 + s as usize, 40 + s)).collect();
    let robots: Vec<(usize, &Model)> = models.iter().enumerate().collect();
    let opts = options(Integrator::Exponential);
    let four = grouped(&robots, &[0, 1, 2, 3], &opts);
    for i in 0..models.len() {
        let alone = grouped(&robots[i..=i], &[i], &opts);
        assert_eq!(alone[0], four[i], "robot {i}: alone on one lane vs in the group of four");
        let elsewhere = grouped(&robots[i..=i], &[(i + 1) % LANES], &opts);
        assert_eq!(elsewhere[0], four[i], "robot {i} in another slot");
    }
    let pair = grouped(&robots[1..3], &[3, 0], &opts);
    assert_eq!((&pair[0], &pair[1]), (&four[1], &four[2]), "a group of two in other slots");
}

#[test]
fn other_integrators_and_long_chains_are_the_scalar_engine_bit_for_bit() {
    let models: Vec<Model> = (0..3).map(|s| common::chain(2 + s as usize, 70 + s)).collect();
    for integrator in [Integrator::Rk4, Integrator::SemiImplicitEuler] {
        let opts = options(integrator);
        let robots: Vec<(usize, &Model)> = models.iter().enumerate().collect();
        let group = grouped(&robots, &[0, 1, 2], &opts);
        for (i, model) in models.iter().enumerate() {
            assert_eq!(group[i], scalar(model, i, &opts), "{integrator:?}, robot {i}");
        }
    }
    // Nine bodies (eight dofs and a fixed joint): longer than the lanes take, so the group goes to
    // the scalar engine.
    let nine = common::chain_with(9, 5, |i, j| {
        if i == 4 {
            j.kind = JointKind::Fixed;
        }
    });
    let long = [nine, common::chain(3, 6)];
    let opts = options(Integrator::Exponential);
    let group = grouped(&[(0, &long[0]), (1, &long[1])], &[0, 1], &opts);
    assert_eq!(group[0], scalar(&long[0], 0, &opts));
    assert_eq!(group[1], scalar(&long[1], 1, &opts));
}

#[test]
fn a_structure_group_follows_each_robot_s_scalar_euler_step() {
    // One structure: three revolute joints, the rest of each robot random.
    let revolute = |_: usize, j: &mut aaria_dynamics::Joint| j.kind = JointKind::Revolute;
    let models: Vec<Model> = (0..LANES as u64).map(|s| common::chain_with(3, 90 + s, revolute)).collect();
    let (h, steps) = (1e-3, 200);
    let lanes = std::array::from_fn(|l| &models[l]);
    assert!(models.iter().all(|m| StructureGroup::takes(m, Integrator::SemiImplicitEuler)));
    let mut group = StructureGroup::new(lanes, Integrator::SemiImplicitEuler, h).unwrap();
    let drive = |l: usize, k: usize, t: f64| (2.0 * t + (l + k) as f64).sin();
    for step in 0..steps {
        let t = step as f64 * h;
        group.hold_efforts(|l, k| drive(l, k, t));
        group.begin_step().unwrap();
        group.substep(0, t, drive).unwrap();
    }
    for (l, model) in models.iter().enumerate() {
        let (mut state, mut data) = (State::zeros(model), Data::new(model));
        let opts = StepOptions { dt: h, substeps: 1, integrator: Integrator::SemiImplicitEuler };
        for step in 0..steps {
            let effort: Vec<f64> = (0..model.nv()).map(|k| drive(l, k, step as f64 * h)).collect();
            advance(model, &mut data, &mut state, &effort, &NoDrive, &opts).unwrap();
        }
        set_effort(model, &mut data, &vec![0.0; model.nv()]).unwrap();
        for k in 0..model.nv() {
            let (q, qd) = (group.q(k, l), group.qd(k, l));
            assert!((q - state.q[k]).abs() <= 1e-9 * (1.0 + q.abs()), "lane {l} dof {k}: q {q} vs {}", state.q[k]);
            assert!(
                (qd - state.qd[k]).abs() <= 1e-9 * (1.0 + qd.abs()),
                "lane {l} dof {k}: qd {qd} vs {}",
                state.qd[k]
            );
        }
    }
}
