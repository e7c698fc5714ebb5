//! `Sensors`, many sensors of one plan kept compactly: each reads bit for bit as the `Imu` of the
//! same plan, seed, stream index and components, resumes exactly, and resets to its first reading.

use aaria_imu::{Components, Imu, ImuOptions, ImuSpec, NoiseModel, NoisePlan, Reading, Sensors};
use glam::DVec3;
use std::sync::Arc;

/// A smooth ideal input (rate rad/s, specific force m/s²) of sensor `s` at sample `i`.
fn ideal(s: usize, i: usize) -> (DVec3, DVec3) {
    let t = i as f64 * 0.01 + s as f64;
    (DVec3::new(t.sin(), 0.3 * t.cos(), -0.1), DVec3::new(0.5 * t.cos(), 1.0, 9.81 + 0.2 * t.sin()))
}

fn bits(r: &Reading) -> [u64; 6] {
    let v = [r.gyro.x, r.gyro.y, r.gyro.z, r.accel.x, r.accel.y, r.accel.z];
    v.map(f64::to_bits)
}

fn plan(spec: &ImuSpec, rate_hz: f64) -> Arc<NoisePlan> {
    NoisePlan::new(Arc::new(NoiseModel::new(spec).unwrap()), rate_hz).unwrap()
}

#[test]
fn each_sensor_reads_as_its_imu() {
    let mut off = Components::ALL;
    off.white_noise = false;
    for (spec, rate, on) in [
        (ImuSpec::adis16485(), 100.0, Components::ALL),
        (ImuSpec::bmi088(), 1000.0, Components::ALL),
        (ImuSpec::adis16485(), 200.0, off),
    ] {
        let plan = plan(&spec, rate);
        let mut sensors = Sensors::new(Arc::clone(&plan), 41, on, 5).unwrap();
        assert_eq!((sensors.seed(), sensors.components(), sensors.len()), (41, on, 5));
        let options = |sensor| ImuOptions { rate_hz: rate, decimation: 1, seed: 41, sensor, components: on };
        let mut imus: Vec<Imu> = (0..5).map(|i| Imu::planned(Arc::clone(&plan), &options(i)).unwrap()).collect();
        for i in 0..3000 {
            // Interleaved, the sensors must not share any state.
            for (s, imu) in imus.iter_mut().enumerate().rev() {
                let (r, f) = ideal(s, i);
                assert_eq!(bits(&sensors.sample(s, r, f)), bits(&imu.sample(r, f)), "sensor {s} sample {i}");
            }
        }
        for (s, imu) in imus.iter().enumerate() {
            assert_eq!(sensors.readings(s), 3000);
            assert_eq!(sensors.constants(s), imu.constants());
        }
        assert_ne!(sensors.constants(0), sensors.constants(1), "each sensor has its own draws");
    }
}

#[test]
fn resume_and_reset_replay_the_run() {
    let plan = plan(&ImuSpec::adis16485(), 100.0);
    let mut sensors = Sensors::new(Arc::clone(&plan), 9, Components::ALL, 3).unwrap();
    let first: Vec<[u64; 6]> = (0..2000).map(|i| bits(&sensors.sample(1, ideal(1, i).0, ideal(1, i).1))).collect();
    let later: Vec<[u64; 6]> = (2000..2500).map(|i| bits(&sensors.sample(1, ideal(1, i).0, ideal(1, i).1))).collect();
    let mut other = Sensors::new(plan, 9, Components::ALL, 3).unwrap();
    other.resume(1, 2000);
    assert_eq!(other.readings(1), 2000);
    assert_eq!(other.readings(0), 0, "resuming one sensor leaves the others");
    for (k, want) in later.iter().enumerate() {
        let (r, f) = ideal(1, 2000 + k);
        assert_eq!(&bits(&other.sample(1, r, f)), want, "sample {}", 2000 + k);
    }
    sensors.reset();
    assert_eq!(sensors.readings(1), 0);
    for (i, want) in first.iter().enumerate().take(200) {
        assert_eq!(&bits(&sensors.sample(1, ideal(1, i).0, ideal(1, i).1)), want, "after reset, sample {i}");
    }
}

#[test]
fn no_sensors_is_empty() {
    let sensors = Sensors::new(plan(&ImuSpec::adis16485(), 100.0), 0, Components::ALL, 0).unwrap();
    assert!(sensors.is_empty());
    assert_eq!(sensors.len(), 0);
}
