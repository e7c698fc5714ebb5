//! Analytic derivatives of the rigid-body inverse dynamics: `∂τ/∂q` and `∂τ/∂q̇` of [`rnea`]
//! (`∂τ/∂q̈` is the mass matrix, [`crate::crba`]), by differentiating its recursions.
//!
//! In body coordinates a joint's motion subspace `S` is constant and the parent-to-body motion
//! transform `X(q)` of body `b` changes as `∂(X m)/∂q_b = −S ×ₘ (X m)`, its force transform to the
//! parent as `∂(Xᵀ f)/∂q_b = Xᵀ (S ×* f)`. For each degree of freedom `j` (body `b`) the forward
//! pass carries the tangents of the velocities and accelerations of `b`'s subtree
//! (`dv_b = −S ×ₘ v_b`, `da_b = −S ×ₘ (a_b − S q̈_b − v_b ×ₘ S q̇_b) + dv_b ×ₘ S q̇_b` for `q_j`;
//! `dv_b = S`, `da_b = v_b ×ₘ S` for `q̇_j`; then `dv_i = X_i dv_p`, `da_i = X_i da_p + dv_i ×ₘ S_i
//! q̇_i`), the body forces' tangents `df_i = I_i da_i + dv_i ×* I_i v_i + v_i ×* I_i dv_i`, and the
//! backward pass sums them to the root as the forces are summed (plus the transform's own
//! derivative at `b` for `q_j`); `∂τ_k/∂(·)_j = S_k · dF_k`. `O(n²)` per call, exact to rounding.

use crate::data::Data;
use crate::error::{DynamicsError, check_len};
use crate::kinematics::dof_value;
use crate::model::{JointKind, MAX_BODIES, Model};
use crate::rnea::rnea;
use crate::spatial::{Force, Motion};

/// Which variable a column differentiates by.
#[derive(Clone, Copy, PartialEq, Eq)]
enum By {
    Position,
    Velocity,
}

/// The partial derivatives of [`rnea`] at `(q, qd, qdd)` (base motion and gravity as `rnea` has
/// them; passive forces not included): `dtau_dq` and `dtau_dqd`, each row-major `nv × nv` (row:
/// the effort, N·m or N; column: the variable, per rad or m, and per rad/s or m/s). Leaves
/// `rnea`'s results (`data.tau`, velocities, accelerations, subtree forces) in `data`.
pub fn rnea_derivatives(
    model: &Model,
    data: &mut Data,
    (q, qd, qdd): (&[f64], &[f64], &[f64]),
    dtau_dq: &mut [f64],
    dtau_dqd: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = model.nv();
    rnea(model, data, q, qd, qdd)?;
    check_len("dtau_dq", dtau_dq, n * n)?;
    check_len("dtau_dqd", dtau_dqd, n * n)?;
    let mut tangents = Tangents {
        dv: [Motion::ZERO; MAX_BODIES],
        da: [Motion::ZERO; MAX_BODIES],
        df: [Force::ZERO; MAX_BODIES],
        affected: [false; MAX_BODIES],
    };
    for j in 0..n {
        column(model, data, (qd, qdd), (j, By::Position), &mut tangents, dtau_dq);
        column(model, data, (qd, qdd), (j, By::Velocity), &mut tangents, dtau_dqd);
    }
    Ok(())
}

/// The tangents of one column, per body (the first `n_bodies` entries are used: `Model::new`
/// bounds a model at [`MAX_BODIES`] bodies): velocity, acceleration, force (summed over the
/// subtree in the backward pass), and whether the body moves with the variable.
struct Tangents {
    dv: [Motion; MAX_BODIES],
    da: [Motion; MAX_BODIES],
    df: [Force; MAX_BODIES],
    affected: [bool; MAX_BODIES],
}

/// Column `j` of `∂τ/∂q` or `∂τ/∂q̇` (`by`) into `out` (row-major `nv × nv`), from the results
/// of [`rnea`] in `data`, with `tangents` as the work space.
fn column(
    model: &Model,
    data: &Data,
    (qd, qdd): (&[f64], &[f64]),
    (j, by): (usize, By),
    tangents: &mut Tangents,
    out: &mut [f64],
) {
    let n = model.nv();
    let b = model.dof_body[j];
    let nb = model.n_bodies();
    let Tangents { dv, da, df, affected } = tangents;
    df[..nb].fill(Force::ZERO);
    affected[..nb].fill(false);
    for i in b..nb {
        let joint = &model.joints[i];
        let s = joint.axis();
        let sqd = s * dof_value(model, i, qd);
        let (v, a) = (data.v[i], data.a[i]);
        if i == b {
            (dv[i], da[i]) = match by {
                By::Position => {
                    let dv = -s.cross_motion(v);
                    let transported = a - s * dof_value(model, i, qdd) - v.cross_motion(sqd);
                    (dv, -s.cross_motion(transported) + dv.cross_motion(sqd))
                }
                By::Velocity => (s, v.cross_motion(s)),
            };
        } else {
            let Some(p) = joint.parent.filter(|&p| affected[p]) else { continue };
            let x = data.parent_m_body[i];
            dv[i] = x.inv_act_motion(dv[p]);
            da[i] = x.inv_act_motion(da[p]) + dv[i].cross_motion(sqd);
        }
        affected[i] = true;
        let inertia = model.body_inertia(i);
        df[i] = inertia.mul_motion(da[i])
            + dv[i].cross_force(inertia.mul_motion(v))
            + v.cross_force(inertia.mul_motion(dv[i]));
    }
    for i in (0..nb).rev() {
        let joint = &model.joints[i];
        if joint.kind != JointKind::Fixed {
            out[model.dof_index[i] * n + j] = joint.axis().dot(df[i]);
        }
        if let Some(p) = joint.parent {
            let x = data.parent_m_body[i];
            let mut up = x.act_force(df[i]);
            if i == b && by == By::Position {
                up += x.act_force(joint.axis().cross_force(data.f[i]));
            }
            df[p] += up;
        }
    }
}
