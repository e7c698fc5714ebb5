//! The three ABA passes on lanes, each lane's joint of its own kind and role (per-lane masks):
//! the world-convention ABA of [`crate::aba`]. Where lanes differ, every alternative a lane may
//! need is computed by the formula a uniform body uses and the lane's own is selected bit for bit,
//! so a lane's result does not depend on the other lanes, on how many there are, or on how many
//! absent bodies pad its chain.

use super::LaneData;
use super::simd::{L, Lanes, Mask, Select, Width};
use super::spatial::{S6, Sym6};
use super::vec3::{M3, V3};
use crate::error::DynamicsError;
use crate::model::JointKind;

/// How one body's joint behaves in each lane.
#[derive(Clone, Copy, Debug)]
pub(super) struct BodyPlan<const W: usize> {
    /// The parent body (the same in every lane).
    pub(super) parent: Option<usize>,
    /// Row of the lane inputs (`q`, `qd`, `u`) and of `qdd` for this body, if it has one.
    pub(super) input: Option<usize>,
    /// The joint turns about its z axis.
    revolute: Mask<W>,
    /// The joint slides along its z axis.
    prismatic: Mask<W>,
    /// The joint responds to its effort (the others are prescribed, fixed or absent).
    free: Mask<W>,
    /// The joint follows a prescribed acceleration (hybrid dynamics).
    prescribed: Mask<W>,
    /// The body exists in the lane's robot (an absent one adds nothing to its parent).
    present: Mask<W>,
    /// Present and not free: the whole inertia goes to the parent.
    rigid: Mask<W>,
    /// Free or prescribed: the joint's acceleration moves the body.
    moving: Mask<W>,
}

/// One lane of a [`BodyPlan`]: the joint's kind (`None`: no body in this lane) and role.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct LaneJoint {
    pub(super) kind: Option<JointKind>,
    /// The joint follows a prescribed acceleration instead of responding to its effort.
    pub(super) prescribed: bool,
}

impl<const W: usize> BodyPlan<W> {
    /// The plan of a body whose lane `l` holds `lanes[l]`.
    pub(super) fn new(parent: Option<usize>, input: Option<usize>, lanes: [LaneJoint; W]) -> Self {
        let none = Mask::new([false; W]);
        let empty = Self {
            parent,
            input,
            revolute: none,
            prismatic: none,
            free: none,
            prescribed: none,
            present: none,
            rigid: none,
            moving: none,
        };
        lanes.iter().enumerate().fold(empty, |plan, (l, &joint)| plan.with_lane(l, joint))
    }

    /// This plan with lane `l` holding `joint` (the other lanes unchanged).
    pub(super) fn with_lane(mut self, l: usize, joint: LaneJoint) -> Self {
        let present = joint.kind.is_some();
        let moving = joint.kind.is_some_and(|k| k != JointKind::Fixed);
        let free = moving && !joint.prescribed;
        self.revolute = self.revolute.with(l, joint.kind == Some(JointKind::Revolute));
        self.prismatic = self.prismatic.with(l, joint.kind == Some(JointKind::Prismatic));
        self.free = self.free.with(l, free);
        self.prescribed = self.prescribed.with(l, moving && joint.prescribed);
        self.present = self.present.with(l, present);
        self.rigid = self.rigid.with(l, present && !free);
        self.moving = self.moving.with(l, moving);
        self
    }
}

/// `$a` where `$mask` holds, else `$b`; no select (and `$a` not evaluated) when the mask is
/// uniform. A macro rather than a function of closures: closures are not compiled with the
/// caller's target features (AVX2) and are not inlined, which doubled the sweep's instructions.
macro_rules! pick {
    ($mask:expr, $a:expr, $b:expr) => {{
        let mask = $mask;
        if mask.all() {
            $a
        } else if mask.any() {
            Select::select(mask, $a, $b)
        } else {
            $b
        }
    }};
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
    let trans = pick!(&plan.prismatic, trans + rot.c[2] * q, trans);
    let rot = pick!(&plan.revolute, rotated(rot, q), rot);
    (rot, trans)
}

/// `rot` turned by `q` about its own z axis.
#[inline(always)]
fn rotated<const W: usize>(rot: M3<W>, q: L<W>) -> M3<W>
where
    Lanes<W>: Width,
{
    let (s, c) = q.sin_cos();
    let [px, py, pz] = rot.c;
    M3 { c: [px * c + py * s, py * c - px * s, pz] }
}

/// The joints' placements and axes and the bodies' rigid inertias (world frame) at the lane
/// inputs' `q`, from the base to the leaves: the part of the first forward pass that depends on
/// the positions alone. Each body's rigid inertia goes to `rigid` and starts its articulated one.
#[inline(always)]
pub(super) fn placements<const W: usize>(d: &mut LaneData<W>)
where
    Lanes<W>: Width,
{
    // Every per-body array re-sliced to the chain's length, so its index needs no bounds check.
    let n = d.plan.len();
    let q = &d.lanes_in[0];
    let (rot0, trans0, mass, com, inertia) = (&d.rot0[..n], &d.trans0[..n], &d.mass[..n], &d.com[..n], &d.inertia[..n]);
    let (rot, trans, axes) = (&mut d.rot[..n], &mut d.trans[..n], &mut d.axis[..n]);
    let (rigid, ias) = (&mut d.rigid[..n], &mut d.ia[..n]);
    for (i, plan) in d.plan.iter().enumerate() {
        let (jrot, jtrans) = joint_transform(plan, rot0[i], trans0[i], input(plan, q));
        let (orot, otrans) = match plan.parent {
            Some(p) => (rot[p].mul_mat(&jrot), rot[p].mul_vec(jtrans) + trans[p]),
            None => (jrot, jtrans),
        };
        let z = orot.c[2];
        let axis = pick!(&plan.revolute, S6 { ang: z, lin: otrans.cross(z) }, S6::ZERO);
        let axis = pick!(&plan.prismatic, S6 { ang: V3::ZERO, lin: z }, axis);
        let m = mass[i];
        let com = orot.mul_vec(com[i]) + otrans;
        let inertia = orot.mul_mat(&inertia[i]).mul_mat(&orot.transpose());
        let mc = com * m;
        let ia = Sym6 {
            aa: inertia + M3::diagonal(mc.dot(com)) - M3::outer(mc, com),
            al: M3::skew(mc),
            ll: M3::diagonal(m),
        };
        rot[i] = orot;
        trans[i] = otrans;
        axes[i] = axis;
        rigid[i] = ia;
        ias[i] = ia;
    }
}

/// The bodies' velocities, velocity-product accelerations `c` and bias forces `pA = v ×* I·v`
/// at the lane inputs' `qd`, from the base to the leaves (after [`placements`]).
#[inline(always)]
pub(super) fn velocities<const W: usize>(d: &mut LaneData<W>)
where
    Lanes<W>: Width,
{
    let n = d.plan.len();
    let (v, c, pa) = (&mut d.v[..n], &mut d.c[..n], &mut d.pa[..n]);
    let (qd, axes, rigid) = (&d.lanes_in[1], &d.axis[..n], &d.rigid[..n]);
    for (i, plan) in d.plan.iter().enumerate() {
        let sqd = axes[i].scale(input(plan, qd));
        let vi = plan.parent.map_or(S6::ZERO, |p| v[p]) + sqd;
        v[i] = vi;
        c[i] = vi.cross_motion(sqd);
        pa[i] = vi.cross_force(rigid[i].mul(vi));
    }
}

/// Articulated inertias from the leaves to the base (after [`placements`]): per body
/// `U = Ia·S` and `D⁻¹` of its free lanes. A free lane passes its parent the reduced inertia
/// `Ia − U·Uᵀ/D`, a prescribed or fixed one the whole `Ia`, an absent one nothing; uniform
/// bodies update the parent in place (no copy of the 6×6 inertias). A free lane whose `D` is
/// not positive and finite is [`DynamicsError::Singular`] if it is checked (`check_lanes`).
#[inline(always)]
pub(super) fn articulated_inertias<const W: usize>(d: &mut LaneData<W>) -> Result<(), DynamicsError>
where
    Lanes<W>: Width,
{
    // Every per-body array re-sliced to the chain's length, so its index needs no bounds check.
    let n = d.plan.len();
    let (plans, axes, armature, ias) = (&d.plan[..n], &d.axis[..n], &d.armature[..n], &mut d.ia[..n]);
    let (u_col, d_invs, checked) = (&mut d.u_col[..n], &mut d.d_inv[..n], d.checked);
    for i in (0..n).rev() {
        let plan = plans[i];
        let (head, tail) = ias.split_at_mut(i);
        let ia = &tail[0];
        let (mut uc, mut d_inv) = (S6::ZERO, L::ZERO);
        if plan.free.any() {
            // The joint's own articulated inertia D.
            uc = ia.mul(axes[i]);
            let dd = axes[i].dot(uc) + armature[i];
            let free = plan.free.lanes();
            for (l, dd) in dd.0.iter().enumerate() {
                if free[l] && checked[l] && !(*dd > 0.0 && *dd < f64::INFINITY) {
                    return Err(DynamicsError::Singular { dof: plan.input.unwrap_or(i), value: *dd });
                }
            }
            d_inv = pick!(&plan.free, dd.recip(), L::ZERO);
            u_col[i] = uc;
            d_invs[i] = d_inv;
        }
        if let Some(p) = plan.parent {
            pass_inertia(&mut head[p], ia, (&plan.free, &plan.rigid), uc, d_inv);
        }
    }
    Ok(())
}

/// Bias forces from the leaves to the base (after [`articulated_inertias`] and [`velocities`]):
/// each body's `pA` plus what its joint passes on under the lane inputs' efforts (or
/// prescribed accelerations), into its parent's; per free lane `u = τ − Sᵀ·pA`.
#[inline(always)]
pub(super) fn backward_pass<const W: usize>(d: &mut LaneData<W>)
where
    Lanes<W>: Width,
{
    // Every per-body array re-sliced to the chain's length, so its index needs no bounds check.
    let n = d.plan.len();
    let (plans, axes, cs, ias) = (&d.plan[..n], &d.axis[..n], &d.c[..n], &d.ia[..n]);
    let (u_col, d_invs, pas, us) = (&d.u_col[..n], &d.d_inv[..n], &mut d.pa[..n], &mut d.u[..n]);
    let efforts = &d.lanes_in[2];
    for i in (0..n).rev() {
        let plan = plans[i];
        let (s, c, pa, ia) = (axes[i], cs[i], pas[i], &ias[i]);
        let u_in = input(&plan, efforts);
        let mut pa_out = pa;
        if plan.free.any() {
            let (uc, d_inv) = (u_col[i], d_invs[i]);
            let ui = u_in - s.dot(pa);
            us[i] = ui;
            // (Ia − U·Uᵀ/D)·c + U·u/D, without forming the reduced inertia.
            pa_out = pick!(&plan.free, pa + (ia.mul(c) + uc.scale((ui - c.dot(uc)) * d_inv)), pa_out);
        }
        // Prescribed and fixed joints pass the whole inertia on.
        let rigid = plan.rigid;
        if rigid.any() {
            let acc = pick!(&plan.prescribed, c + s.scale(u_in), c);
            pa_out = pick!(&rigid, pa + ia.mul(acc), pa_out);
        }
        if let Some(p) = plan.parent {
            let summed = pas[p] + pa_out;
            pas[p] = pick!(&plan.present, summed, pas[p]);
        }
    }
}

/// [`backward_pass`] for impulses alone (after [`articulated_inertias`]): no velocities, so no
/// bias forces or `c`, and prescribed joints held (their input is not read). The forces each
/// body passes on are the impulses its free joints do not take up, `U·u/D`.
#[inline(always)]
pub(super) fn impulse_backward_pass<const W: usize>(d: &mut LaneData<W>)
where
    Lanes<W>: Width,
{
    // Every per-body array re-sliced to the chain's length, so its index needs no bounds check.
    let n = d.plan.len();
    let (plans, axes, u_col, d_invs) = (&d.plan[..n], &d.axis[..n], &d.u_col[..n], &d.d_inv[..n]);
    let (pas, us) = (&mut d.pa[..n], &mut d.u[..n]);
    pas.fill(S6::ZERO);
    let impulses = &d.lanes_in[2];
    for i in (0..n).rev() {
        let plan = plans[i];
        let pa = pas[i];
        let mut pa_out = pa;
        if plan.free.any() {
            let ui = input(&plan, impulses) - axes[i].dot(pa);
            us[i] = ui;
            pa_out = pick!(&plan.free, pa + u_col[i].scale(ui * d_invs[i]), pa);
        }
        if let Some(p) = plan.parent {
            let summed = pas[p] + pa_out;
            pas[p] = pick!(&plan.present, summed, pas[p]);
        }
    }
}

/// Adds a body's articulated inertia `ia` to its parent's, `parent`: reduced by `U·Uᵀ·d_inv` in
/// the `free` lanes, whole in the `rigid` ones, nothing in the others (absent bodies).
#[inline(always)]
fn pass_inertia<const W: usize>(
    parent: &mut Sym6<W>,
    ia: &Sym6<W>,
    (free, rigid): (&Mask<W>, &Mask<W>),
    uc: S6<W>,
    d_inv: L<W>,
) where
    Lanes<W>: Width,
{
    if free.all() {
        parent.add_assign(ia);
        parent.sub_scaled_outer(uc, d_inv);
    } else if rigid.all() {
        parent.add_assign(ia);
    } else {
        let mut out = *parent;
        if free.any() {
            let mut reduced = *parent;
            reduced.add_assign(ia);
            reduced.sub_scaled_outer(uc, d_inv);
            out = Select::select(free, reduced, out);
        }
        if rigid.any() {
            let mut whole = *parent;
            whole.add_assign(ia);
            out = Select::select(rigid, whole, out);
        }
        *parent = out;
    }
}

/// Accelerations from the base to the leaves, and the joint accelerations into `qdd`; with
/// `bias` the base accelerates against gravity and each body by its `c`, without (impulses
/// alone) neither, and prescribed joints are held.
#[inline(always)]
pub(super) fn accelerations<const W: usize>(d: &mut LaneData<W>, bias: bool)
where
    Lanes<W>: Width,
{
    let a0 = if bias { S6 { ang: V3::ZERO, lin: -d.gravity } } else { S6::ZERO };
    // Every per-body array re-sliced to the chain's length, so its index needs no bounds check.
    let n = d.plan.len();
    let (cs, axes, u_col, d_inv, u) = (&d.c[..n], &d.axis[..n], &d.u_col[..n], &d.d_inv[..n], &d.u[..n]);
    let (a, prescribed_qdd) = (&mut d.a[..n], &d.lanes_in[2]);
    for (i, plan) in d.plan.iter().enumerate() {
        let a_parent = plan.parent.map_or(a0, |p| a[p]);
        let a_in = if bias { a_parent + cs[i] } else { a_parent };
        let Some(k) = plan.input else {
            a[i] = a_in;
            continue;
        };
        let free_qdd = d_inv[i] * (u[i] - a_in.dot(u_col[i]));
        let held = if bias { prescribed_qdd[k] } else { L::ZERO };
        let qdd = pick!(&plan.free, free_qdd, pick!(&plan.prescribed, held, L::ZERO));
        d.qdd[k] = qdd;
        a[i] = pick!(&plan.moving, a_in + axes[i].scale(qdd), a_in);
    }
}
