//! What every sensor of one noise model and output rate shares.

use crate::channel::ChannelPlan;
use crate::error::ImuError;
use crate::model::NoiseModel;
use std::sync::Arc;

/// A realised [`NoiseModel`] at one output rate: the constants of its knot-stepped noise
/// processes (decay, drive and knot period of each), built once and shared by every sensor of
/// that model and rate — a rig, a dataset's episodes, an environment batch — so that a sensor
/// holds only its own draws.
#[derive(Debug, PartialEq)]
pub struct NoisePlan {
    model: Arc<NoiseModel>,
    rate_hz: f64,
    dt: f64,
    pub(crate) gyro: ChannelPlan,
    pub(crate) accel: ChannelPlan,
}

impl NoisePlan {
    /// The plan of `model` at output rate `rate_hz` (Hz; finite, > 0).
    pub fn new(model: Arc<NoiseModel>, rate_hz: f64) -> Result<Arc<Self>, ImuError> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(ImuError::invalid("rate_hz", format!("must be finite and > 0, got {rate_hz}")));
        }
        let dt = 1.0 / rate_hz;
        let spec = &model.spec;
        let gyro = ChannelPlan::new(&spec.gyro, &model.gyro, dt, spec.g_sensitivity);
        let accel = ChannelPlan::new(&spec.accel, &model.accel, dt, 0.0);
        Ok(Arc::new(NoisePlan { model, rate_hz, dt, gyro, accel }))
    }

    /// The realised model.
    pub fn model(&self) -> &NoiseModel {
        &self.model
    }

    /// The model's shared handle.
    pub fn model_handle(&self) -> &Arc<NoiseModel> {
        &self.model
    }

    /// Output rate (Hz).
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// Output step Δt = 1/rate_hz (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
}
