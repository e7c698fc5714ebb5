//! The noise generator: determinism, regenerate-and-remove, decimation, quantisation, saturation,
//! the per-run constants, the flat-slice API and the rig.

mod common;

use aaria_imu::{
    BodyMotion, ChannelSpec, Components, Imu, ImuOptions, ImuSpec, LinkBox, NoiseModel, Reading, Rig, thesis_mounts,
};
use common::{G, imu};
use glam::{DMat3, DVec3};

/// A smooth, non-trivial ideal signal (rate, specific force) at sample `i`.
fn ideal(i: usize) -> (DVec3, DVec3) {
    let t = i as f64 * 0.005;
    let rate = DVec3::new((1.3 * t).sin(), 0.5 * (0.7 * t).cos(), -0.2 + 0.1 * t.sin());
    let force = DVec3::new(2.0 * (0.9 * t).cos(), -1.0 + (2.1 * t).sin(), G + 0.5 * (0.3 * t).sin());
    (rate, force)
}

fn run(imu: &mut Imu, n: usize) -> Vec<Reading> {
    (0..n).map(ideal).map(|(r, f)| imu.sample(r, f)).collect()
}

/// Noise spec with every term large enough to see and no nonlinear term.
fn linear_spec() -> ImuSpec {
    let mut spec = ImuSpec::adis16485();
    for c in [&mut spec.gyro, &mut spec.accel] {
        c.bias_drift_rate = 1e-4;
        c.range = f64::INFINITY;
        c.resolution = 0.0;
    }
    spec
}

fn bits(readings: &[Reading]) -> Vec<u64> {
    readings.iter().flat_map(|r| r.gyro.to_array().into_iter().chain(r.accel.to_array())).map(f64::to_bits).collect()
}

#[test]
fn same_seed_same_bits() {
    let spec = ImuSpec::adis16485();
    let a = run(&mut imu(&spec, 200.0, 77, 3, Components::ALL), 50_000);
    let mut second = imu(&spec, 200.0, 77, 3, Components::ALL);
    let b = run(&mut second, 50_000);
    assert_eq!(bits(&a), bits(&b));
    second.reset();
    assert_eq!(bits(&run(&mut second, 50_000)), bits(&a), "reset must replay the run");
    for (seed, sensor) in [(78, 3), (77, 4)] {
        let other = run(&mut imu(&spec, 200.0, seed, sensor, Components::ALL), 10);
        assert_ne!(bits(&other), bits(&a[..10]), "seed {seed} sensor {sensor}");
    }
}

#[test]
fn a_resumed_sensor_continues_bit_for_bit() {
    let spec = ImuSpec::adis16485();
    let model = NoiseModel::new(&spec).unwrap();
    let options = ImuOptions { rate_hz: 200.0, decimation: 3, seed: 5, sensor: 2, components: Components::ALL };
    let mut original = Imu::new(&model, &options).unwrap();
    for i in 0..20_000 {
        let (r, f) = ideal(i);
        original.push(r, f);
    }
    let mut resumed = Imu::new(&model, &options).unwrap();
    resumed.resume(&original.progress()).unwrap();
    assert!(original.progress().window > 0, "the test must cover a partial window");
    for i in 20_000..30_000 {
        let (r, f) = ideal(i);
        assert_eq!(original.push(r, f), resumed.push(r, f), "sample {i}");
    }
    let mut bad = original.progress();
    bad.window = 3;
    assert!(resumed.resume(&bad).is_err(), "a window as long as the decimation is refused");
}

/// Dropping one term changes the output by exactly that term's contribution: the output with
/// everything minus the output without the term equals the term alone (from a zero-noise
/// baseline), to rounding.
#[test]
fn dropping_a_component_changes_only_it() {
    let spec = linear_spec();
    let n = 20_000;
    let all = run(&mut imu(&spec, 200.0, 5, 1, Components::ALL), n);
    let clean = run(&mut imu(&spec, 200.0, 5, 1, Components::NONE), n);
    let terms = [
        "white_noise",
        "bias_instability",
        "rate_random_walk",
        "turn_on_bias",
        "bias_drift",
        "scale_factor",
        "cross_axis",
        "g_sensitivity",
    ];
    for name in terms {
        let (only, without) = (with(Components::NONE, name, true), with(Components::ALL, name, false));
        let alone = run(&mut imu(&spec, 200.0, 5, 1, only), n);
        let rest = run(&mut imu(&spec, 200.0, 5, 1, without), n);
        let mut largest = 0.0f64;
        for i in 0..n {
            for (a, r, o, c) in [
                (all[i].gyro, rest[i].gyro, alone[i].gyro, clean[i].gyro),
                (all[i].accel, rest[i].accel, alone[i].accel, clean[i].accel),
            ] {
                let contribution = o - c;
                largest = largest.max(contribution.abs().max_element());
                let tol = 1e-13 * (1.0 + a.abs().max_element());
                assert!(((a - r) - contribution).abs().max_element() <= tol, "{name} sample {i}");
            }
        }
        assert!(largest > 1e-8, "{name}: its contribution must be visible (largest {largest:e})");
    }
}

/// `c` with the term `name` set to `on`.
fn with(mut c: Components, name: &str, on: bool) -> Components {
    let field = match name {
        "white_noise" => &mut c.white_noise,
        "bias_instability" => &mut c.bias_instability,
        "rate_random_walk" => &mut c.rate_random_walk,
        "turn_on_bias" => &mut c.turn_on_bias,
        "bias_drift" => &mut c.bias_drift,
        "scale_factor" => &mut c.scale_factor,
        "cross_axis" => &mut c.cross_axis,
        "g_sensitivity" => &mut c.g_sensitivity,
        _ => panic!("unknown term {name}"),
    };
    *field = on;
    c
}

#[test]
fn quantisation_and_saturation_are_exact_post_steps() {
    let mut spec = ImuSpec::bmi088();
    spec.accel.range = 10.0; // the test signal reaches 10.3 m/s² on z
    let n = 20_000;
    let all = run(&mut imu(&spec, 200.0, 8, 0, Components::ALL), n);
    let raw =
        run(&mut imu(&spec, 200.0, 8, 0, Components { quantisation: false, saturation: false, ..Components::ALL }), n);
    let (mut clamped, mut moved) = (0, 0);
    for (a, r) in all.iter().zip(&raw) {
        for (y, x, c) in [(a.gyro, r.gyro, &spec.gyro), (a.accel, r.accel, &spec.accel)] {
            for k in 0..3 {
                let expected =
                    ((x[k] * (1.0 / c.resolution)).round_ties_even() * c.resolution).clamp(-c.range, c.range);
                assert_eq!(y[k], expected);
                assert!(y[k].abs() <= c.range);
                clamped += usize::from(y[k].abs() == c.range);
                moved += usize::from(y[k] != x[k]);
            }
        }
    }
    assert!(clamped > 0 && moved > n, "saturation ({clamped}) and quantisation ({moved}) must act");
}

#[test]
fn ideal_preset_is_the_rigid_body_formula_exactly() {
    let model = NoiseModel::new(&ImuSpec::preset("ideal").unwrap()).unwrap();
    let mut imu = Imu::new(&model, &ImuOptions::default()).unwrap();
    for i in 0..1000 {
        let (r, f) = ideal(i);
        let out = imu.push(r, f).unwrap();
        assert_eq!((out.gyro, out.accel), (r, f));
    }
}

#[test]
fn decimation_averages_physics_samples() {
    let model = NoiseModel::new(&ImuSpec::ideal()).unwrap();
    let mut imu = Imu::new(&model, &ImuOptions { rate_hz: 100.0, decimation: 4, ..ImuOptions::default() }).unwrap();
    let mut outputs = Vec::new();
    for i in 0..40 {
        let (r, f) = ideal(i);
        if let Some(o) = imu.push(r, f) {
            assert_eq!(i % 4, 3, "a reading completes every fourth sample");
            outputs.push(o);
        }
    }
    assert_eq!(outputs.len(), 10);
    for (j, o) in outputs.iter().enumerate() {
        let (mut r, mut f) = (DVec3::ZERO, DVec3::ZERO);
        for i in 4 * j..4 * j + 4 {
            r += ideal(i).0;
            f += ideal(i).1;
        }
        assert!((o.gyro - r / 4.0).length() < 1e-15 && (o.accel - f / 4.0).length() < 1e-14, "window {j}");
    }
    // White noise is scaled to the output step, not the physics step.
    let n = ImuSpec::adis16485().gyro.noise_density;
    let spec = ImuSpec { gyro: ChannelSpec { noise_density: n, ..ChannelSpec::IDEAL }, ..ImuSpec::ideal() };
    let model = NoiseModel::new(&spec).unwrap();
    let mut imu = Imu::new(&model, &ImuOptions { rate_hz: 100.0, decimation: 5, ..ImuOptions::default() }).unwrap();
    let x: Vec<f64> = (0..500_000).filter_map(|_| imu.push(DVec3::ZERO, DVec3::ZERO)).map(|r| r.gyro.x).collect();
    let std = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    assert!((std / (n * 100f64.sqrt()) - 1.0).abs() < 0.02, "std {std}");
}

#[test]
fn per_run_constants_have_the_specified_spread() {
    let spec = ImuSpec::adis16485();
    let model = NoiseModel::new(&spec).unwrap();
    let sensors = 3000;
    let (mut b, mut s, mut m) = (0.0, 0.0, 0.0);
    for sensor in 0..sensors {
        let c = Imu::new(&model, &ImuOptions { seed: 4, sensor, ..ImuOptions::default() }).unwrap().constants();
        b += c.gyro.turn_on_bias.length_squared() / 3.0;
        s += c.accel.scale_factor.length_squared() / 3.0;
        let off = c.gyro.cross_axis;
        assert_eq!((off.x_axis.x, off.y_axis.y, off.z_axis.z), (0.0, 0.0, 0.0));
        m += off.to_cols_array().iter().map(|v| v * v).sum::<f64>() / 6.0;
    }
    let rms = |sum: f64| (sum / sensors as f64).sqrt();
    for (name, got, want) in [
        ("gyro turn-on bias", rms(b), spec.gyro.turn_on_bias_sigma),
        ("accel scale factor", rms(s), spec.accel.scale_factor_sigma),
        ("gyro cross-axis", rms(m), spec.gyro.cross_axis_sigma),
    ] {
        assert!((got / want - 1.0).abs() < 0.03, "{name}: rms {got:e} vs σ {want:e}");
    }
}

#[test]
fn flat_measure_matches_push_and_keeps_partial_windows() {
    let model = NoiseModel::new(&ImuSpec::adis16485()).unwrap();
    let options = ImuOptions { rate_hz: 50.0, decimation: 3, seed: 12, ..ImuOptions::default() };
    let (mut a, mut b) = (Imu::new(&model, &options).unwrap(), Imu::new(&model, &options).unwrap());
    let expected: Vec<Reading> = (0..100).filter_map(|i| a.push(ideal(i).0, ideal(i).1)).collect();
    let flat = |range: std::ops::Range<usize>, pick: fn((DVec3, DVec3)) -> DVec3| -> Vec<f64> {
        range.flat_map(|i| pick(ideal(i)).to_array()).collect()
    };
    let (mut gyro, mut accel) = (vec![0.0; 3 * 40], vec![0.0; 3 * 40]);
    // 100 samples in two uneven calls: 41 (13 readings, 2 left over) then 59 (20 more).
    let first = b.measure(&flat(0..41, |p| p.0), &flat(0..41, |p| p.1), &mut gyro, &mut accel).unwrap();
    assert_eq!(first, 13);
    assert_eq!(b.outputs_for(59), 20);
    let (mut g2, mut a2) = (vec![0.0; 60], vec![0.0; 60]);
    assert_eq!(b.measure(&flat(41..100, |p| p.0), &flat(41..100, |p| p.1), &mut g2, &mut a2).unwrap(), 20);
    gyro.truncate(3 * first);
    accel.truncate(3 * first);
    gyro.extend(g2);
    accel.extend(a2);
    assert_eq!(expected.len(), 33);
    for (j, r) in expected.iter().enumerate() {
        assert_eq!(r.gyro.to_array(), gyro[3 * j..3 * j + 3]);
        assert_eq!(r.accel.to_array(), accel[3 * j..3 * j + 3]);
    }
    let err = b.measure(&[0.0; 9], &[0.0; 9], &mut [0.0; 2], &mut [0.0; 9]).unwrap_err();
    assert_eq!(err.field(), "gyro_out", "{err}");
    assert_eq!(b.measure(&[0.0; 9], &[0.0; 6], &mut [], &mut []).unwrap_err().field(), "specific_force");
}

#[test]
fn rig_gives_each_sensor_its_own_streams() {
    let spec = ImuSpec::adis16485();
    let model = NoiseModel::new(&spec).unwrap();
    let mounts = thesis_mounts(0, &LinkBox::along_x(0.5, 0.04, 0.04), spec.mount_misalignment_sigma, 1).unwrap();
    let options = ImuOptions { rate_hz: 100.0, decimation: 2, seed: 3, sensor: 10, ..ImuOptions::default() };
    let mut rig = Rig::new(&model, mounts.clone(), &options).unwrap();
    let mut lone = Imu::new(&model, &ImuOptions { sensor: 12, ..options }).unwrap();
    let body = [BodyMotion::at_rest(DMat3::from_rotation_x(0.2), DVec3::ZERO)];
    let mut out = vec![Reading::default(); rig.len()];
    let gravity = DVec3::new(0.0, 0.0, -G);
    for step in 0..10 {
        let produced = rig.push(&body, gravity, &mut out).unwrap();
        let (r, f) = aaria_imu::ideal_reading(&body[0], &mounts[2], gravity);
        let single = lone.push(r, f);
        assert_eq!(produced, step % 2 == 1);
        if let Some(s) = single {
            assert_eq!(s, out[2], "rig sensor 2 is the lone sensor with index 10 + 2");
            assert_ne!(out[0], out[1]);
        }
    }
    let too_few: [BodyMotion; 0] = [];
    assert_eq!(rig.push(&too_few, gravity, &mut out).unwrap_err().field(), "bodies");
}
