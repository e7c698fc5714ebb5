//! The state a robot is stepped from and to.

use crate::model::Model;

/// Time, positions and velocities of a simulated robot.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Time, s.
    pub t: f64,
    /// Joint positions, rad or m (length `nv`).
    pub q: Vec<f64>,
    /// Joint velocities, rad/s or m/s (length `nv`).
    pub qd: Vec<f64>,
}

impl State {
    /// A robot at rest at `q = 0`, time 0.
    pub fn zeros(model: &Model) -> Self {
        Self { t: 0.0, q: vec![0.0; model.nv()], qd: vec![0.0; model.nv()] }
    }
}
