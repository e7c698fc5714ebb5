//! Measurements from exact signals: encoder noise and quantisation, velocities and accelerations
//! differentiated from the measured angle, effort noise, and the IMU preset's noise.
//!
//! Everything here is a function of the exact record, the sensing settings and the episode's
//! noise seed, so a stored dataset's noise can be regenerated (bit for bit) or changed without
//! simulating again. Noise streams: copy `c` draws its joint noise from stream `1000 + c` of the
//! noise seed; IMU slot `s` of copy `c` is sensor `c · slots + s` of the IMU noise streams.

use super::config::{Derivatives, SensingConfig};
use super::layout::ChannelLayout;
use aaria_dynamics::glam::DVec3;
use aaria_robot::SensorSetup;
use aaria_robot::SpecError;
use aaria_robot::Stream;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;

/// The noise seed of episode `seed` when it has no IMUs (63 bits, as the IMUs' own).
pub(crate) fn noise_seed(seed: u64) -> u64 {
    let mut noise = Stream::Noise.rng(seed);
    let _mount_seed = noise.next_u64();
    noise.next_u64() >> 1
}

fn joint_rng(noise_seed: u64, copy: usize) -> Pcg64 {
    let state = u128::from(noise_seed).wrapping_mul(0x2360_ED05_1FC6_5DA4_4385_DF64_9FCC_F645) ^ 0xDA3E_39CB_94B9_5BDB;
    Pcg64::new(state, 1000 + copy as u128)
}

/// What one episode's measurement needs besides its exact record.
#[derive(Clone, Copy, Debug)]
pub(crate) struct EpisodeNoise<'a> {
    /// The episode's noise seed.
    pub noise_seed: u64,
    /// Degrees of freedom of its robot (joint slots past it are left at zero).
    pub dof: usize,
    /// Per IMU slot, 1 where a sensor is.
    pub imu_mask: &'a [i64],
}

/// Writes the measured record of one episode (`samples × channels`) from its exact record.
pub(crate) fn measure(
    sensing: &SensingConfig,
    layout: &ChannelLayout,
    imu: Option<&SensorSetup>,
    rate_hz: f64,
    episode: EpisodeNoise<'_>,
    clean: &[f32],
    out: &mut [f32],
) -> Result<(), SpecError> {
    out.copy_from_slice(clean);
    let width = layout.channels.len();
    let samples = clean.len() / width.max(1);
    let mut angle = vec![0.0; samples];
    for c in 0..layout.copies.len() {
        if !sensing.joints_exact() {
            let mut rng = joint_rng(episode.noise_seed, c);
            for k in 0..episode.dof {
                measure_joint(sensing, layout, (c, k), 1.0 / rate_hz, &mut rng, &mut angle, out);
            }
        }
        if let (Some(setup), true) = (imu, sensing.imu_noise) {
            for (s, _) in episode.imu_mask.iter().enumerate().filter(|(_, m)| **m != 0) {
                let mut sensor = setup.imu(rate_hz, episode.noise_seed, (c * layout.imu_slots + s) as u32)?;
                let at = layout.imu_channel(c, s);
                for row in out.chunks_exact_mut(width) {
                    let v = |i: usize| f64::from(row[at + i]);
                    let reading = sensor.sample(DVec3::new(v(0), v(1), v(2)), DVec3::new(v(3), v(4), v(5)));
                    let values = reading.gyro.to_array().into_iter().chain(reading.accel.to_array());
                    for (o, x) in row[at..at + 6].iter_mut().zip(values) {
                        *o = x as f32;
                    }
                }
            }
        }
    }
    Ok(())
}

/// Encoder, derivatives and effort noise of joint `k` of copy `c`, in place.
fn measure_joint(
    sensing: &SensingConfig,
    layout: &ChannelLayout,
    (c, k): (usize, usize),
    dt: f64,
    rng: &mut Pcg64,
    angle: &mut [f64],
    out: &mut [f32],
) {
    let width = layout.channels.len();
    let [tau, q, qd, qdd] = std::array::from_fn(|i| layout.joint_channel(c, i, k));
    for (a, row) in angle.iter_mut().zip(out.chunks_exact_mut(width)) {
        let noise: f64 = StandardNormal.sample(rng);
        let mut x = f64::from(row[q]) + sensing.encoder_noise * noise;
        if sensing.encoder_resolution > 0.0 {
            x = (x / sensing.encoder_resolution).round() * sensing.encoder_resolution;
        }
        *a = x;
        row[q] = x as f32;
        let noise: f64 = StandardNormal.sample(rng);
        row[tau] = (f64::from(row[tau]) + sensing.effort_noise * noise) as f32;
    }
    let n = angle.len();
    if sensing.derivatives == Derivatives::Differentiated && n >= 3 {
        for (i, row) in out.chunks_exact_mut(width).enumerate() {
            // Central differences; the first and last samples take their neighbour's window.
            let (lo, hi) = (i.saturating_sub(1).min(n - 3), (i + 1).max(2).min(n - 1));
            let mid = (lo + hi) / 2;
            let velocity = (angle[hi] - angle[lo]) / ((hi - lo) as f64 * dt);
            let acceleration = (angle[hi] - 2.0 * angle[mid] + angle[lo]) / (dt * dt);
            row[qd] = velocity as f32;
            row[qdd] = acceleration as f32;
        }
    }
}
