//! One robot of a lane group as the lane integrators take it, and the per-robot results.

use crate::data::Data;
use crate::error::DynamicsError;
use crate::exponential::MAX_DOF as N;
use crate::integrate::{Drive, State};
use crate::model::Model;

/// One robot of a lane group and what it is stepped with (the arguments of [`crate::advance`]).
pub struct LaneRobot<'a> {
    /// The robot: a serial chain with a fixed base.
    pub model: &'a Model,
    /// Its scalar work space (the modal decomposition, friction, limits, the last stage's `qdd`).
    pub data: &'a mut Data,
    /// Its state, advanced in place.
    pub state: &'a mut State,
    /// Actuator efforts held over the call, one per dof (N·m or N).
    pub effort: &'a [f64],
    /// Its prescribed joints.
    pub drive: &'a dyn Drive,
}

impl std::fmt::Debug for LaneRobot<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LaneRobot").field("nv", &self.model.nv()).field("state", &self.state).finish_non_exhaustive()
    }
}

/// Per robot of a group, the result of its advance.
pub type LaneResults<const W: usize> = [Result<(), DynamicsError>; W];

/// The robots of the lanes that have one, with their lane.
pub(super) fn present<'r, 'a>(
    robots: &'r mut [Option<LaneRobot<'a>>],
) -> impl Iterator<Item = (usize, &'r mut LaneRobot<'a>)> {
    robots.iter_mut().enumerate().filter_map(|(l, r)| r.as_mut().map(|r| (l, r)))
}

/// `(body row i, dof k)` of every movable body of `model`, in body order.
pub(super) fn dof_rows(model: &Model) -> impl Iterator<Item = (usize, usize)> + '_ {
    (0..model.n_bodies()).filter_map(|i| model.dof_of(i).map(|k| (i, k)))
}

/// The positions of the `stepping` robots as lane rows (body row `i`, lane `l`), zeros in the
/// other lanes and rows: what a sweep of those robots loads.
pub(super) fn position_rows<const W: usize>(
    robots: &mut [Option<LaneRobot<'_>>],
    stepping: &[bool; W],
) -> [[f64; W]; N] {
    let mut q = [[0.0; W]; N];
    for (l, r) in present(robots).filter(|&(l, _)| stepping[l]) {
        for (i, k) in dof_rows(r.model) {
            q[i][l] = r.state.q[k];
        }
    }
    q
}
