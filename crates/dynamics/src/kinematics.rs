//! Forward kinematics: placements, velocities and accelerations of every body and the tool.

use crate::data::Data;
use crate::error::{DynamicsError, check_len};
use crate::model::Model;
use crate::spatial::Motion;

/// Joint velocity (or acceleration) of body `i`'s joint, 0 for a fixed joint.
#[inline]
pub(crate) fn dof_value(model: &Model, i: usize, x: &[f64]) -> f64 {
    let k = model.dof_index[i];
    if k == usize::MAX { 0.0 } else { x[k] }
}

pub(crate) fn check_data(model: &Model, data: &Data) -> Result<(), DynamicsError> {
    if data.fits(model) { Ok(()) } else { Err(DynamicsError::WrongData) }
}

/// Computes `parent_m_body`, `world_m_body` for every body and `world_m_tool`, at positions `q`
/// (length `nv`, rad or m). The base pose is `data.base.pose`.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<(), DynamicsError> {
    check_data(model, data)?;
    check_len("q", q, model.nv())?;
    placements(model, data, q);
    Ok(())
}

/// Placement pass without checks.
pub(crate) fn placements(model: &Model, data: &mut Data, q: &[f64]) {
    for (i, j) in model.joints.iter().enumerate() {
        let x = j.transform(dof_value(model, i, q));
        data.parent_m_body[i] = x;
        let parent_world = match j.parent {
            Some(p) => data.world_m_body[p],
            None => data.base.pose,
        };
        data.world_m_body[i] = parent_world.compose(&x);
    }
    let tool = model.tool;
    data.world_m_tool = data.world_m_body[tool.body].compose(&tool.placement);
}

/// Computes placements, spatial velocities `v` and true spatial accelerations `a` (gravity not
/// included; base motion included) of every body, in body coordinates. Use
/// [`Motion::classical_linear_acceleration`] for the acceleration of a body's origin.
pub fn forward_accelerations(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<(), DynamicsError> {
    check_data(model, data)?;
    let n = model.nv();
    check_len("q", q, n)?;
    check_len("qd", qd, n)?;
    check_len("qdd", qdd, n)?;
    placements(model, data, q);
    motion_pass(model, data, qd, qdd, data.base.acceleration);
    Ok(())
}

/// Velocity and acceleration pass without checks (`parent_m_body` must be current): fills `v` and
/// `a` of every body from the base velocity `data.base.velocity` and the base acceleration `a0`
/// (in base coordinates; RNEA folds gravity into it).
pub(crate) fn motion_pass(model: &Model, data: &mut Data, qd: &[f64], qdd: &[f64], a0: Motion) {
    let v0 = data.base.velocity;
    for (i, j) in model.joints.iter().enumerate() {
        let x = data.parent_m_body[i];
        let (vp, ap) = match j.parent {
            Some(p) => (data.v[p], data.a[p]),
            None => (v0, a0),
        };
        let s = j.axis();
        let sqd = s * dof_value(model, i, qd);
        let v = x.inv_act_motion(vp) + sqd;
        data.v[i] = v;
        data.a[i] = x.inv_act_motion(ap) + s * dof_value(model, i, qdd) + v.cross_motion(sqd);
    }
}

/// Base acceleration that stands for gravity plus the base's own acceleration, in base coordinates.
#[inline]
pub(crate) fn base_acceleration_with_gravity(model: &Model, data: &Data) -> Motion {
    let g_base = data.base.pose.rot.transpose() * model.gravity;
    let mut a0 = data.base.acceleration;
    a0.lin -= g_base;
    a0
}
