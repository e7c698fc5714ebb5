//! The impulse phases of a step (see [`crate::integrate`]): Coulomb friction as impulses bounded
//! by `friction·h`, solved by projected Gauss–Seidel on the coupled joints, and inelastic
//! position limits. Both only ever remove kinetic energy.

use crate::aba::{Armature, Sweep, sweep_unchecked};
use crate::data::{Data, Snap};
use crate::error::DynamicsError;
use crate::model::{Actuation, JointKind, Model};
use crate::state::State;

/// Velocity response of the free joints (prescribed ones held) to a unit impulse on dof `k`,
/// into `scratch.column`: column `k` of the free-joint inverse mass matrix.
fn unit_response(model: &Model, data: &mut Data, q: &[f64], k: usize) -> Result<(), DynamicsError> {
    data.lend(
        |s| &mut s.rhs,
        |data, rhs| {
            rhs.fill(0.0);
            rhs[k] = 1.0;
            sweep_unchecked(model, data, q, q, rhs, Sweep { hybrid: true, bias: false, armature: Armature::None })
        },
    )?;
    data.scratch.column.copy_from_slice(&data.qdd);
    Ok(())
}

fn apply_impulse(column: &[f64], state: &mut State, p: f64) {
    for (v, c) in state.qd.iter_mut().zip(column) {
        *v += p * c;
    }
}

/// Most sweeps of projected Gauss–Seidel for the Coulomb friction impulses.
const FRICTION_SWEEPS: usize = 64;

/// Coulomb friction over a step `h` as impulses bounded by `friction·h` (projected Gauss–Seidel
/// on the coupled joints): a joint whose other forces stay below its friction does not move,
/// and every update only removes kinetic energy. The positions move by `weight·h` times the
/// velocity change, as the friction force acted over the whole step.
pub(crate) fn apply_friction(
    model: &Model,
    data: &mut Data,
    state: &mut State,
    h: f64,
    weight: f64,
) -> Result<(), DynamicsError> {
    let n = model.nv();
    let has_friction = |i: usize| is_free(model, i) && model.joints[i].friction > 0.0;
    if !(0..model.n_bodies()).any(has_friction) {
        return Ok(());
    }
    for i in (0..model.n_bodies()).filter(|&i| has_friction(i)) {
        let k = model.dof_index[i];
        unit_response(model, data, &state.q, k)?;
        let (col, resp) = (&data.scratch.column, &mut data.scratch.response);
        resp[k * n..(k + 1) * n].copy_from_slice(col);
    }
    data.scratch.impulse.fill(0.0);
    data.scratch.qd.copy_from_slice(&state.qd);
    for _ in 0..FRICTION_SWEEPS {
        let mut largest_change: f64 = 0.0;
        for i in (0..model.n_bodies()).filter(|&i| has_friction(i)) {
            let k = model.dof_index[i];
            let bound = model.joints[i].friction * h;
            let col = &data.scratch.response[k * n..(k + 1) * n];
            let old = data.scratch.impulse[k];
            let new = (old - state.qd[k] / col[k]).clamp(-bound, bound);
            data.scratch.impulse[k] = new;
            apply_impulse(col, state, new - old);
            largest_change = largest_change.max((new - old).abs() / bound);
        }
        if largest_change < 1e-13 {
            break;
        }
    }
    for k in 0..n {
        state.q[k] += weight * h * (state.qd[k] - data.scratch.qd[k]);
    }
    Ok(())
}

/// Puts every free joint past a limit back on it (positions only), each joint's side into
/// `snapped` (per dof); true if any joint was put back.
pub(crate) fn snap_limits(model: &Model, state: &mut State, snapped: &mut [Snap]) -> bool {
    // Held joints are never put back: no side left from another robot of this work space.
    snapped[..model.nv()].fill(Snap::None);
    let mut any = false;
    for i in 0..model.n_bodies() {
        let Some(k) = model.dof_of(i).filter(|_| is_free(model, i)) else { continue };
        let [lo, hi] = model.joints[i].limits;
        snapped[k] = if state.q[k] < lo {
            state.q[k] = lo;
            Snap::Lower
        } else if state.q[k] > hi {
            state.q[k] = hi;
            Snap::Upper
        } else {
            Snap::None
        };
        any |= snapped[k] != Snap::None;
    }
    any
}

/// Whether dof `k`, put back on a limit (`snap`), still moves outward.
pub(crate) fn moves_outward(state: &State, k: usize, snap: Snap) -> bool {
    match snap {
        Snap::None => false,
        Snap::Lower => state.qd[k] < 0.0,
        Snap::Upper => state.qd[k] > 0.0,
    }
}

/// Stops dof `k`'s outward velocity inelastically: the impulse on it that brings its velocity
/// to zero, every joint's velocity changed by `response` (the free joints' response to a unit
/// impulse on `k`, a column of their inverse mass matrix).
pub(crate) fn stop_at_limit(state: &mut State, k: usize, response: &[f64]) {
    apply_impulse(response, state, -state.qd[k] / response[k]);
    state.qd[k] = 0.0;
}

/// Puts joints past a limit back on it and removes their outward velocity inelastically: every
/// position first, then in joint order each joint still moving outward is stopped by an impulse
/// at the corrected positions.
pub(crate) fn enforce_limits(model: &Model, data: &mut Data, state: &mut State) -> Result<(), DynamicsError> {
    let any = snap_limits(model, state, &mut data.scratch.snapped);
    if any { stop_outward(model, data, state) } else { Ok(()) }
}

/// Stops, in joint order, each joint put back on a limit (`data.scratch.snapped`) that still
/// moves outward, by an impulse at the current positions.
pub(crate) fn stop_outward(model: &Model, data: &mut Data, state: &mut State) -> Result<(), DynamicsError> {
    for k in (0..model.n_bodies()).filter_map(|i| model.dof_of(i)) {
        if moves_outward(state, k, data.scratch.snapped[k]) {
            unit_response(model, data, &state.q, k)?;
            stop_at_limit(state, k, &data.scratch.column);
        }
    }
    Ok(())
}

/// True when body `body`'s joint moves under its efforts (not fixed, not motion-controlled).
pub(crate) fn is_free(model: &Model, body: usize) -> bool {
    let j = &model.joints[body];
    j.kind != JointKind::Fixed && j.actuation == Actuation::Effort
}
