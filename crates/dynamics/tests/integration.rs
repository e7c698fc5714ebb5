//! Time stepping: energy conservation, damping and friction only dissipate, stiff damping is
//! stable, position limits never add energy.

mod common;

use aaria_dynamics::{
    Data, Integrator, JointKind, Model, NoDrive, State, StepOptions, kinetic_energy, potential_energy, step,
};

fn energy(model: &Model, data: &mut Data, s: &State) -> f64 {
    kinetic_energy(model, data, &s.q, &s.qd).unwrap() + potential_energy(model, data, &s.q).unwrap()
}

fn revolute_chain(n: usize, seed: u64, damping: f64) -> Model {
    common::chain_with(n, seed, |_, j| {
        j.kind = JointKind::Revolute;
        j.damping = damping;
    })
}

#[test]
fn undamped_six_joint_chain_keeps_energy_under_rk4() {
    for seed in [1, 2, 3] {
        let model = revolute_chain(6, seed, 0.0);
        let mut data = Data::new(&model);
        let mut s = State::zeros(&model);
        s.qd = vec![1.0, -0.5, 0.8, 0.3, -1.2, 0.6];
        let e0 = energy(&model, &mut data, &s);
        let ke0 = kinetic_energy(&model, &mut data, &s.q, &s.qd).unwrap();
        let opts = StepOptions { dt: 1e-3, substeps: 10, integrator: Integrator::Rk4 };
        let (mut max_dev, mut max_ke) = (0.0_f64, ke0);
        for _ in 0..1000 {
            step(&model, &mut data, &mut s, &[0.0; 6], &NoDrive, &opts).unwrap();
            max_dev = max_dev.max((energy(&model, &mut data, &s) - e0).abs());
            max_ke = max_ke.max(kinetic_energy(&model, &mut data, &s.q, &s.qd).unwrap());
        }
        // Relative to the energy that sloshes between kinetic and potential over the run.
        let rel = max_dev / max_ke;
        assert!(rel < 1e-6, "seed {seed}: relative energy drift {rel:e} (|ΔE| {max_dev:e}, KE max {max_ke})");
        assert!(max_ke > 1.0, "the chain must move");
    }
}

#[test]
fn damping_and_friction_only_remove_energy() {
    for integrator in [Integrator::Rk4, Integrator::SemiImplicitEuler] {
        let model = common::chain_with(5, 11, |i, j| {
            j.kind = JointKind::Revolute;
            j.damping = 0.5 + i as f64;
            j.friction = 0.3;
        });
        let mut data = Data::new(&model);
        let mut s = State::zeros(&model);
        s.qd = vec![2.0, -1.0, 1.5, 0.5, -2.0];
        let opts = StepOptions { dt: 1e-3, substeps: 1, integrator };
        let e_start = energy(&model, &mut data, &s);
        let mut e_prev = e_start;
        for _ in 0..3000 {
            step(&model, &mut data, &mut s, &[0.0; 5], &NoDrive, &opts).unwrap();
            let e = energy(&model, &mut data, &s);
            // Semi-implicit Euler's conservative phase has O(h) energy error; RK4's is tiny.
            let slack = if integrator == Integrator::Rk4 { 1e-7 } else { 2e-3 } * e_start.abs().max(1.0);
            assert!(e <= e_prev + slack, "{integrator:?}: energy rose {e_prev} → {e}");
            e_prev = e;
        }
        assert!(e_prev < e_start - 0.5, "{integrator:?}: damping must dissipate: {e_start} → {e_prev}");
    }
}

#[test]
fn stiff_damping_of_the_thesis_is_stable_at_1khz() {
    // 1 N·m/(deg/s) = 57.3 N·m·s/rad on a 0.2 m, 40 mm square aluminium-light beam: b/I ≈ 1.3e4 s⁻¹.
    use aaria_dynamics::{BodyInertia, Joint, MdhRow};
    let mut j = Joint::new(JointKind::Revolute, MdhRow::default().placement());
    let beam = BodyInertia::rod_x(0.2, 0.04, 0.04, 1000.0);
    j.body = beam;
    j.damping = 57.3;
    let model = Model::new(vec![j], glam::DVec3::ZERO, None, BodyInertia::ZERO).unwrap();
    let inertia = beam.inertia.z_axis.z + beam.mass * 0.01;
    assert!(57.3 / inertia > 1.0e4, "b/I = {}", 57.3 / inertia);
    let mut data = Data::new(&model);
    for integrator in [Integrator::Rk4, Integrator::SemiImplicitEuler] {
        let mut s = State::zeros(&model);
        let opts = StepOptions { dt: 1e-3, substeps: 1, integrator };
        for _ in 0..2000 {
            step(&model, &mut data, &mut s, &[50.0], &NoDrive, &opts).unwrap();
            assert!(s.qd[0].is_finite() && s.qd[0].abs() <= 50.0 / 57.3 * (1.0 + 1e-9));
        }
        // Terminal velocity tau/b.
        assert!((s.qd[0] - 50.0 / 57.3).abs() < 1e-9, "{integrator:?}: {}", s.qd[0]);
    }
}

#[test]
fn position_limits_stop_joints_without_adding_energy() {
    let model = common::chain_with(3, 5, |i, j| {
        j.kind = JointKind::Revolute;
        j.limits = [-0.3 - 0.1 * i as f64, 0.4];
    });
    let mut data = Data::new(&model);
    let mut s = State::zeros(&model);
    s.qd = vec![3.0, -2.0, 4.0];
    let opts = StepOptions { dt: 1e-3, substeps: 1, integrator: Integrator::Rk4 };
    let mut e_prev = energy(&model, &mut data, &s);
    let mut hits = 0;
    for _ in 0..3000 {
        step(&model, &mut data, &mut s, &[0.0; 3], &NoDrive, &opts).unwrap();
        for (k, j) in model.joints().iter().enumerate() {
            assert!(s.q[k] >= j.limits[0] && s.q[k] <= j.limits[1]);
            hits += usize::from(s.q[k] == j.limits[0] || s.q[k] == j.limits[1]);
        }
        let e = energy(&model, &mut data, &s);
        // Snapping back onto the limit can lift a body by at most one step of travel.
        assert!(e <= e_prev + 1e-3, "energy rose {e_prev} → {e}");
        e_prev = e;
    }
    assert!(hits > 10, "the limits must be exercised");
}

#[test]
fn coulomb_friction_holds_a_joint_below_breakaway() {
    let model = common::chain_with(2, 9, |_, j| {
        j.kind = JointKind::Revolute;
        j.friction = 2.0;
    });
    let model = Model::new(model.joints().to_vec(), glam::DVec3::ZERO, None, model.payload()).unwrap();
    let mut data = Data::new(&model);
    let mut s = State::zeros(&model);
    let opts = StepOptions::default();
    for _ in 0..500 {
        step(&model, &mut data, &mut s, &[1.5, -1.0], &NoDrive, &opts).unwrap();
    }
    assert!(s.q.iter().all(|q| q.abs() < 1e-6), "held joints moved: {:?}", s.q);
    for _ in 0..500 {
        step(&model, &mut data, &mut s, &[3.0, 0.0], &NoDrive, &opts).unwrap();
    }
    assert!(s.q[0] > 1e-3, "above breakaway the joint must move: {:?}", s.q);
}

#[test]
fn efforts_saturate_at_the_limit() {
    let limited = common::chain_with(2, 21, |_, j| {
        j.kind = JointKind::Revolute;
        j.effort_limit = 1.0;
    });
    let unlimited = common::chain_with(2, 21, |_, j| j.kind = JointKind::Revolute);
    let (mut da, mut db) = (Data::new(&limited), Data::new(&unlimited));
    let (mut sa, mut sb) = (State::zeros(&limited), State::zeros(&unlimited));
    let opts = StepOptions::default();
    for _ in 0..200 {
        step(&limited, &mut da, &mut sa, &[10.0, -10.0], &NoDrive, &opts).unwrap();
        step(&unlimited, &mut db, &mut sb, &[1.0, -1.0], &NoDrive, &opts).unwrap();
    }
    assert_eq!(da.tau, vec![1.0, -1.0], "the reported effort is the saturated one");
    assert_eq!(sa, sb, "a saturated command moves the robot as the limit itself does");
}

#[test]
fn a_moving_base_is_felt_by_the_integrator() {
    use aaria_dynamics::{BaseMotion, Drive, Transform};
    struct Shaking;
    impl Drive for Shaking {
        fn base(&self, t: f64) -> BaseMotion {
            let a = glam::DVec3::new(5.0 * (10.0 * t).sin(), 0.0, 0.0);
            BaseMotion::from_world(Transform::IDENTITY, glam::DVec3::ZERO, glam::DVec3::ZERO, glam::DVec3::ZERO, a)
        }
    }
    let model = revolute_chain(3, 4, 0.0);
    let (mut d1, mut d2) = (Data::new(&model), Data::new(&model));
    let (mut still, mut shaken) = (State::zeros(&model), State::zeros(&model));
    for _ in 0..300 {
        step(&model, &mut d1, &mut still, &[0.0; 3], &NoDrive, &StepOptions::default()).unwrap();
        step(&model, &mut d2, &mut shaken, &[0.0; 3], &Shaking, &StepOptions::default()).unwrap();
    }
    let diff: f64 = still.q.iter().zip(&shaken.q).map(|(a, b)| (a - b).abs()).sum();
    assert!(diff > 1e-3, "base acceleration must change the motion ({diff})");
}

/// Runs `model` from `s` under `effort` for `steps` calls of `opts`; the final state.
fn run(model: &Model, s: &State, effort: &[f64], steps: usize, opts: &StepOptions) -> State {
    let mut data = Data::new(model);
    let mut s = s.clone();
    for _ in 0..steps {
        step(model, &mut data, &mut s, effort, &NoDrive, opts).unwrap();
    }
    s
}

#[test]
fn exponential_is_exact_for_stiff_damping_under_a_constant_effort() {
    // A damped joint with no gravity: I·qdd = τ − b·qd has qd = τ/b·(1 − e^{−b t/I}) exactly.
    let model = common::chain_with(1, 5, |_, j| {
        j.kind = JointKind::Revolute;
        j.damping = 573.0;
    });
    let model = Model::new(model.joints().to_vec(), glam::DVec3::ZERO, None, model.payload()).unwrap();
    let mut data = Data::new(&model);
    let inertia = aaria_dynamics::crba(&model, &mut data, &[0.0]).unwrap()[0];
    let (b, tau, h) = (573.0, 20.0, 5e-3);
    assert!(h * b / inertia > 1.0, "the test must be stiff (h·b/I = {})", h * b / inertia);
    let opts = StepOptions { dt: h, substeps: 1, integrator: Integrator::Exponential };
    for steps in [1, 3, 50] {
        let s = run(&model, &State::zeros(&model), &[tau], steps, &opts);
        let t = steps as f64 * h;
        let rate = b / inertia;
        let qd = tau / b * (1.0 - (-rate * t).exp());
        let q = tau / b * (t - (1.0 - (-rate * t).exp()) / rate);
        assert!((s.qd[0] - qd).abs() < 1e-12 * qd.abs().max(1.0), "qd after {steps}: {} vs {qd}", s.qd[0]);
        assert!((s.q[0] - q).abs() < 1e-12 * q.abs().max(1.0), "q after {steps}: {} vs {q}", s.q[0]);
    }
}

#[test]
fn exponential_converges_at_fourth_order_on_a_damped_six_joint_chain() {
    // Against RK4 at a 10 µs step, the error of steps h and h/2 falls by about 16.
    let model = revolute_chain(6, 8, 2.0);
    let mut s0 = State::zeros(&model);
    s0.qd = vec![1.0, -0.5, 0.8, 0.3, -1.2, 0.6];
    let effort = [1.0, -2.0, 0.5, 0.0, 0.3, -0.2];
    let reference =
        run(&model, &s0, &effort, 50, &StepOptions { dt: 1e-5, substeps: 1000, integrator: Integrator::Rk4 });
    let error = |dt: f64| {
        let substeps = (0.01 / dt).round() as usize;
        let s = run(&model, &s0, &effort, 50, &StepOptions { dt, substeps, integrator: Integrator::Exponential });
        s.q.iter().zip(&reference.q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
    };
    let (coarse, fine) = (error(2e-3), error(1e-3));
    let order = (coarse / fine).log2();
    assert!(fine < 1e-10 && (3.6..4.6).contains(&order), "errors {coarse:e} → {fine:e}, order {order}");
}

#[test]
fn exponential_without_damping_keeps_energy_closely() {
    let model = revolute_chain(4, 3, 0.0);
    let mut data = Data::new(&model);
    let mut s = State::zeros(&model);
    s.qd = vec![1.0, -0.5, 0.8, 0.3];
    let e0 = energy(&model, &mut data, &s);
    let s =
        run(&model, &s, &[0.0; 4], 200, &StepOptions { dt: 1e-3, substeps: 10, integrator: Integrator::Exponential });
    let drift = (energy(&model, &mut data, &s) - e0).abs() / e0.abs().max(1.0);
    // Fourth order, as RK4 (which keeps 1e-6 here, see docs/dynamics.md).
    assert!(drift < 2e-6, "relative energy drift {drift:e} over 2 s");
}

#[test]
fn integrator_names_round_trip() {
    for name in Integrator::NAMES {
        assert_eq!(name.parse::<Integrator>().unwrap().name(), name);
    }
    assert_eq!("semi_implicit_euler".parse::<Integrator>(), Ok(Integrator::SemiImplicitEuler));
    let err = "rk5".parse::<Integrator>().unwrap_err();
    assert!(err.to_string().contains("`rk5`") && err.to_string().contains("`euler`"), "{err}");
}

/// One work space refitted to models of different sizes in turn (as an environment batch's
/// thread uses it) steps each model to the same bits as a work space of its own, under every
/// integrator: nothing a step computes depends on the model the work space served before.
#[test]
fn a_refitted_work_space_steps_like_a_fresh_one() {
    let models: Vec<Model> = [(6, 1), (2, 2), (4, 3), (6, 4), (1, 5)]
        .into_iter()
        .map(|(n, seed)| {
            common::chain_with(n, seed, |k, j| {
                j.damping = if k % 2 == 0 { 40.0 } else { 0.0 };
                j.friction = 0.3;
            })
        })
        .collect();
    let mut shared = Data::new(&models[0]);
    for integrator in [Integrator::Rk4, Integrator::Exponential, Integrator::SemiImplicitEuler] {
        let opts = StepOptions { dt: 2e-3, substeps: 3, integrator };
        let mut states: Vec<State> = models.iter().map(State::zeros).collect();
        let mut fresh = states.clone();
        for round in 0..4 {
            for (i, model) in models.iter().enumerate() {
                let effort: Vec<f64> = (0..model.nv()).map(|k| ((k + round + i) % 5) as f64 - 2.0).collect();
                shared.fit(model);
                step(model, &mut shared, &mut states[i], &effort, &NoDrive, &opts).unwrap();
                let mut own = Data::new(model);
                step(model, &mut own, &mut fresh[i], &effort, &NoDrive, &opts).unwrap();
                let bits = |s: &State| s.q.iter().chain(&s.qd).map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&states[i]), bits(&fresh[i]), "{integrator:?}, model {i}, round {round}");
                assert_eq!(shared.qdd, own.qdd);
            }
        }
    }
}
