//! Articulated-body algorithm: forward dynamics, and hybrid dynamics where motion-controlled
//! joints follow a prescribed acceleration while the others respond to their efforts
//! (Featherstone, *Rigid Body Dynamics Algorithms*, §7.3 and §9.2).

use crate::data::Data;
use crate::error::{DynamicsError, check_len};
use crate::kinematics::{check_data, dof_value};
use crate::model::{Actuation, JointKind, Model};
use crate::spatial::{Force, Motion};

/// What an ABA sweep solves for.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sweep {
    /// Honour `Actuation::Motion` (hybrid dynamics); otherwise every movable joint is free.
    pub(crate) hybrid: bool,
    /// Include velocity-product terms, gravity and base motion; otherwise solve `M·qdd = u`.
    pub(crate) bias: bool,
    /// Extra diagonal added to `M` for free joints.
    pub(crate) armature: Armature,
}

/// Extra inertia on the diagonal of `M` for free joints, which makes damping implicit.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Armature {
    /// None: the plain dynamics.
    None,
    /// `h·damping`: backward Euler in the damping over a step `h` (s).
    ImplicitDamping(f64),
    /// Just enough that `h·damping / (D + armature) <= RK4_DAMPING_LIMIT`, where `D` is the joint's
    /// articulated inertia: damping modes faster than the step `h` can resolve are slowed to
    /// what an explicit stage stays stable on; slower ones are untouched.
    StiffDamping(f64),
}

/// Largest `h·b/D` an explicit RK4 stage is given (its stability interval ends near 2.78).
pub(crate) const RK4_DAMPING_LIMIT: f64 = 2.0;

impl Armature {
    #[inline]
    pub(crate) fn value(&self, model: &Model, i: usize, d: f64) -> f64 {
        match *self {
            Armature::None => 0.0,
            Armature::ImplicitDamping(h) => h * model.joints[i].damping,
            Armature::StiffDamping(h) => (h * model.joints[i].damping / RK4_DAMPING_LIMIT - d).max(0.0),
        }
    }
}

impl Sweep {
    #[inline]
    fn is_prescribed(&self, model: &Model, i: usize) -> bool {
        let j = &model.joints[i];
        j.kind == JointKind::Fixed || (self.hybrid && j.actuation == Actuation::Motion)
    }
}

/// Rigid-body forward dynamics: joint accelerations `qdd` (length `nv`) under net joint efforts
/// `tau` (N·m or N), gravity and the base motion in `data.base`. Every movable joint is free,
/// whatever its actuation. The result is also left in `data.qdd`.
pub fn aba<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<&'a [f64], DynamicsError> {
    let sweep = Sweep { hybrid: false, bias: true, armature: Armature::None };
    checked_sweep(model, data, q, qd, tau, sweep)?;
    Ok(&data.qdd)
}

/// Hybrid dynamics. For effort-controlled joints `u` holds the net effort (N·m or N); for
/// motion-controlled joints it holds the prescribed acceleration (rad/s² or m/s²), and `q`, `qd`
/// their prescribed position and velocity. On return `data.qdd` holds every joint's acceleration
/// and `data.tau` every joint's net effort: the given one for free joints, the one the
/// prescribed motion needs for motion-controlled joints.
pub fn hybrid_dynamics(model: &Model, data: &mut Data, q: &[f64], qd: &[f64], u: &[f64]) -> Result<(), DynamicsError> {
    let sweep = Sweep { hybrid: true, bias: true, armature: Armature::None };
    checked_sweep(model, data, q, qd, u, sweep)
}

fn checked_sweep(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    u: &[f64],
    sweep: Sweep,
) -> Result<(), DynamicsError> {
    check_data(model, data)?;
    let n = model.nv();
    check_len("q", q, n)?;
    check_len("qd", qd, n)?;
    check_len("tau", u, n)?;
    sweep_unchecked(model, data, q, qd, u, sweep)
}

/// The three ABA passes, without size checks.
pub(crate) fn sweep_unchecked(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    u: &[f64],
    sweep: Sweep,
) -> Result<(), DynamicsError> {
    forward_pass_1(model, data, q, qd, sweep);
    backward_pass(model, data, u, sweep)?;
    forward_pass_2(model, data, u, sweep);
    Ok(())
}

// The passes work in world coordinates (spatial vectors at the world origin), as Pinocchio's
// world-convention ABA: articulated inertias then add up without a 6×6 change of frame per joint;
// only each body's rigid inertia and joint axis are moved to the world frame.

/// Placements, world joint axes, velocities, velocity-product accelerations `c`, world rigid
/// inertias (the articulated inertias' start) and bias forces `pA`.
fn forward_pass_1(model: &Model, data: &mut Data, q: &[f64], qd: &[f64], sweep: Sweep) {
    let base = data.base.pose;
    let v0 = if sweep.bias { base.act_motion(data.base.velocity) } else { Motion::ZERO };
    // Every per-body array re-sliced to the model's length, so its index needs no bounds check.
    let n = model.joints.len();
    let (parent_m_body, world_m_body, axes) =
        (&mut data.parent_m_body[..n], &mut data.world_m_body[..n], &mut data.axis[..n]);
    let (ia, c, pa, ov) = (&mut data.ia[..n], &mut data.c[..n], &mut data.pa[..n], &mut data.ov[..n]);
    for (i, j) in model.joints.iter().enumerate() {
        let x = j.transform(dof_value(model, i, q));
        parent_m_body[i] = x;
        let o_m_parent = j.parent.map_or(base, |p| world_m_body[p]);
        let o_m_i = o_m_parent.compose(&x);
        world_m_body[i] = o_m_i;
        let axis = world_axis(j.kind, &o_m_i);
        axes[i] = axis;
        let inertia = model.body_inertia(i).transformed(&o_m_i);
        ia[i] = inertia.to_spatial();
        if !sweep.bias {
            c[i] = Motion::ZERO;
            pa[i] = Force::ZERO;
            continue;
        }
        let sqd = axis * dof_value(model, i, qd);
        let v = j.parent.map_or(v0, |p| ov[p]) + sqd;
        ov[i] = v;
        c[i] = v.cross_motion(sqd);
        pa[i] = v.cross_force(inertia.mul_motion(v));
    }
}

/// The joint's motion subspace in world coordinates, given `world_m_joint`.
#[inline]
fn world_axis(kind: JointKind, o_m_i: &crate::spatial::Transform) -> Motion {
    let z = o_m_i.rot.z_axis;
    match kind {
        JointKind::Revolute => Motion::new(z, o_m_i.trans.cross(z)),
        JointKind::Prismatic => Motion::new(glam::DVec3::ZERO, z),
        JointKind::Fixed => Motion::ZERO,
    }
}

/// Articulated inertias and bias forces, from the leaves to the base.
fn backward_pass(model: &Model, data: &mut Data, u: &[f64], sweep: Sweep) -> Result<(), DynamicsError> {
    // Every per-body array re-sliced to the model's length, so its index needs no bounds check.
    let n = model.joints.len();
    let (axes, cs, pas, ias) = (&data.axis[..n], &data.c[..n], &mut data.pa[..n], &mut data.ia[..n]);
    let (u_col, d_invs, us) = (&mut data.u_col[..n], &mut data.d_inv[..n], &mut data.u[..n]);
    for (i, j) in model.joints.iter().enumerate().rev() {
        let s = axes[i];
        let c = cs[i];
        let mut pa = pas[i];
        let (head, tail) = ias.split_at_mut(i);
        let ia = &tail[0];
        if sweep.is_prescribed(model, i) {
            pa += ia.mul_motion(c + s * dof_value(model, i, u));
            if let Some(p) = j.parent {
                head[p].add_assign(ia);
            }
        } else {
            let k = model.dof_index[i];
            let uc = ia.mul_motion(s);
            let d_rigid = s.dot(uc);
            let d = d_rigid + sweep.armature.value(model, i, d_rigid);
            if d.is_nan() || d <= 0.0 || d.is_infinite() {
                return Err(DynamicsError::Singular { dof: k, value: d });
            }
            let d_inv = 1.0 / d;
            let ui = u[k] - s.dot(pa);
            u_col[i] = uc;
            d_invs[i] = d_inv;
            us[i] = ui;
            // (Ia − U·Uᵀ/D)·c + U·u/D, without forming the reduced inertia.
            pa += ia.mul_motion(c) + uc * ((ui - c.dot(uc)) * d_inv);
            if let Some(p) = j.parent {
                head[p].add_assign(ia);
                head[p].sub_scaled_outer(uc, d_inv);
            }
        }
        if let Some(p) = j.parent {
            pas[p] += pa;
        }
    }
    Ok(())
}

/// Accelerations from the base to the leaves, and the efforts of prescribed joints.
fn forward_pass_2(model: &Model, data: &mut Data, u: &[f64], sweep: Sweep) {
    let a0 = if sweep.bias {
        let mut a = data.base.pose.act_motion(data.base.acceleration);
        a.lin -= model.gravity;
        a
    } else {
        Motion::ZERO
    };
    // Every per-body array re-sliced to the model's length, so its index needs no bounds check.
    let n = model.joints.len();
    let (oa, cs, axes, ias, pas) = (&mut data.oa[..n], &data.c[..n], &data.axis[..n], &data.ia[..n], &data.pa[..n]);
    let (u_col, d_inv, us) = (&data.u_col[..n], &data.d_inv[..n], &data.u[..n]);
    for (i, j) in model.joints.iter().enumerate() {
        let a_in = j.parent.map_or(a0, |p| oa[p]) + cs[i];
        let s = axes[i];
        let k = model.dof_index[i];
        if sweep.is_prescribed(model, i) {
            let qdd = dof_value(model, i, u);
            let a = a_in + s * qdd;
            oa[i] = a;
            if j.kind != JointKind::Fixed {
                data.qdd[k] = qdd;
                data.tau[k] = s.dot(ias[i].mul_motion(a) + pas[i]);
            }
        } else {
            let qdd = d_inv[i] * (us[i] - a_in.dot(u_col[i]));
            oa[i] = a_in + s * qdd;
            data.qdd[k] = qdd;
            data.tau[k] = u[k];
        }
    }
}
