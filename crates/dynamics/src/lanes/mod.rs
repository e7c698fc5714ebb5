//! Forward dynamics of many states of one robot, four at a time in SIMD lanes.
//!
//! The same world-convention ABA as [`crate::aba`], written on four-lane types (structure of
//! arrays); the scalar path is the reference it is tested against. The base is fixed at the world
//! origin. On x86-64 CPUs with AVX2 and FMA the sweep runs in a build for them, chosen at run time.

mod simd;
mod step;

use crate::error::{DynamicsError, check_len};
use crate::model::{JointKind, Model};
use simd::{L, M3, S6, Sym6, V3};
pub use step::{damped_net_lanes, euler_step_lanes};

/// Number of robots stepped together.
pub const LANES: usize = 4;

/// Work space of [`aba_batch`] for one model (one per thread).
#[derive(Clone, Debug)]
pub struct BatchData {
    rot: Vec<M3>,
    trans: Vec<V3>,
    axis: Vec<S6>,
    v: Vec<S6>,
    c: Vec<S6>,
    ia: Vec<Sym6>,
    pa: Vec<S6>,
    u_col: Vec<S6>,
    d_inv: Vec<L>,
    u: Vec<L>,
    a: Vec<S6>,
    lanes_in: [Vec<L>; 3],
    qdd: Vec<L>,
    nv: usize,
    /// Per body, per lane: the joint placement in the parent (rotation, translation).
    rot0: Vec<M3>,
    trans0: Vec<V3>,
    /// Per body, per lane: mass, centre of mass and inertia about it, in the body frame.
    mass: Vec<L>,
    com: Vec<V3>,
    inertia: Vec<M3>,
    /// Per body, per lane: extra inertia on the joint's diagonal (implicit damping).
    armature: Vec<L>,
    gravity: V3,
}

impl BatchData {
    /// Allocates the work space for `model`.
    pub fn new(model: &Model) -> Self {
        let nb = model.n_bodies();
        let nv = model.nv();
        Self {
            rot: vec![M3::default(); nb],
            trans: vec![V3::ZERO; nb],
            axis: vec![S6::ZERO; nb],
            v: vec![S6::ZERO; nb],
            c: vec![S6::ZERO; nb],
            ia: vec![Sym6::default(); nb],
            pa: vec![S6::ZERO; nb],
            u_col: vec![S6::ZERO; nb],
            d_inv: vec![L::ZERO; nb],
            u: vec![L::ZERO; nb],
            a: vec![S6::ZERO; nb],
            lanes_in: [vec![L::ZERO; nv], vec![L::ZERO; nv], vec![L::ZERO; nv]],
            qdd: vec![L::ZERO; nv],
            nv,
            rot0: model.joints.iter().map(|j| M3::splat(j.placement.rot)).collect(),
            trans0: model.joints.iter().map(|j| V3::splat(j.placement.trans)).collect(),
            mass: model.inertias.iter().map(|b| L::splat(b.mass)).collect(),
            com: model.inertias.iter().map(|b| V3::splat(b.com)).collect(),
            inertia: model.inertias.iter().map(|b| M3::splat(b.inertia)).collect(),
            armature: vec![L::ZERO; nb],
            gravity: V3::splat(model.gravity),
        }
    }

    /// Loads four robots into the lanes: every one must have the structure of the model this
    /// work space was made for (joint kinds, parents); their placements, inertias and gravity
    /// may differ. Then [`aba_lanes`] computes all four at once.
    pub fn set_lanes(&mut self, structure: &Model, models: [&Model; LANES]) -> Result<(), DynamicsError> {
        let same = |m: &Model| {
            m.n_bodies() == structure.n_bodies()
                && m.nv() == structure.nv()
                && m.joints.iter().zip(&structure.joints).all(|(a, b)| a.kind == b.kind && a.parent == b.parent)
        };
        if self.nv != structure.nv() || self.v.len() != structure.n_bodies() || !models.iter().all(|m| same(m)) {
            return Err(DynamicsError::WrongData);
        }
        let lanes = |f: &dyn Fn(&Model) -> glam::DVec3| -> V3 { V3::from_lanes(models.map(f)) };
        for i in 0..structure.n_bodies() {
            self.rot0[i] = M3::from_lanes(models.map(|m| m.joints[i].placement.rot));
            self.trans0[i] = lanes(&|m| m.joints[i].placement.trans);
            self.mass[i] = L(models.map(|m| m.inertias[i].mass));
            self.com[i] = lanes(&|m| m.inertias[i].com);
            self.inertia[i] = M3::from_lanes(models.map(|m| m.inertias[i].inertia));
        }
        self.gravity = lanes(&|m| m.gravity);
        self.armature.fill(L::ZERO);
        Ok(())
    }

    /// Extra inertia on the diagonal of each degree of freedom, per lane (`armature[k][lane]`,
    /// kg·m² or kg): `h·damping` makes viscous damping implicit over a step `h`.
    pub fn set_armature(&mut self, structure: &Model, armature: &[[f64; LANES]]) -> Result<(), DynamicsError> {
        check_len("armature", armature.as_flattened(), LANES * structure.nv())?;
        for i in 0..structure.n_bodies() {
            self.armature[i] = structure.dof_of(i).map_or(L::ZERO, |k| L(armature[k]));
        }
        Ok(())
    }
}

/// Forward dynamics of the four robots loaded by [`BatchData::set_lanes`]: per degree of freedom
/// `k`, `q[k]`, `qd[k]`, `tau[k]` (net efforts) and the result `qdd[k]` hold one value per lane.
/// Lanes do not interact: a lane's result is the same whatever the other lanes hold.
pub fn aba_lanes(
    structure: &Model,
    data: &mut BatchData,
    q: &[[f64; LANES]],
    qd: &[[f64; LANES]],
    tau: &[[f64; LANES]],
    qdd: &mut [[f64; LANES]],
) -> Result<(), DynamicsError> {
    let n = structure.nv();
    if data.nv != n || data.v.len() != structure.n_bodies() {
        return Err(DynamicsError::WrongData);
    }
    for (what, s) in [("q", q), ("qd", qd), ("tau", tau)] {
        check_len(what, s.as_flattened(), LANES * n)?;
    }
    check_len("qdd", qdd.as_flattened(), LANES * n)?;
    for (dst, src) in data.lanes_in.iter_mut().zip([q, qd, tau]) {
        for (d, s) in dst.iter_mut().zip(src) {
            *d = L(*s);
        }
    }
    sweep(structure, data)?;
    for (out, x) in qdd.iter_mut().zip(&data.qdd) {
        *out = x.to_array();
    }
    Ok(())
}

/// Rigid-body forward dynamics of `rows` states of one robot on a fixed base: `q`, `qd`, `tau`
/// and `qdd` are row-major `rows × nv`. Equal to [`crate::aba`] row by row up to rounding.
pub fn aba_batch(
    model: &Model,
    data: &mut BatchData,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = model.nv();
    if data.nv != n || data.v.len() != model.n_bodies() {
        return Err(DynamicsError::WrongData);
    }
    let rows = q.len() / n.max(1);
    for (what, s) in [("q", q), ("qd", qd), ("tau", tau)] {
        check_len(what, s, rows * n)?;
    }
    check_len("qdd", qdd, rows * n)?;
    for first in (0..rows).step_by(LANES) {
        // Row starts of the four lanes; a short last chunk repeats its last row.
        let starts: [usize; LANES] = std::array::from_fn(|lane| (first + lane).min(rows - 1) * n);
        for (dst, src) in data.lanes_in.iter_mut().zip([q, qd, tau]) {
            let lanes = starts.map(|s| &src[s..s + n]);
            for (k, d) in dst.iter_mut().enumerate() {
                *d = L([lanes[0][k], lanes[1][k], lanes[2][k], lanes[3][k]]);
            }
        }
        sweep(model, data)?;
        for lane in 0..LANES.min(rows - first) {
            for k in 0..n {
                qdd[(first + lane) * n + k] = data.qdd[k].to_array()[lane];
            }
        }
    }
    Ok(())
}

fn sweep(model: &Model, data: &mut BatchData) -> Result<(), DynamicsError> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has the features the function is compiled for (checked just above).
        return unsafe { sweep_avx2(model, data) };
    }
    sweep_generic(model, data)
}

/// The sweep compiled for AVX2 + FMA: the lane operations inline into 256-bit instructions.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn sweep_avx2(model: &Model, data: &mut BatchData) -> Result<(), DynamicsError> {
    sweep_generic(model, data)
}

#[inline(always)]
fn sweep_generic(model: &Model, data: &mut BatchData) -> Result<(), DynamicsError> {
    forward_pass_1(model, data);
    backward_pass(model, data)?;
    forward_pass_2(model, data);
    Ok(())
}

#[inline(always)]
fn dof_lane(model: &Model, i: usize, x: &[L]) -> L {
    model.dof_of(i).map_or(L::ZERO, |k| x[k])
}

#[inline(always)]
fn joint_transform(model: &Model, d: &BatchData, i: usize, q: L) -> (M3, V3) {
    let (rot, trans) = (d.rot0[i], d.trans0[i]);
    match model.joints[i].kind {
        JointKind::Revolute => {
            let (s, c) = q.sin_cos();
            let [px, py, pz] = rot.c;
            (M3 { c: [px * c + py * s, py * c - px * s, pz] }, trans)
        }
        JointKind::Prismatic => (rot, trans + rot.c[2] * q),
        JointKind::Fixed => (rot, trans),
    }
}

#[inline(always)]
fn forward_pass_1(model: &Model, d: &mut BatchData) {
    let [q, qd, _] = &d.lanes_in;
    for (i, j) in model.joints.iter().enumerate() {
        let (rot, trans) = joint_transform(model, d, i, dof_lane(model, i, q));
        let (orot, otrans) = match j.parent {
            Some(p) => (d.rot[p].mul_mat(&rot), d.rot[p].mul_vec(trans) + d.trans[p]),
            None => (rot, trans),
        };
        let z = orot.c[2];
        let axis = match j.kind {
            JointKind::Revolute => S6 { ang: z, lin: otrans.cross(z) },
            JointKind::Prismatic => S6 { ang: V3::ZERO, lin: z },
            JointKind::Fixed => S6::ZERO,
        };
        let m = d.mass[i];
        let com = orot.mul_vec(d.com[i]) + otrans;
        let inertia = orot.mul_mat(&d.inertia[i]).mul_mat(&orot.transpose());
        let mc = com * m;
        let ia = Sym6 {
            aa: inertia + M3::diagonal(mc.dot(com)) - M3::outer(mc, com),
            al: M3::skew(mc),
            ll: M3::diagonal(m),
        };
        let sqd = axis.scale(dof_lane(model, i, qd));
        let v = j.parent.map_or(S6::ZERO, |p| d.v[p]) + sqd;
        d.rot[i] = orot;
        d.trans[i] = otrans;
        d.axis[i] = axis;
        d.v[i] = v;
        d.c[i] = v.cross_motion(sqd);
        d.pa[i] = v.cross_force(ia.mul(v));
        d.ia[i] = ia;
    }
}

#[inline(always)]
fn backward_pass(model: &Model, d: &mut BatchData) -> Result<(), DynamicsError> {
    let tau = &d.lanes_in[2];
    for i in (0..model.n_bodies()).rev() {
        let j = &model.joints[i];
        let (s, c) = (d.axis[i], d.c[i]);
        let mut pa = d.pa[i];
        let (head, tail) = d.ia.split_at_mut(i);
        let ia = &tail[0];
        if let Some(k) = model.dof_of(i) {
            let uc = ia.mul(s);
            let dd = s.dot(uc) + d.armature[i];
            if !dd.0.iter().all(|x| *x > 0.0 && *x < f64::INFINITY) {
                let bad = dd.0.into_iter().find(|x| !(*x > 0.0 && *x < f64::INFINITY)).unwrap_or(f64::NAN);
                return Err(DynamicsError::Singular { dof: k, value: bad });
            }
            let d_inv = dd.recip();
            let ui = tau[k] - s.dot(pa);
            d.u_col[i] = uc;
            d.d_inv[i] = d_inv;
            d.u[i] = ui;
            pa += ia.mul(c) + uc.scale((ui - c.dot(uc)) * d_inv);
            if let Some(p) = j.parent {
                head[p].add_assign(ia);
                head[p].sub_scaled_outer(uc, d_inv);
            }
        } else {
            pa += ia.mul(c);
            if let Some(p) = j.parent {
                head[p].add_assign(ia);
            }
        }
        if let Some(p) = j.parent {
            d.pa[p] += pa;
        }
    }
    Ok(())
}

/// Accelerations, and the joint accelerations into `qdd`.
#[inline(always)]
fn forward_pass_2(model: &Model, d: &mut BatchData) {
    let a0 = S6 { ang: V3::ZERO, lin: -d.gravity };
    for (i, j) in model.joints.iter().enumerate() {
        let a_in = j.parent.map_or(a0, |p| d.a[p]) + d.c[i];
        d.a[i] = match model.dof_of(i) {
            Some(k) => {
                let qdd = d.d_inv[i] * (d.u[i] - a_in.dot(d.u_col[i]));
                d.qdd[k] = qdd;
                a_in + d.axis[i].scale(qdd)
            }
            None => a_in,
        };
    }
}
