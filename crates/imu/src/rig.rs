//! A set of sensors on the bodies of one robot: ideal readings at every mount and their noisy
//! readings, from the bodies' motions.

use crate::error::ImuError;
use crate::imu::{Imu, ImuOptions};
use crate::kinematics::{BodyMotion, IdealReading, ideal_reading};
use crate::model::NoiseModel;
use crate::mount::Mount;
use crate::noise::Reading;
use crate::plan::NoisePlan;
use glam::DVec3;
use std::sync::Arc;

/// Mounts plus one [`Imu`] per mount; sensor `i` uses stream index `options.sensor + i`.
#[derive(Clone, Debug)]
pub struct Rig {
    mounts: Vec<Mount>,
    imus: Vec<Imu>,
    bodies_needed: usize,
}

impl Rig {
    /// Sensors of `model` at `mounts`, all sampled as `options` says. Errors name `mounts[i]...`.
    pub fn new(model: &NoiseModel, mounts: Vec<Mount>, options: &ImuOptions) -> Result<Self, ImuError> {
        for (i, m) in mounts.iter().enumerate() {
            m.validate().map_err(|e| e.within(&format!("mounts[{i}]")))?;
        }
        options.validate()?;
        let plan = NoisePlan::new(Arc::new(model.clone()), options.rate_hz)?;
        let imus = (0..mounts.len())
            .map(|i| {
                let sensor = options
                    .sensor
                    .checked_add(i as u32)
                    .ok_or_else(|| ImuError::invalid("sensor", "index overflow"))?;
                Imu::planned(Arc::clone(&plan), &ImuOptions { sensor, ..*options })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let bodies_needed = mounts.iter().map(|m| m.body + 1).max().unwrap_or(0);
        Ok(Rig { mounts, imus, bodies_needed })
    }

    /// The mounts, in sensor order.
    pub fn mounts(&self) -> &[Mount] {
        &self.mounts
    }

    /// The sensors, in mount order.
    pub fn imus(&self) -> &[Imu] {
        &self.imus
    }

    /// Mutable access to the sensors (e.g. to reset them).
    pub fn imus_mut(&mut self) -> &mut [Imu] {
        &mut self.imus
    }

    /// Number of sensors.
    pub fn len(&self) -> usize {
        self.mounts.len()
    }

    /// True if the rig has no sensor.
    pub fn is_empty(&self) -> bool {
        self.mounts.is_empty()
    }

    fn check_bodies(&self, bodies: &[BodyMotion]) -> Result<(), ImuError> {
        if bodies.len() < self.bodies_needed {
            return Err(ImuError::SizeMismatch { what: "bodies", expected: self.bodies_needed, got: bodies.len() });
        }
        Ok(())
    }

    /// Ideal readings at every mount into `out` (length [`Rig::len`]).
    pub fn ideal(&self, bodies: &[BodyMotion], gravity: DVec3, out: &mut [IdealReading]) -> Result<(), ImuError> {
        self.check_bodies(bodies)?;
        crate::error::check_len("out", out.len(), self.len())?;
        for (m, o) in self.mounts.iter().zip(out.iter_mut()) {
            let (rate, specific_force) = ideal_reading(&bodies[m.body], m, gravity);
            *o = IdealReading { rate, specific_force };
        }
        Ok(())
    }

    /// Pushes one physics step to every sensor; when the step completes a decimation window the
    /// readings are written to `out` (length [`Rig::len`]) and `true` is returned.
    pub fn push(&mut self, bodies: &[BodyMotion], gravity: DVec3, out: &mut [Reading]) -> Result<bool, ImuError> {
        self.check_bodies(bodies)?;
        crate::error::check_len("out", out.len(), self.len())?;
        let mut produced = false;
        for ((m, imu), o) in self.mounts.iter().zip(self.imus.iter_mut()).zip(out.iter_mut()) {
            let (rate, specific_force) = ideal_reading(&bodies[m.body], m, gravity);
            if let Some(r) = imu.push(rate, specific_force) {
                *o = r;
                produced = true;
            }
        }
        Ok(produced)
    }
}
