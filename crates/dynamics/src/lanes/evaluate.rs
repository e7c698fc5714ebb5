//! [`crate::evaluate_state`] of up to `W` robots at once: the hybrid dynamics at the state a step
//! ended in, one lane sweep for every robot whose joints are all free.

use super::robot::{LaneResults, LaneRobot, dof_rows};
use super::simd::{Lanes, Width};
use super::{LaneData, hybrid_lanes};
use crate::data::BaseMotion;
use crate::error::DynamicsError;
use crate::exponential::MAX_DOF as N;
use crate::integrate::evaluate_state;
use crate::model::Actuation;
use crate::passive::passive_forces;

/// Whether a robot is evaluated on the lanes: every movable joint free (the lanes give the
/// accelerations, not the efforts a prescribed joint needs), the base fixed, at most [`N`] bodies.
fn on_lanes(r: &LaneRobot<'_>) -> bool {
    let free = r.model.joints().iter().all(|j| j.actuation != Actuation::Motion);
    free && r.model.n_bodies() <= N && r.drive.base(r.state.t) == BaseMotion::FIXED
}

/// [`evaluate_state`] of each robot (lane `l` evaluates `robots[l]`; `None` leaves the lane
/// idle): accelerations into its `data.qdd` and actuator efforts into its `data.tau`, under the
/// saturated efforts of its last step (its `data.scratch.effort`) with passive forces acting.
/// Robots with a motion-controlled joint are evaluated alone by the scalar sweep; the others by
/// one lane sweep, each lane equal to its scalar evaluation up to rounding and the same bits
/// whatever the other lanes hold. When the lane sweep fails (a non-finite state), each of its
/// robots is swept again alone, and one that fails (or gives non-finite accelerations) alone is
/// evaluated by the scalar sweep: a failure is its robot's own, with the scalar error. More
/// than `W` robots is an error of the group (nothing is evaluated).
pub fn evaluate_lanes<const W: usize>(
    lanes: &mut LaneData<W>,
    robots: &mut [Option<LaneRobot<'_>>],
) -> Result<LaneResults<W>, DynamicsError>
where
    Lanes<W>: Width,
{
    if robots.len() > W {
        return Err(DynamicsError::BadOption("evaluate_lanes: at most W robots"));
    }
    let mut results: LaneResults<W> = std::array::from_fn(|_| Ok(()));
    let mut rows = Rows::<W>::default();
    // A work space longer than the rows the evaluation keeps leaves every robot to the scalar sweep.
    let fits = lanes.nv <= N;
    for (l, slot) in robots.iter_mut().enumerate() {
        let Some(r) = slot.as_mut() else { continue };
        if !(fits && on_lanes(r)) || lanes.load_chain(l, r.model, true).is_err() {
            results[l] = evaluate_state(r.model, r.data, r.state, r.drive);
            continue;
        }
        rows.load(l, r);
    }
    if !rows.swept.contains(&true) {
        return Ok(results);
    }
    let (qdd, lane_ok) = rows.sweep(lanes);
    for (l, slot) in robots.iter_mut().enumerate() {
        let Some(r) = slot.as_mut().filter(|_| rows.swept[l]) else { continue };
        let finite = dof_rows(r.model).all(|(i, _)| qdd[i][l].is_finite());
        if !(lane_ok[l] && finite) {
            results[l] = evaluate_state(r.model, r.data, r.state, r.drive);
            continue;
        }
        r.data.base = BaseMotion::FIXED;
        for (i, k) in dof_rows(r.model) {
            r.data.qdd[k] = qdd[i][l];
            r.data.tau[k] = rows.u[i][l] - rows.passive[l][k];
        }
    }
    Ok(results)
}

/// The lane sweep's inputs, per body row and lane, and per lane its passive forces (per dof).
struct Rows<const W: usize> {
    q: [[f64; W]; N],
    qd: [[f64; W]; N],
    u: [[f64; W]; N],
    passive: [[f64; N]; W],
    /// Lanes loaded for the sweep.
    swept: [bool; W],
}

impl<const W: usize> Default for Rows<W> {
    fn default() -> Self {
        Rows { q: [[0.0; W]; N], qd: [[0.0; W]; N], u: [[0.0; W]; N], passive: [[0.0; N]; W], swept: [false; W] }
    }
}

impl<const W: usize> Rows<W>
where
    Lanes<W>: Width,
{
    /// Lane `l`'s inputs as [`evaluate_state`] makes them: the held efforts plus the passive
    /// forces, then the drive's prescribed values.
    fn load(&mut self, l: usize, r: &mut LaneRobot<'_>) {
        self.swept[l] = true;
        let n = r.model.nv();
        passive_forces(r.model, &r.state.qd, &mut self.passive[l][..n]);
        let mut input = [0.0; N];
        for k in 0..n {
            input[k] = r.data.scratch.effort[k] + self.passive[l][k];
        }
        r.drive.prescribed(r.state.t, &mut r.state.q, &mut r.state.qd, &mut input[..n]);
        for (i, k) in dof_rows(r.model) {
            (self.q[i][l], self.qd[i][l], self.u[i][l]) = (r.state.q[k], r.state.qd[k], input[k]);
        }
    }

    /// The accelerations of every loaded lane and whether its sweep succeeded: one sweep, or
    /// when it fails one per lane (a lane's result is the same bits in any sweep).
    fn sweep(&self, lanes: &mut LaneData<W>) -> ([[f64; W]; N], [bool; W]) {
        let (rows, mut qdd) = (lanes.nv, [[0.0; W]; N]);
        lanes.check_lanes(self.swept);
        let swept = hybrid_lanes(lanes, &self.q[..rows], &self.qd[..rows], &self.u[..rows], &mut qdd[..rows]);
        if swept.is_ok() {
            lanes.check_lanes([true; W]);
            return (qdd, self.swept);
        }
        let mut ok = [false; W];
        for l in (0..W).filter(|&l| self.swept[l]) {
            let only = |x: &[[f64; W]; N]| -> [[f64; W]; N] {
                std::array::from_fn(|i| std::array::from_fn(|m| if m == l { x[i][m] } else { 0.0 }))
            };
            let (q, qd, u, mut alone) = (only(&self.q), only(&self.qd), only(&self.u), [[0.0; W]; N]);
            lanes.check_lanes(std::array::from_fn(|m| m == l));
            ok[l] = hybrid_lanes(lanes, &q[..rows], &qd[..rows], &u[..rows], &mut alone[..rows]).is_ok();
            for i in 0..rows {
                qdd[i][l] = alone[i][l];
            }
        }
        lanes.check_lanes([true; W]);
        (qdd, ok)
    }
}
