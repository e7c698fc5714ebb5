//! The three ABA passes on lanes, each lane's joint of its own kind and role (per-lane masks):
//! the world-convention ABA of [`crate::aba`]. Where lanes differ, every alternative a lane may
//! need is computed by the formula a uniform body uses and the lane's own is selected bit for bit,
//! so a lane's result does not depend on the other lanes, on how many there are, or on how many
//! absent bodies pad its chain.

use super::LaneData;
use super::simd::{L, Lanes, M3, Mask, Select, V3, Width};
use super::spatial::{S6, Sym6};
use crate::error::DynamicsError;

/// How one body's joint behaves in each lane.
#[derive(Clone, Copy, Debug)]
pub(super) struct BodyPlan<const W: usize> {
    /// The parent body (the same in every lane).
    pub(super) parent: Option<usize>,
    /// Row of the lane inputs (`q`, `qd`, `u`) and of `qdd` for this body, if it has one.
    pub(super) input: Option<usize>,
    /// The joint turns about its z axis.
    pub(super) revolute: Mask<W>,
    /// The joint slides along its z axis.
    pub(super) prismatic: Mask<W>,
    /// The joint responds to its effort (the others are prescribed, fixed or absent).
    pub(super) free: Mask<W>,
    /// The joint follows a prescribed acceleration (hybrid dynamics).
    pub(super) prescribed: Mask<W>,
    /// The body exists in the lane's robot (an absent one adds nothing to its parent).
    pub(super) present: Mask<W>,
}

#[inline(always)]
fn all<const W: usize>(m: &Mask<W>) -> bool {
    m.iter().all(|&x| x)
}

#[inline(always)]
fn any<const W: usize>(m: &Mask<W>) -> bool {
    m.iter().any(|&x| x)
}

/// `a` where `mask` holds, else `b`; no select when the mask is uniform.
#[inline(always)]
fn pick<const W: usize, T: Select<W>>(mask: &Mask<W>, a: impl FnOnce() -> T, b: T) -> T
where
    Lanes<W>: Width,
{
    if all(mask) {
        a()
    } else if any(mask) {
        T::select(mask, a(), b)
    } else {
        b
    }
}

#[inline(always)]
fn input<const W: usize>(plan: &BodyPlan<W>, x: &[L<W>]) -> L<W>
where
    Lanes<W>: Width,
{
    plan.input.map_or(L::ZERO, |k| x[k])
}

/// The joint's placement in its parent at `q`: rotation and translation.
#[inline(always)]
fn joint_transform<const W: usize>(plan: &BodyPlan<W>, rot: M3<W>, trans: V3<W>, q: L<W>) -> (M3<W>, V3<W>)
where
    Lanes<W>: Width,
{
    let trans = pick(&plan.prismatic, || trans + rot.c[2] * q, trans);
    let rot = pick(
        &plan.revolute,
        || {
            let (s, c) = q.sin_cos();
            let [px, py, pz] = rot.c;
            M3 { c: [px * c + py * s, py * c - px * s, pz] }
        },
        rot,
    );
    (rot, trans)
}

#[inline(always)]
pub(super) fn forward_pass_1<const W: usize>(d: &mut LaneData<W>)
where
    Lanes<W>: Width,
{
    let [q, qd, _] = &d.lanes_in;
    for (i, plan) in d.plan.iter().enumerate() {
        let (rot, trans) = joint_transform(plan, d.rot0[i], d.trans0[i], input(plan, q));
        let (orot, otrans) = match plan.parent {
            Some(p) => (d.rot[p].mul_mat(&rot), d.rot[p].mul_vec(trans) + d.trans[p]),
            None => (rot, trans),
        };
        let z = orot.c[2];
        let axis = pick(&plan.revolute, || S6 { ang: z, lin: otrans.cross(z) }, S6::ZERO);
        let axis = pick(&plan.prismatic, || S6 { ang: V3::ZERO, lin: z }, axis);
        let m = d.mass[i];
        let com = orot.mul_vec(d.com[i]) + otrans;
        let inertia = orot.mul_mat(&d.inertia[i]).mul_mat(&orot.transpose());
        let mc = com * m;
        let ia = Sym6 {
            aa: inertia + M3::diagonal(mc.dot(com)) - M3::outer(mc, com),
            al: M3::skew(mc),
            ll: M3::diagonal(m),
        };
        let sqd = axis.scale(input(plan, qd));
        let v = plan.parent.map_or(S6::ZERO, |p| d.v[p]) + sqd;
        d.rot[i] = orot;
        d.trans[i] = otrans;
        d.axis[i] = axis;
        d.v[i] = v;
        d.c[i] = v.cross_motion(sqd);
        d.pa[i] = v.cross_force(ia.mul(v));
        d.ia[i] = ia;
    }
}

/// Articulated inertias and bias forces, from the leaves to the base.
#[inline(always)]
pub(super) fn backward_pass<const W: usize>(d: &mut LaneData<W>) -> Result<(), DynamicsError>
where
    Lanes<W>: Width,
{
    for i in (0..d.plan.len()).rev() {
        let plan = d.plan[i];
        let (s, c, pa) = (d.axis[i], d.c[i], d.pa[i]);
        let u_in = input(&plan, &d.lanes_in[2]);
        let (head, tail) = d.ia.split_at_mut(i);
        let ia = tail[0];
        let parent_ia = plan.parent.map_or(Sym6::default(), |p| head[p]);
        let (mut pa_out, mut ia_out) = (pa, parent_ia);
        if any(&plan.free) {
            // The joint's own articulated inertia D; the reduced inertia goes to the parent.
            let uc = ia.mul(s);
            let dd = s.dot(uc) + d.armature[i];
            if let Some(bad) = (0..W).find(|&l| plan.free[l] && !(dd.0[l] > 0.0 && dd.0[l] < f64::INFINITY)) {
                return Err(DynamicsError::Singular { dof: plan.input.unwrap_or(i), value: dd.0[bad] });
            }
            let d_inv = pick(&plan.free, || dd.recip(), L::ZERO);
            let ui = u_in - s.dot(pa);
            d.u_col[i] = uc;
            d.d_inv[i] = d_inv;
            d.u[i] = ui;
            // (Ia − U·Uᵀ/D)·c + U·u/D, without forming the reduced inertia.
            pa_out = pick(&plan.free, || pa + (ia.mul(c) + uc.scale((ui - c.dot(uc)) * d_inv)), pa_out);
            let reduced = || {
                let mut r = parent_ia;
                r.add_assign(&ia);
                r.sub_scaled_outer(uc, d_inv);
                r
            };
            ia_out = pick(&plan.free, reduced, ia_out);
        }
        // Prescribed and fixed joints pass the whole inertia on.
        let rigid: Mask<W> = std::array::from_fn(|l| plan.present[l] && !plan.free[l]);
        if any(&rigid) {
            let acc = pick(&plan.prescribed, || c + s.scale(u_in), c);
            pa_out = pick(&rigid, || pa + ia.mul(acc), pa_out);
            let whole = || {
                let mut r = parent_ia;
                r.add_assign(&ia);
                r
            };
            ia_out = pick(&rigid, whole, ia_out);
        }
        if let Some(p) = plan.parent {
            head[p] = ia_out;
            let summed = d.pa[p] + pa_out;
            d.pa[p] = pick(&plan.present, || summed, d.pa[p]);
        }
    }
    Ok(())
}

/// Accelerations from the base to the leaves, and the joint accelerations into `qdd`.
#[inline(always)]
pub(super) fn forward_pass_2<const W: usize>(d: &mut LaneData<W>)
where
    Lanes<W>: Width,
{
    let a0 = S6 { ang: V3::ZERO, lin: -d.gravity };
    for (i, plan) in d.plan.iter().enumerate() {
        let a_in = plan.parent.map_or(a0, |p| d.a[p]) + d.c[i];
        let Some(k) = plan.input else {
            d.a[i] = a_in;
            continue;
        };
        let free_qdd = d.d_inv[i] * (d.u[i] - a_in.dot(d.u_col[i]));
        let qdd = pick(&plan.free, || free_qdd, pick(&plan.prescribed, || d.lanes_in[2][k], L::ZERO));
        d.qdd[k] = qdd;
        let moving: Mask<W> = std::array::from_fn(|l| plan.free[l] || plan.prescribed[l]);
        d.a[i] = pick(&moving, || a_in + d.axis[i].scale(qdd), a_in);
    }
}
