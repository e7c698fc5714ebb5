//! An episode's given initial state (`reset(options={"q": …, "qd": …})`): its type and how a
//! [`Sim`] takes it, each value checked.

use super::Sim;
use aaria_robot::{MAX_DOF, SpecError};
use serde::{Deserialize, Serialize};

/// Largest size of a given initial position (rad or m) or velocity (rad/s or m/s): beyond it
/// the first step's arithmetic leaves float64.
pub(crate) const MAX_INITIAL: f64 = 1e6;

/// A given initial state of an episode: joint positions (rad or m) and velocities (rad/s or
/// m/s), one per joint of the robot.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct InitialState {
    /// Joint positions.
    pub q: Vec<f64>,
    /// Joint velocities.
    pub qd: Vec<f64>,
}

impl Sim {
    /// Sets the episode's given initial state: one position within its joint's limits and one
    /// velocity per joint, each at most [`MAX_INITIAL`] in size.
    pub(super) fn set_initial_state(&mut self, start: &InitialState) -> Result<(), SpecError> {
        let n = self.model.nv();
        for (name, values, out) in [("q", &start.q, &mut self.state.q), ("qd", &start.qd, &mut self.state.qd)] {
            if values.len() != n {
                return Err(SpecError::invalid(
                    name,
                    format!("expected {n} values (the robot's joints), got {}", values.len()),
                ));
            }
            if let Some(k) = values.iter().position(|v| !v.is_finite() || v.abs() > MAX_INITIAL) {
                return Err(SpecError::invalid(
                    format!("{name}[{k}]"),
                    format!("must be finite and within ±{MAX_INITIAL:e}, got {}", values[k]),
                ));
            }
            out.copy_from_slice(values);
        }
        for (k, &q) in self.state.q[..n].iter().enumerate() {
            let [lo, hi] = self.model.joint_of_dof(k).limits;
            if !(lo..=hi).contains(&q) {
                return Err(SpecError::invalid(
                    format!("q[{k}]"),
                    format!("{q} is outside the joint's limits [{lo}, {hi}]"),
                ));
            }
        }
        let mut target = [0.0; MAX_DOF];
        target[..n].copy_from_slice(&self.state.q);
        self.targets.start(0.0, &self.state.q, &self.state.qd, &target);
        Ok(())
    }
}
