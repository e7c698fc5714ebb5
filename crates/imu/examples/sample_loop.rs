//! A fixed run of IMU samples, for instruction counts (`valgrind --tool=callgrind
//! target/release/examples/sample_loop adis16485|bmi088`): 200 000 output samples with every
//! term on, the readings' sum printed so the work cannot be skipped.
use aaria_imu::{Imu, ImuOptions, ImuSpec, NoiseModel};
use glam::DVec3;

fn main() {
    let name = std::env::args().nth(1).unwrap_or_else(|| "adis16485".into());
    let rate_hz = if name == "bmi088" { 1000.0 } else { 200.0 };
    let model = NoiseModel::new(&ImuSpec::preset(&name).expect("a preset name")).unwrap();
    let mut imu = Imu::new(&model, &ImuOptions { rate_hz, seed: 1, ..ImuOptions::default() }).unwrap();
    let (rate, force) = (DVec3::new(0.1, -0.2, 0.3), DVec3::new(0.2, 0.1, 9.81));
    let mut sum = DVec3::ZERO;
    for _ in 0..200_000 {
        let r = imu.sample(rate, force);
        sum += r.gyro + r.accel;
    }
    println!("{name}: {sum}");
}
