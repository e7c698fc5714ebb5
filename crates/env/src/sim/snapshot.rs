//! The exact state of a running environment as plain data (serde): what it holds beyond what its
//! reset draws (robot, target, sensors' draws, estimator's validation set come again from the
//! seed). A [`Sim`] rebuilt from its reset and this state continues bit for bit. (The prescribed
//! motion of motion-controlled joints is not in it: every step restarts it from its action.)

use super::Sim;
use crate::memory::MemoryState;
use crate::task::excite::EstimatorState;
use crate::work::with_work;
use aaria_robot::{SensorProgress, SpecError};
use serde::{Deserialize, Serialize};

/// The IMUs' progress and last readings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct SensorsState {
    /// Per sensor, in mount order.
    progress: Vec<SensorProgress>,
    /// The last reading of every slot (gyro rad/s, accel m/s²), as the observation shows it.
    readings: Vec<f32>,
}

/// The state of an environment since its reset, per joint of its robot where a field is a list.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimState {
    /// Control steps since the reset.
    steps: usize,
    /// Time, s.
    t: f64,
    /// Joint positions (rad or m) and velocities (rad/s or m/s).
    q: Vec<f64>,
    qd: Vec<f64>,
    /// Accelerations and actuator efforts of the last evaluation (what the observation shows).
    qdd: Vec<f64>,
    tau: Vec<f64>,
    /// Efforts over their action scales, as the observation shows them.
    effort: Vec<f64>,
    sensors: Option<SensorsState>,
    memory: MemoryState,
    estimator: Option<EstimatorState>,
    /// Normalised error of the last estimate.
    estimate_error: f64,
}

fn invalid(field: &str, message: impl Into<String>) -> SpecError {
    SpecError::invalid(format!("state.{field}"), message)
}

impl Sim {
    /// The environment's state since its reset (see [`SimState`]).
    pub fn state(&self) -> SimState {
        let n = self.model.nv();
        let sensors =
            self.sensors.as_ref().map(|s| SensorsState { progress: s.progress(), readings: s.readings().to_vec() });
        SimState {
            steps: self.steps,
            t: self.state.t,
            q: self.state.q.clone(),
            qd: self.state.qd.clone(),
            qdd: self.qdd[..n].to_vec(),
            tau: self.tau[..n].to_vec(),
            effort: self.effort[..n].to_vec(),
            sensors,
            memory: self.memory.memory_state(),
            estimator: self.task.estimator().map(|e| e.running_state()),
            estimate_error: self.task.estimate_error(),
        }
    }

    /// Puts this freshly reset environment where `state` (taken from an environment reset the
    /// same way) says. Errors name the offending field (`state.q`, …); on error the environment
    /// may be partly restored: discard it.
    pub fn restore(&mut self, state: &SimState) -> Result<(), SpecError> {
        self.check_state(state)?;
        let n = self.model.nv();
        (self.steps, self.state.t) = (state.steps, state.t);
        self.task.set_estimate_error(state.estimate_error);
        self.state.q.copy_from_slice(&state.q);
        self.state.qd.copy_from_slice(&state.qd);
        self.qdd[..n].copy_from_slice(&state.qdd);
        self.tau[..n].copy_from_slice(&state.tau);
        self.effort[..n].copy_from_slice(&state.effort);
        self.memory.set_memory_state(&state.memory).map_err(|(f, m)| invalid(&format!("memory.{f}"), m))?;
        if let (Some(suite), Some(s)) = (self.sensors.as_mut(), &state.sensors) {
            suite.resume(&s.progress, &s.readings)?;
        }
        if let (Some(estimator), Some(s)) = (self.task.estimator_mut(), &state.estimator) {
            estimator.set_running_state(s).map_err(|(f, m)| invalid(&format!("estimator.{f}"), m))?;
        }
        with_work(self, |sim| &sim.model, |sim, data| sim.update_tool(data)).map_err(|e| invalid("q", e.to_string()))
    }

    /// The checks of [`Sim::restore`] that must pass before anything changes.
    fn check_state(&self, state: &SimState) -> Result<(), SpecError> {
        let n = self.model.nv();
        for (name, values) in
            [("q", &state.q), ("qd", &state.qd), ("qdd", &state.qdd), ("tau", &state.tau), ("effort", &state.effort)]
        {
            if values.len() != n {
                return Err(invalid(name, format!("expected {n} values (the robot's joints), got {}", values.len())));
            }
            if values.iter().any(|v| !v.is_finite()) {
                return Err(invalid(name, "must be finite"));
            }
        }
        if !state.t.is_finite() {
            return Err(invalid("t", "must be finite"));
        }
        if self.sensors.is_some() != state.sensors.is_some() {
            return Err(invalid("sensors", "must be given exactly when the spec has IMUs"));
        }
        // A sensor reads once at the reset and once per step: this also bounds the work of
        // resuming it.
        let most = state.steps as u64 + 1;
        if let Some(s) = &state.sensors
            && let Some(k) = s.progress.iter().position(|p| p.readings > most)
        {
            return Err(invalid(
                &format!("sensors.progress[{k}].readings"),
                format!("must be at most steps + 1 = {most}"),
            ));
        }
        if self.task.estimator().is_some() != state.estimator.is_some() {
            return Err(invalid("estimator", "must be given exactly when the task is excite"));
        }
        Ok(())
    }
}
