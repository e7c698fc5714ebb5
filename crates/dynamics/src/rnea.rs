//! Recursive Newton–Euler inverse dynamics.

use crate::data::Data;
use crate::error::{DynamicsError, check_len};
use crate::kinematics::{base_acceleration_with_gravity, check_data, motion_pass, placements};
use crate::model::{JointKind, Model};

/// Rigid-body inverse dynamics: the joint efforts `tau = M(q)·qdd + C(q, qd)·qd + g(q)` (N·m or N,
/// length `nv`) that produce accelerations `qdd`, including gravity and the base motion in
/// `data.base`. Passive joint forces (damping, friction) are not included; see
/// [`crate::passive_forces`]. The result is also left in `data.tau`.
pub fn rnea<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'a [f64], DynamicsError> {
    check_data(model, data)?;
    let n = model.nv();
    check_len("q", q, n)?;
    check_len("qd", qd, n)?;
    check_len("qdd", qdd, n)?;
    placements(model, data, q);
    rnea_forward(model, data, qd, qdd);
    rnea_backward(model, data);
    Ok(&data.tau)
}

/// Forward pass: velocities, accelerations (with gravity) and body forces.
fn rnea_forward(model: &Model, data: &mut Data, qd: &[f64], qdd: &[f64]) {
    let a0 = base_acceleration_with_gravity(model, data);
    motion_pass(model, data, qd, qdd, a0);
    for i in 0..model.n_bodies() {
        let (inertia, v, a) = (model.body_inertia(i), data.v[i], data.a[i]);
        data.f[i] = inertia.mul_motion(a) + v.cross_force(inertia.mul_motion(v));
    }
}

/// Backward pass: project forces on the joint axes and pass them to the parents.
fn rnea_backward(model: &Model, data: &mut Data) {
    for i in (0..model.n_bodies()).rev() {
        let j = &model.joints[i];
        let f = data.f[i];
        if j.kind != JointKind::Fixed {
            data.tau[model.dof_index[i]] = j.axis().dot(f);
        }
        if let Some(p) = j.parent {
            let fp = data.parent_m_body[i].act_force(f);
            data.f[p] += fp;
        }
    }
}
