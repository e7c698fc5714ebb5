//! One simulated IMU: decimates ideal physics-rate samples to the output rate and adds its errors.

use crate::components::Components;
use crate::error::{ImuError, check_len};
use crate::model::NoiseModel;
use crate::noise::{DrawKey, Reading, SensorConstants, SensorNoise, constants, knots_per_sensor};
use crate::plan::NoisePlan;
use crate::slow::Knots;
use crate::spec::ImuSpec;
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// How a sensor is sampled and which noise it draws.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImuOptions {
    /// Output rate (Hz); the output step is Δt = 1/rate_hz.
    pub rate_hz: f64,
    /// Physics samples averaged into one output sample (≥ 1): the physics rate is
    /// `rate_hz · decimation`.
    pub decimation: usize,
    /// Master noise seed of the run.
    pub seed: u64,
    /// Sensor index: selects this sensor's streams under `seed`.
    pub sensor: u32,
    /// Terms to apply.
    pub components: Components,
}

impl Default for ImuOptions {
    fn default() -> Self {
        ImuOptions { rate_hz: 200.0, decimation: 1, seed: 0, sensor: 0, components: Components::ALL }
    }
}

impl ImuOptions {
    /// Checks `rate_hz` (finite, > 0) and `decimation` (≥ 1).
    pub fn validate(&self) -> Result<(), ImuError> {
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0) {
            return Err(ImuError::invalid("rate_hz", format!("must be finite and > 0, got {}", self.rate_hz)));
        }
        if self.decimation == 0 {
            return Err(ImuError::invalid("decimation", "must be >= 1"));
        }
        Ok(())
    }
}

/// How far a sensor is into its run: what [`Imu::resume`] needs to continue it exactly.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Progress {
    /// Readings made since t = 0.
    pub readings: u64,
    /// Physics samples in the partial decimation window (below `decimation`).
    pub window: usize,
    /// Sum of the window's ideal rates, rad/s.
    pub sum_rate: DVec3,
    /// Sum of the window's ideal specific forces, m/s².
    pub sum_force: DVec3,
}

impl From<&ImuOptions> for DrawKey {
    fn from(o: &ImuOptions) -> Self {
        DrawKey { seed: o.seed, sensor: o.sensor, on: o.components }
    }
}

/// A simulated 6-axis IMU.
///
/// Feed it ideal samples at the physics rate with [`Imu::push`]; every `decimation` samples it
/// averages them (as an IMU's decimation filter does) and emits a reading at output time
/// t_k = k·Δt, k = 0, 1, …. The error model, applied in this order to each output sample:
///
/// 1. y = (I + S + M)·x (scale factor, cross-axis);
/// 2. gyro only: + g_sensitivity·f, f the averaged ideal specific force in the sensor frame;
/// 3. + (turn-on bias + drift·t_k + bias instability) + (rate random walk + white noise σ = N/√Δt);
/// 4. quantise, y ← round_half_even(y·(1/LSB))·LSB, then clamp to ±range.
///
/// Nothing is allocated per sample. A sensor keeps its options, the shared plan's handle, two
/// running streams, its drawn constants as `f32` and 28 bytes per knot-stepped process (~0.8 KiB
/// for the ADIS16485 preset at 100 Hz); [`crate::Sensors`] keeps many sensors of one plan in
/// less.
#[derive(Clone, Debug)]
pub struct Imu {
    options: ImuOptions,
    noise: SensorNoise,
    /// The gyro's processes' knots, then the accelerometer's.
    knots: Box<[Knots]>,
    /// The realised model at this sensor's rate, which the channels were drawn from (shared).
    plan: Arc<NoisePlan>,
    sum_rate: DVec3,
    sum_force: DVec3,
    count: usize,
}

impl Imu {
    /// A sensor of the realised `model`, sampled and seeded by `options`.
    pub fn new(model: &NoiseModel, options: &ImuOptions) -> Result<Self, ImuError> {
        Imu::shared(Arc::new(model.clone()), options)
    }

    /// A sensor of `model`, shared with other sensors, sampled and seeded by `options` (it
    /// makes the model's plan at `options.rate_hz`; [`Imu::planned`] shares one).
    pub fn shared(model: Arc<NoiseModel>, options: &ImuOptions) -> Result<Self, ImuError> {
        options.validate()?;
        Imu::planned(NoisePlan::new(model, options.rate_hz)?, options)
    }

    /// A sensor of the model and rate of `plan` (shared with other sensors: a rig, an
    /// environment batch), seeded by `options`, whose `rate_hz` must be the plan's. The sensor
    /// keeps only the plan's handle besides its noise draws: its start is rebuilt from the two on
    /// [`Imu::reset`], not stored.
    pub fn planned(plan: Arc<NoisePlan>, options: &ImuOptions) -> Result<Self, ImuError> {
        options.validate()?;
        if options.rate_hz != plan.rate_hz() {
            let reason = format!("must be the noise plan's rate {} Hz, got {}", plan.rate_hz(), options.rate_hz);
            return Err(ImuError::invalid("rate_hz", reason));
        }
        let mut knots = vec![Knots::default(); knots_per_sensor(&plan)].into_boxed_slice();
        let noise = SensorNoise::start(&plan, DrawKey::from(options), &mut knots);
        Ok(Imu { options: *options, noise, knots, plan, sum_rate: DVec3::ZERO, sum_force: DVec3::ZERO, count: 0 })
    }

    /// Validates `spec`, realises it and builds the sensor (see [`NoiseModel::new`]).
    pub fn from_spec(spec: &ImuSpec, options: &ImuOptions) -> Result<Self, ImuError> {
        Imu::new(&NoiseModel::new(spec)?, options)
    }

    /// The options this sensor was built with.
    pub fn options(&self) -> &ImuOptions {
        &self.options
    }

    /// Output step Δt (s).
    pub fn dt(&self) -> f64 {
        self.plan.dt()
    }

    /// Number of output samples produced so far.
    pub fn output_count(&self) -> u64 {
        self.noise.readings()
    }

    /// The drawn per-run constants (turn-on biases, scale factors, cross-axis matrices).
    pub fn constants(&self) -> SensorConstants {
        constants(&self.plan, DrawKey::from(&self.options))
    }

    /// How far the sensor is into its run (see [`Imu::resume`]).
    pub fn progress(&self) -> Progress {
        Progress {
            readings: self.noise.readings(),
            window: self.count,
            sum_rate: self.sum_rate,
            sum_force: self.sum_force,
        }
    }

    /// Puts the sensor where `progress` says, from t = 0 with the same draws: the noise processes
    /// are stepped through `progress.readings` readings (their state does not depend on the
    /// inputs), and the partial decimation window is set. A sensor that made the same readings
    /// then continues bit for bit like this one. Costs one noise step per reading.
    pub fn resume(&mut self, progress: &Progress) -> Result<(), ImuError> {
        if progress.window >= self.options.decimation {
            let reason = format!("must be below the decimation {}", self.options.decimation);
            return Err(ImuError::invalid("progress.window", reason));
        }
        self.reset();
        for _ in 0..progress.readings {
            self.sample(DVec3::ZERO, DVec3::ZERO);
        }
        (self.count, self.sum_rate, self.sum_force) = (progress.window, progress.sum_rate, progress.sum_force);
        Ok(())
    }

    /// Back to t = 0 with the same draws: the next readings repeat the first ones bit for bit.
    pub fn reset(&mut self) {
        self.noise = SensorNoise::start(&self.plan, DrawKey::from(&self.options), &mut self.knots);
        (self.sum_rate, self.sum_force, self.count) = (DVec3::ZERO, DVec3::ZERO, 0);
    }

    /// Adds one physics-rate ideal sample (rate [rad/s], specific force [m/s²], sensor frame);
    /// returns a reading when it completes a decimation window.
    #[inline]
    pub fn push(&mut self, rate: DVec3, specific_force: DVec3) -> Option<Reading> {
        if self.count == 0 {
            (self.sum_rate, self.sum_force) = (rate, specific_force);
        } else {
            self.sum_rate += rate;
            self.sum_force += specific_force;
        }
        self.count += 1;
        if self.count < self.options.decimation {
            return None;
        }
        let n = self.count as f64;
        self.count = 0;
        Some(self.sample(self.sum_rate / n, self.sum_force / n))
    }

    /// One output sample from an already averaged ideal input (skips the decimation window).
    #[inline]
    pub fn sample(&mut self, rate: DVec3, specific_force: DVec3) -> Reading {
        self.noise.sample(&self.plan, &self.options.components, &mut self.knots, rate, specific_force)
    }

    /// Number of readings that `physics_samples` more pushes would produce.
    pub fn outputs_for(&self, physics_samples: usize) -> usize {
        (self.count + physics_samples) / self.options.decimation
    }

    /// Streams flat row-major `(T, 3)` physics-rate inputs through [`Imu::push`], writing the
    /// readings row by row into `gyro_out` / `accel_out` (each at least `3·outputs_for(T)` long);
    /// returns the number of readings written. A partial window is kept for the next call.
    pub fn measure(
        &mut self,
        rate: &[f64],
        specific_force: &[f64],
        gyro_out: &mut [f64],
        accel_out: &mut [f64],
    ) -> Result<usize, ImuError> {
        if rate.len() % 3 != 0 {
            return Err(ImuError::SizeMismatch { what: "rate", expected: rate.len() / 3 * 3, got: rate.len() });
        }
        check_len("specific_force", specific_force.len(), rate.len())?;
        let outputs = self.outputs_for(rate.len() / 3);
        for (what, out) in [("gyro_out", &*gyro_out), ("accel_out", &*accel_out)] {
            if out.len() < 3 * outputs {
                return Err(ImuError::SizeMismatch { what, expected: 3 * outputs, got: out.len() });
            }
        }
        let mut row = 0;
        for (r, f) in rate.chunks_exact(3).zip(specific_force.chunks_exact(3)) {
            if let Some(reading) = self.push(DVec3::from_slice(r), DVec3::from_slice(f)) {
                reading.gyro.write_to_slice(&mut gyro_out[3 * row..3 * row + 3]);
                reading.accel.write_to_slice(&mut accel_out[3 * row..3 * row + 3]);
                row += 1;
            }
        }
        Ok(row)
    }
}
