//! Analytic derivatives of the rigid-body inverse dynamics: `∂τ/∂q` and `∂τ/∂q̇` of [`rnea`]
//! (`∂τ/∂q̈` is the mass matrix, [`crate::crba`]), from one pass over the bodies and joint-space
//! products, in the spirit of Carpentier & Mansard (RSS 2018).
//!
//! Everything is in world coordinates (spatial vectors at the world origin). Moving `q_j` turns
//! the subtree of its body about its axis `S_j`: the subtree's inertias `I_k`, axes and the
//! velocities relative to the parent `λ` of `j` turn with it (`∂m = S_j × m`), while `v_λ` and
//! `a_λ` stay. So each body force of the subtree turns, `∂f_k = S_j ×* f_k`, up to what the
//! fixed `v_λ` and `a_λ` add: with `u = S_j × v_λ`, `∂v_k = S_j × v_k − u` and
//! `∂a_k = S_j × a_k − S_j × a_λ − u × (v_k − v_λ)`. Summed over a subtree with the composite
//! inertia `I_c = Σ I_k`, momentum `H = Σ I_k v_k` and `D = Σ (I_k [v_k×] + [v_k×]ᵀ I_k)`
//! (symmetric), the change of the subtree force of body `i` (a descendant of `j`) is
//! `S_j ×* F_i + D_i u + I_c,i (u × v_λ − S_j × a_λ) − u ×* H_i`; its first term does not change
//! `τ_i = S_i · F_i` (the axis `S_i` turns too), so `∂τ_i/∂q_j = ρ_i · u + κ_i · (u × v_λ −
//! S_j × a_λ) + w_i · u` with the per-joint `ρ_i = D_i S_i`, `κ_i = I_c,i S_i`,
//! `w_i = S_i ×* H_i`. For a joint `i` at or above `j`, `τ_i = S_i · F_i` sees the whole change
//! of `j`'s subtree force, `Φ_j`. Likewise in `q̇_j` (`∂v_k = S_j`, `∂a_k = S_j × v_k − 2u`):
//! `∂τ_i/∂q̇_j = −ρ_i · S_j − 2 κ_i · u − w_i · S_j` below `j`, `S_i · Ψ_j` at or above, with
//! `Ψ_j = −D_j S_j − 2 I_c,j u + S_j ×* H_j`. `O(n)` spatial-matrix products and `O(n²)` dot
//! products of 6-vectors per call, exact to rounding.

use crate::data::Data;
use crate::error::{DynamicsError, check_len};
use crate::inertia::SymMat6;
use crate::model::{JointKind, MAX_BODIES, Model};
use crate::rnea::rnea;
use crate::spatial::{Force, Motion};
use glam::{DMat3, DVec3};

/// The partial derivatives of [`rnea`] at `(q, qd, qdd)` (base motion and gravity as `rnea` has
/// them; passive forces not included): `dtau_dq` and `dtau_dqd`, each row-major `nv × nv` (row:
/// the effort, N·m or N; column: the variable, per rad or m, and per rad/s or m/s). Leaves
/// `rnea`'s results (`data.tau`, velocities, accelerations, subtree forces) in `data`, and the
/// mass matrix (`∂τ/∂q̈`, as [`crate::crba`] gives it) in `data.mass_matrix`, from the same
/// composite inertias (`M_ij = S_i · I_c,j S_j` for `i` at or above `j`); the articulated-body
/// work arrays of `data` are overwritten.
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
    let mut variation = [SymMat6::ZERO; MAX_BODIES];
    composites(model, data, &mut variation);
    let joints = JointTerms::new(model, data, &variation);
    let ancestors = ancestor_sets(model);
    for i in 0..n {
        let (bi, s_i) = (model.dof_body[i], joints.axis[i]);
        for j in 0..n {
            let bj = model.dof_body[j];
            let (dq, dqd) = if ancestors[bj] & (1 << bi) != 0 {
                // i at or above j: the whole change of j's subtree force.
                let m = s_i.dot(joints.kappa[j]);
                data.mass_matrix[i * n + j] = m;
                data.mass_matrix[j * n + i] = m;
                (s_i.dot(joints.phi[j]), s_i.dot(joints.psi[j]))
            } else if ancestors[bi] & (1 << bj) != 0 {
                // i below j: its own subtree's change, its axis turning with it.
                let (u, s_j) = (joints.u[j], joints.axis[j]);
                (
                    u.dot(joints.rho[i] + joints.w[i]) + joints.shift[j].dot(joints.kappa[i]),
                    -s_j.dot(joints.rho[i] + joints.w[i]) - 2.0 * u.dot(joints.kappa[i]),
                )
            } else {
                // Neither above the other (branches of a tree): no coupling at all.
                data.mass_matrix[i * n + j] = 0.0;
                (0.0, 0.0)
            };
            dtau_dq[i * n + j] = dq;
            dtau_dqd[i * n + j] = dqd;
        }
    }
    Ok(())
}

/// Per body, the set of its ancestors and itself (bit `k` for body `k`; bodies are numbered
/// parents first and `Model::new` bounds them at [`MAX_BODIES`] = 64).
fn ancestor_sets(model: &Model) -> [u64; MAX_BODIES] {
    let mut sets = [0u64; MAX_BODIES];
    for (i, j) in model.joints.iter().enumerate() {
        sets[i] = j.parent.map_or(0, |p| sets[p]) | (1 << i);
    }
    sets
}

/// World-frame quantities after [`rnea`], into `data`'s articulated-body arrays: per body its
/// axis (`axis`), velocity (`ov`) and acceleration (`oa`), and over its subtree the composite
/// inertia (`ia`), momentum (`u_col`) and force (`pa`); `variation` gets the composite
/// `D = Σ (I_k [v_k×] + [v_k×]ᵀ I_k)`.
fn composites(model: &Model, data: &mut Data, variation: &mut [SymMat6; MAX_BODIES]) {
    let nb = model.n_bodies();
    for (i, j) in model.joints.iter().enumerate() {
        let x = data.world_m_body[i];
        let v = x.act_motion(data.v[i]);
        data.axis[i] = x.act_motion(j.axis());
        data.ov[i] = v;
        data.oa[i] = x.act_motion(data.a[i]);
        data.pa[i] = x.act_force(data.f[i]);
        let inertia = model.body_inertia(i).transformed(&x).to_spatial();
        data.u_col[i] = inertia.mul_motion(v);
        variation[i] = velocity_variation(&inertia, v);
        data.ia[i] = inertia;
    }
    for i in (0..nb).rev() {
        if let Some(p) = model.joints[i].parent {
            let (ia, h, d) = (data.ia[i], data.u_col[i], variation[i]);
            data.ia[p].add_assign(&ia);
            data.u_col[p] += h;
            variation[p].add_assign(&d);
        }
    }
}

/// `I [v×] + [v×]ᵀ I` for a spatial inertia `I` (blocks `A`, `B`, `C`) and motion `v = (ω, v)`:
/// `[[Aω̂ − ω̂A + Bv̂ − v̂Bᵀ, Bω̂ − ω̂B − v̂C], [·, Cω̂ − ω̂C]]`.
fn velocity_variation(i: &SymMat6, v: Motion) -> SymMat6 {
    let (w, l) = (v.ang, v.lin);
    let (a, b, c) = (i.aa, i.al, i.ll);
    // A symmetric: ω̂A = −(Aω̂)ᵀ, so Aω̂ − ω̂A = Aω̂ + (Aω̂)ᵀ; likewise for C and for Bv̂ − v̂Bᵀ.
    let (aw, bl, cw) = (times_skew(a, w), times_skew(b, l), times_skew(c, w));
    let al = times_skew(b, w) - skew_times(w, b) - skew_times(l, c);
    SymMat6 { aa: aw + aw.transpose() + bl + bl.transpose(), al, ll: cw + cw.transpose() }
}

/// `m · [v×]`: row `r` of the product is row `r` of `m` crossed with `v`.
#[inline]
fn times_skew(m: DMat3, v: DVec3) -> DMat3 {
    let t = m.transpose();
    DMat3::from_cols(t.x_axis.cross(v), t.y_axis.cross(v), t.z_axis.cross(v)).transpose()
}

/// `[v×] · m`: column `c` of the product is `v` crossed with column `c` of `m`.
#[inline]
fn skew_times(v: DVec3, m: DMat3) -> DMat3 {
    DMat3::from_cols(v.cross(m.x_axis), v.cross(m.y_axis), v.cross(m.z_axis))
}

/// The per-joint vectors of the derivatives (indexed by degree of freedom; see the module
/// documentation): axis `S`, `u = S × v_λ`, `shift = u × v_λ − S × a_λ`, `ρ = D S`, `κ = I_c S`,
/// `w = S ×* H`, and the subtree force's changes `Φ` (in `q`) and `Ψ` (in `q̇`).
struct JointTerms {
    axis: [Motion; MAX_BODIES],
    u: [Motion; MAX_BODIES],
    shift: [Motion; MAX_BODIES],
    rho: [Force; MAX_BODIES],
    kappa: [Force; MAX_BODIES],
    w: [Force; MAX_BODIES],
    phi: [Force; MAX_BODIES],
    psi: [Force; MAX_BODIES],
}

impl JointTerms {
    fn new(model: &Model, data: &Data, variation: &[SymMat6; MAX_BODIES]) -> Self {
        let base = data.base.pose;
        let v0 = base.act_motion(data.base.velocity);
        let a0 = base.act_motion(crate::kinematics::base_acceleration_with_gravity(model, data));
        let zero = [Motion::ZERO; MAX_BODIES];
        let none = [Force::ZERO; MAX_BODIES];
        let mut t = Self { axis: zero, u: zero, shift: zero, rho: none, kappa: none, w: none, phi: none, psi: none };
        for (k, &b) in model.dof_body.iter().enumerate() {
            debug_assert_ne!(model.joints[b].kind, JointKind::Fixed);
            let (v_parent, a_parent) = model.joints[b].parent.map_or((v0, a0), |p| (data.ov[p], data.oa[p]));
            let (s, inertia, d, h) = (data.axis[b], &data.ia[b], &variation[b], data.u_col[b]);
            let u = s.cross_motion(v_parent);
            let shift = u.cross_motion(v_parent) - s.cross_motion(a_parent);
            let (rho, kappa, w) = (d.mul_motion(s), inertia.mul_motion(s), s.cross_force(h));
            t.axis[k] = s;
            t.u[k] = u;
            t.shift[k] = shift;
            t.rho[k] = rho;
            t.kappa[k] = kappa;
            t.w[k] = w;
            t.phi[k] = s.cross_force(data.pa[b]) + d.mul_motion(u) + inertia.mul_motion(shift) - u.cross_force(h);
            t.psi[k] = w - rho - inertia.mul_motion(u) * 2.0;
        }
        t
    }
}
