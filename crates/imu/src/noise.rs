//! A sensor's noise draws — its drawn constants, its banks' values, its two running streams and
//! its output count — and [`Sensors`], many sensors of one plan kept together without a
//! decimation window each.
//!
//! [`crate::Imu`] and [`Sensors`] both run on [`SensorNoise`]: a sensor of `Sensors` gives the
//! readings of an `Imu` of the same plan, seed, stream index and components at `decimation` 1,
//! bit for bit.

use crate::channel::{ChannelConstants, ChannelNoise, ChannelSetup};
use crate::components::Components;
use crate::error::ImuError;
use crate::plan::NoisePlan;
use crate::slow::Knots;
use crate::stream::{Channel, running_rng};
use glam::DVec3;
use rand_pcg::Pcg64;
use std::sync::Arc;

/// One sensor's output sample, in the sensor frame.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Reading {
    /// Gyro [rad/s].
    pub gyro: DVec3,
    /// Accelerometer (specific force) [m/s²].
    pub accel: DVec3,
}

/// Drawn per-run constants of a sensor (regenerable from the seed; for labels and inspection).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorConstants {
    /// Gyro constants [rad/s].
    pub gyro: ChannelConstants,
    /// Accelerometer constants [m/s²].
    pub accel: ChannelConstants,
}

/// Which sensor's draws: the run's seed, the sensor's stream index and the terms that are on.
#[derive(Clone, Copy, Debug)]
pub(crate) struct DrawKey {
    pub(crate) seed: u64,
    pub(crate) sensor: u32,
    pub(crate) on: Components,
}

/// How channel `channel` of the sensor `key` under `plan` is built.
fn channel_setup(plan: &NoisePlan, key: DrawKey, channel: Channel) -> ChannelSetup<'_> {
    let s = &plan.model().spec;
    let (spec, plan_of) = match channel {
        Channel::Gyro => (&s.gyro, &plan.gyro),
        _ => (&s.accel, &plan.accel),
    };
    ChannelSetup { spec, plan: plan_of, channel, seed: key.seed, sensor: key.sensor as u64, on: key.on }
}

/// The drawn per-run constants of the sensor `key` under `plan`.
pub(crate) fn constants(plan: &NoisePlan, key: DrawKey) -> SensorConstants {
    let channel = |c| ChannelConstants::draw(&channel_setup(plan, key, c));
    SensorConstants { gyro: channel(Channel::Gyro), accel: channel(Channel::Accel) }
}

/// Knot-stepped processes a sensor of `plan` keeps (the gyro's, then the accelerometer's).
pub(crate) fn knots_per_sensor(plan: &NoisePlan) -> usize {
    plan.gyro.processes() + plan.accel.processes()
}

/// One sensor's noise state between output samples (its knots are kept by the caller).
#[derive(Clone, Debug)]
pub(crate) struct SensorNoise {
    gyro: ChannelNoise,
    accel: ChannelNoise,
    /// The running terms' streams of the gyro and the accelerometer (see `crate::stream`).
    rngs: [Pcg64; 2],
    /// Output samples made since t = 0.
    k: u64,
}

impl SensorNoise {
    /// The sensor `key` of `plan` at t = 0, its processes started into `knots`
    /// ([`knots_per_sensor`] long): a pure function of its arguments.
    pub(crate) fn start(plan: &NoisePlan, key: DrawKey, knots: &mut [Knots]) -> Self {
        let mut rngs = [Channel::Gyro, Channel::Accel].map(|c| running_rng(key.seed, key.sensor as u64, c));
        let (gyro_knots, accel_knots) = knots.split_at_mut(plan.gyro.processes());
        let gyro = ChannelNoise::new(&channel_setup(plan, key, Channel::Gyro), &mut rngs[0], gyro_knots);
        let accel = ChannelNoise::new(&channel_setup(plan, key, Channel::Accel), &mut rngs[1], accel_knots);
        SensorNoise { gyro, accel, rngs, k: 0 }
    }

    /// Output samples made since t = 0.
    pub(crate) fn readings(&self) -> u64 {
        self.k
    }

    /// The next output sample (time k·Δt) for the averaged ideal rate (rad/s) and specific force
    /// (m/s²), sensor frame; `plan`, `on` and `knots` are the ones it was started with.
    #[inline]
    pub(crate) fn sample(
        &mut self,
        plan: &NoisePlan,
        on: &Components,
        knots: &mut [Knots],
        rate: DVec3,
        force: DVec3,
    ) -> Reading {
        let k = self.k;
        self.k += 1;
        let (gyro_knots, accel_knots) = knots.split_at_mut(plan.gyro.processes());
        let (dt, [gyro_rng, accel_rng]) = (plan.dt(), &mut self.rngs);
        let gyro = self.gyro.apply(rate, force, k, dt, &plan.gyro, on, gyro_rng, gyro_knots);
        let accel = self.accel.apply(force, force, k, dt, &plan.accel, on, accel_rng, accel_knots);
        Reading { gyro, accel }
    }
}

/// Many sensors of one [`NoisePlan`], seed and set of error terms: sensor `i` draws stream index
/// `i` of the seed, and each [`Sensors::sample`] is one output sample of an already averaged
/// ideal input (no decimation window). Per sensor it keeps only its draws (304 bytes) and 28
/// bytes per knot-stepped process, every sensor's knots in one allocation: what an environment's
/// IMU suite holds. Sensor `i` reads bit for bit as an [`crate::Imu`] of the same plan, seed,
/// `sensor = i` and components at `decimation` 1.
#[derive(Clone, Debug)]
pub struct Sensors {
    plan: Arc<NoisePlan>,
    seed: u64,
    components: Components,
    noise: Box<[SensorNoise]>,
    /// Sensor `i`'s knots at `i·per_sensor..(i+1)·per_sensor`.
    knots: Box<[Knots]>,
}

impl Sensors {
    /// `count` sensors of `plan` with the terms `components`, their noise from `seed`.
    pub fn new(plan: Arc<NoisePlan>, seed: u64, components: Components, count: usize) -> Result<Self, ImuError> {
        if count > u32::MAX as usize {
            return Err(ImuError::invalid("count", format!("must be at most {}, got {count}", u32::MAX)));
        }
        let per_sensor = knots_per_sensor(&plan);
        let mut knots = vec![Knots::default(); count * per_sensor].into_boxed_slice();
        let noise = (0..count)
            .map(|i| {
                let key = DrawKey { seed, sensor: i as u32, on: components };
                SensorNoise::start(&plan, key, &mut knots[i * per_sensor..(i + 1) * per_sensor])
            })
            .collect();
        Ok(Sensors { plan, seed, components, noise, knots })
    }

    /// Number of sensors.
    pub fn len(&self) -> usize {
        self.noise.len()
    }

    /// True if there is no sensor.
    pub fn is_empty(&self) -> bool {
        self.noise.is_empty()
    }

    /// The shared plan.
    pub fn plan(&self) -> &Arc<NoisePlan> {
        &self.plan
    }

    /// Master noise seed: sensor `i` draws stream index `i` of it.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The error terms applied.
    pub fn components(&self) -> Components {
        self.components
    }

    fn key(&self, i: usize) -> DrawKey {
        DrawKey { seed: self.seed, sensor: i as u32, on: self.components }
    }

    /// The plan, the components, sensor `i`'s noise state and its knots.
    fn parts(&mut self, i: usize) -> (&NoisePlan, &Components, &mut SensorNoise, &mut [Knots]) {
        let per_sensor = knots_per_sensor(&self.plan);
        let Self { plan, components, noise, knots, .. } = self;
        (plan, components, &mut noise[i], &mut knots[i * per_sensor..(i + 1) * per_sensor])
    }

    /// Sensor `i`'s next reading (`i < len`; panics otherwise) for the averaged ideal rate
    /// (rad/s) and specific force (m/s²) in its frame.
    #[inline]
    pub fn sample(&mut self, i: usize, rate: DVec3, specific_force: DVec3) -> Reading {
        let (plan, on, noise, knots) = self.parts(i);
        noise.sample(plan, on, knots, rate, specific_force)
    }

    /// Readings sensor `i` made since t = 0.
    pub fn readings(&self, i: usize) -> u64 {
        self.noise[i].readings()
    }

    /// The drawn per-run constants of sensor `i`.
    pub fn constants(&self, i: usize) -> SensorConstants {
        constants(&self.plan, self.key(i))
    }

    /// Every sensor back to t = 0 with the same draws.
    pub fn reset(&mut self) {
        for i in 0..self.len() {
            self.resume(i, 0);
        }
    }

    /// Sensor `i` from t = 0 through `readings` readings (one noise step each; the processes'
    /// state does not depend on the inputs): it then continues bit for bit like a sensor that
    /// made them.
    pub fn resume(&mut self, i: usize, readings: u64) {
        let key = self.key(i);
        let (plan, on, noise, knots) = self.parts(i);
        *noise = SensorNoise::start(plan, key, knots);
        for _ in 0..readings {
            noise.sample(plan, on, knots, DVec3::ZERO, DVec3::ZERO);
        }
    }
}
