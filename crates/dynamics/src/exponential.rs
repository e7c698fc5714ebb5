//! The exponential integrator: viscous damping integrated exactly, the rest to fourth order.
//!
//! The free joints obey `qdd = A·qd + G(t, q, qd)` with `A = −M_ff⁻¹·B` (`M_ff` the mass matrix
//! of the free joints, `B` their diagonal damping) and `G` everything else (efforts, gravity,
//! Coriolis, the prescribed joints, and the change of `A` with `q`). Over a step of length `h`
//! the linear part is solved exactly and `G` is interpolated by the four stages of Cox &
//! Matthews' ETDRK4 (J. Comput. Phys. 176, 2002), with `q' = qd` carried along exactly. With
//! `τ = h/2` and `F_τ(q, qd; g) = (q + τ·φ1(τA)·qd + τ²·φ2(τA)·g, e^{τA}·qd + τ·φ1(τA)·g)` the
//! exact flow over `τ` under a constant `g`:
//!
//! ```text
//! a = F_τ(q, qd; G_n)      b = F_τ(q, qd; G_a)      c = F_τ(a; 2·G_b − G_n)
//! G(s) ≈ G_n + s·c1 + s²/2·c2 through (0, G_n), (τ, (G_a + G_b)/2), (h, G_c)
//! qd' = e^{hA}·qd + h·φ1·G_n + h²·φ2·c1 + h³·φ3·c2
//! q'  = q + h·φ1·qd + h²·φ2·G_n + h³·φ3·c1 + h⁴·φ4·c2          (φ_k = φ_k(hA))
//! ```
//!
//! with `G_x = G(t_x, q_x, qd_x)` and `φ_k(z) = Σ_j z^j/(j + k)!`. Damping as stiff as
//! `h·b/I ≫ 1` is then both stable and accurate: the error depends on how fast `G` changes, not
//! on `b/I`; a `G` that depends on time only (a known input) is integrated exactly up to its
//! quadratic interpolation, so the recorded `qdd = A·qd + G` — a small difference of large terms
//! under stiff damping — keeps its accuracy too (a second-order scheme loses one order there).
//! `A` is frozen at the start of each call to [`crate::advance`] (one control step):
//! `A = −L⁻ᵀ·V·Λ·Vᵀ·Lᵀ` from the Cholesky factor `M_ff = L·Lᵀ` and the eigen-decomposition of
//! the symmetric `L⁻¹·B·L⁻ᵀ = V·Λ·Vᵀ`, so every `φ_k(hA)` is a diagonal in the modal coordinates.
//! Without damping the scheme is the classical fourth-order Runge–Kutta method.

use crate::error::DynamicsError;
use crate::model::{Actuation, JointKind, Model};
use nalgebra::{SMatrix, SymmetricEigen};

/// Most degrees of freedom the exponential integrator handles (its decomposition lives on the
/// stack).
pub const MAX_DOF: usize = 8;
const N: usize = MAX_DOF;
// The errors of this crate that name the limit spell it out ("at most 8"): they are `&'static str`.
const _: () = assert!(MAX_DOF == 8, "update the messages that say \"at most 8\"");

/// `(e^z, φ1(z), φ2(z), φ3(z), φ4(z))` for `z <= 0`, accurate to rounding (series near 0).
pub fn phi_functions(z: f64) -> [f64; 5] {
    if z.abs() < 1.0 {
        // φ4(z) = Σ_j z^j/(j+4)! to j = 17 (truncation below 1e-21 for |z| < 1), by Horner;
        // then down by φ_k = z·φ_{k+1} + 1/k!, which is stable for |z| < 1 (the closed forms
        // below lose digits to cancellation there).
        let mut p4 = 0.0;
        for j in (0..18).rev() {
            p4 = p4 * z + 1.0 / factorial(j + 4);
        }
        let p3 = z * p4 + 1.0 / 6.0;
        let p2 = z * p3 + 0.5;
        let p1 = z * p2 + 1.0;
        return [z * p1 + 1.0, p1, p2, p3, p4];
    }
    let e = z.exp();
    let p1 = (e - 1.0) / z;
    let p2 = (p1 - 1.0) / z;
    let p3 = (p2 - 0.5) / z;
    let p4 = (p3 - 1.0 / 6.0) / z;
    [e, p1, p2, p3, p4]
}

fn factorial(k: usize) -> f64 {
    (1..=k).map(|i| i as f64).product()
}

/// The ETDRK4 weights of one mode `qdd = −λ·qd + g` for a step `h`: every update of the scheme
/// is a combination of the mode's velocity and its `g` at the stages with these weights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeWeights {
    /// `(e, τ·φ1, τ²·φ2)` of `z = −τλ`, `τ = h/2`: the flow over half a step.
    half: [f64; 3],
    /// `(e, h·φ1, h·φ2, h·φ3)` of `z = −hλ`: the velocity update of the step.
    velocity: [f64; 4],
    /// `(h·φ1, h²·φ2, h²·φ3, h²·φ4)` of `z = −hλ`: the position update of the step.
    position: [f64; 4],
}

impl Default for ModeWeights {
    fn default() -> Self {
        Self::new(0.0, 0.0)
    }
}

impl ModeWeights {
    /// Weights for damping rate `rate` (λ, 1/s, ≥ 0) and step `h` (s).
    pub fn new(rate: f64, h: f64) -> Self {
        let tau = 0.5 * h;
        let [e, p1, p2, ..] = phi_functions(-tau * rate);
        let [fe, f1, f2, f3, f4] = phi_functions(-h * rate);
        let hh = h * h;
        Self {
            half: [e, tau * p1, tau * tau * p2],
            velocity: [fe, h * f1, h * f2, h * f3],
            position: [h * f1, hh * f2, hh * f3, hh * f4],
        }
    }

    /// The flow over half a step from velocity `qd` under a constant `g`: `(Δq, qd')`.
    pub fn half_step(&self, qd: f64, g: f64) -> (f64, f64) {
        let [e, w1, w2] = self.half;
        (w1 * qd + w2 * g, e * qd + w1 * g)
    }

    /// The step's end from velocity `qd` at its start and `g` at the four stages
    /// `[G_n, G_a, G_b, G_c]`: `(Δq, qd')`.
    pub fn full_step(&self, qd: f64, g: [f64; 4]) -> (f64, f64) {
        let mid = 0.5 * (g[1] + g[2]);
        // h·c1 and h²·c2 of the quadratic through (0, G_n), (h/2, mid), (h, G_c).
        let c1 = -3.0 * g[0] + 4.0 * mid - g[3];
        let c2 = 4.0 * (g[0] - 2.0 * mid + g[3]);
        let [e, v1, v2, v3] = self.velocity;
        let [p1, p2, p3, p4] = self.position;
        (p1 * qd + p2 * g[0] + p3 * c1 + p4 * c2, e * qd + v1 * g[0] + v2 * c1 + v3 * c2)
    }
}

fn is_free(model: &Model, dof: usize) -> bool {
    let j = model.joint_of_dof(dof);
    j.kind != JointKind::Fixed && j.actuation == Actuation::Effort
}

/// True when degree of freedom `dof` is free and damped.
fn is_damped(model: &Model, dof: usize) -> bool {
    is_free(model, dof) && model.joint_of_dof(dof).damping > 0.0
}

/// The frozen damping operator in modal coordinates: `x = T·y`, `y = T⁻¹·x`, `A = −T·Λ·T⁻¹`,
/// `n × n` blocks of row-major arrays (`n` the degrees of freedom).
#[derive(Clone, Debug)]
pub(crate) struct Modes {
    n: usize,
    /// `T` by columns (`from_modal[c][r] = T[r][c]`: a product with it sums all rows at once).
    from_modal: [[f64; N]; N],
    /// `T⁻¹` by columns.
    to_modal: [[f64; N]; N],
    rates: [f64; N],
    /// The weights of each mode for the step `h` they were made for.
    weights: [ModeWeights; N],
    h: f64,
    /// True when no free joint is damped: `A = 0`, the transforms are skipped.
    undamped: bool,
}

impl Default for Modes {
    fn default() -> Self {
        Self {
            n: 0,
            from_modal: [[0.0; N]; N],
            to_modal: [[0.0; N]; N],
            rates: [0.0; N],
            weights: [ModeWeights::default(); N],
            h: f64::NAN,
            undamped: true,
        }
    }
}

/// `(T, T⁻¹, Λ)` of `M⁻¹·B` for the `K × K` mass matrix `m` (row-major) and diagonal damping `b`
/// into `modes` (a macro: nalgebra's decompositions need a concrete size).
macro_rules! decompose {
    ($k:literal, $m:expr, $b:expr, $modes:expr) => {{
        type Sq = SMatrix<f64, $k, $k>;
        let (m, b, modes): (&[f64], &[f64], &mut Modes) = ($m, $b, $modes);
        let singular = DynamicsError::Singular { dof: 0, value: 0.0 };
        let l = Sq::from_fn(|r, c| m[r * $k + c]).cholesky().ok_or(singular.clone())?.l();
        let l_inv = l.solve_lower_triangular(&Sq::identity()).ok_or(singular)?;
        let s = l_inv * Sq::from_fn(|r, c| if r == c { b[r] } else { 0.0 }) * l_inv.transpose();
        let eigen = SymmetricEigen::new((s + s.transpose()) * 0.5);
        let from = l_inv.transpose() * eigen.eigenvectors;
        let to = eigen.eigenvectors.transpose() * l.transpose();
        for r in 0..$k {
            for c in 0..$k {
                modes.from_modal[c][r] = from[(r, c)];
                modes.to_modal[c][r] = to[(r, c)];
            }
            modes.rates[r] = eigen.eigenvalues[r].max(0.0);
        }
        Ok(())
    }};
}

/// The product of the matrix with columns `columns[..n]` (row `r` of column `c` at
/// `columns[c][r]`) and `x` (its first `n` entries): each row's sum starts at −0.0 and adds its
/// products in column order, as `Iterator::sum` of the row would, so the bits are the row sums'
/// — but all rows at once, a loop over whole columns the compiler vectorises. Rows past `n` are
/// whatever the columns hold there.
#[inline(always)]
fn columns_times(columns: &[[f64; N]; N], n: usize, x: &[f64]) -> [f64; N] {
    let mut sum = [-0.0; N];
    for (column, &v) in columns[..n].iter().zip(x) {
        for (s, t) in sum.iter_mut().zip(column) {
            *s += t * v;
        }
    }
    sum
}

impl Modes {
    /// Starts the decomposition for `model`: returns whether it needs the mass matrix (some
    /// free joint is damped); if not, `A = 0` and the modes are ready.
    pub(crate) fn begin(&mut self, model: &Model) -> Result<bool, DynamicsError> {
        let n = model.nv();
        if n > N {
            return Err(DynamicsError::BadOption("the exponential integrator handles at most 8 degrees of freedom"));
        }
        self.n = n;
        self.undamped = !(0..n).any(|k| is_damped(model, k));
        self.h = f64::NAN;
        if self.undamped {
            self.rates = [0.0; N];
        }
        Ok(!self.undamped)
    }

    /// Decomposes `A = −M_ff⁻¹·B` from the `n × n` mass matrix `mass` (row-major, at the state
    /// the step starts from) after [`Modes::begin`] asked for it.
    pub(crate) fn decompose(&mut self, model: &Model, mass: &[f64]) -> Result<(), DynamicsError> {
        let n = self.n;
        // The free block of M, the identity on the other joints (decoupled undamped modes).
        let mut m = [0.0; N * N];
        for r in 0..n {
            for c in 0..n {
                let inside = is_free(model, r) && is_free(model, c);
                m[r * n + c] = if inside { mass[r * n + c] } else { f64::from(u8::from(r == c)) };
            }
        }
        let b: [f64; N] =
            std::array::from_fn(|k| if k < n && is_damped(model, k) { model.joint_of_dof(k).damping } else { 0.0 });
        match n {
            1 => decompose!(1, &m, &b, self),
            2 => decompose!(2, &m, &b, self),
            3 => decompose!(3, &m, &b, self),
            4 => decompose!(4, &m, &b, self),
            5 => decompose!(5, &m, &b, self),
            6 => decompose!(6, &m, &b, self),
            7 => decompose!(7, &m, &b, self),
            _ => decompose!(8, &m, &b, self),
        }
    }

    /// The weights for step `h` (recomputed only when `h` changes).
    pub(crate) fn prepare(&mut self, h: f64) {
        if self.h != h {
            for (w, &lambda) in self.weights[..self.n].iter_mut().zip(&self.rates) {
                *w = ModeWeights::new(lambda, h);
            }
            self.h = h;
        }
    }

    /// `T⁻¹·x` (`x` of length n; the entries past n are zero, of either sign, when the modes
    /// were fitted afresh).
    fn modal(&self, x: &[f64]) -> [f64; N] {
        let mut y = [0.0; N];
        if self.undamped {
            y[..x.len()].copy_from_slice(x);
            return y;
        }
        columns_times(&self.to_modal, self.n, x)
    }

    /// `out = T·y` (`out` of length n), plus `base` when given.
    fn physical(&self, y: &[f64; N], base: Option<&[f64]>, out: &mut [f64]) {
        let x = if self.undamped { *y } else { columns_times(&self.from_modal, self.n, y) };
        for (r, o) in out.iter_mut().enumerate() {
            *o = x[r] + base.map_or(0.0, |b| b[r]);
        }
    }

    /// `G = qdd − A·qd` in modal coordinates from the modal velocity `y_qd` (only the damped
    /// modes count, which the prescribed joints that a stage may overwrite are not part of).
    fn modal_g(&self, qdd: &[f64], y_qd: &[f64; N]) -> [f64; N] {
        let mut g = self.modal(qdd);
        for ((g, v), lambda) in g.iter_mut().zip(y_qd).zip(&self.rates) {
            *g += lambda * v;
        }
        g
    }

    /// The state after half a step from `(q, y_qd)` under the constant modal `y_g`: `q_out`,
    /// `qd_out`, and the modal velocity.
    fn half_flow(&self, q: &[f64], y_qd: &[f64; N], y_g: &[f64; N], q_out: &mut [f64], qd_out: &mut [f64]) -> [f64; N] {
        let (mut dq, mut v) = ([0.0; N], [0.0; N]);
        for r in 0..self.n {
            (dq[r], v[r]) = self.weights[r].half_step(y_qd[r], y_g[r]);
        }
        self.physical(&dq, Some(q), q_out);
        self.physical(&v, None, qd_out);
        v
    }
}

/// The state of one exponential step: `(q, qd)` in, `(q', qd')` out, given the accelerations
/// `accel(q, qd, s, out)` at time `t + s·h` (the stage's prescribed entries of `q`, `qd` may be
/// overwritten). Nothing is allocated (at most [`MAX_DOF`] degrees of freedom).
pub(crate) fn exponential_update(
    modes: &mut Modes,
    h: f64,
    q: &mut [f64],
    qd: &mut [f64],
    mut accel: impl FnMut(&mut [f64], &mut [f64], f64, &mut [f64]) -> Result<(), DynamicsError>,
) -> Result<(), DynamicsError> {
    let n = q.len();
    let (mut q_in, mut qd_in) = ([[0.0; N]], [[0.0; N]]);
    q_in[0][..n].copy_from_slice(q);
    qd_in[0][..n].copy_from_slice(qd);
    modes.prepare(h);
    exponential_update_lanes([&*modes], h, &mut q_in, &mut qd_in, |q, qd, s, out| {
        accel(&mut q[0][..n], &mut qd[0][..n], s, &mut out[0][..n])
    })?;
    q.copy_from_slice(&q_in[0][..n]);
    qd.copy_from_slice(&qd_in[0][..n]);
    Ok(())
}

/// [`exponential_update`] of `W` robots at once, each with its own modes, prepared for `h`
/// ([`Modes::prepare`]; lane `l` has `modes[l].n` degrees of freedom, its entries past them
/// ignored): `accel(q, qd, s, out)` gives every lane's accelerations at once, so that a stage is
/// one sweep of the lane kernels. Each lane computes exactly what [`exponential_update`] does for
/// it alone.
pub(crate) fn exponential_update_lanes<const W: usize>(
    modes: [&Modes; W],
    h: f64,
    q: &mut [[f64; N]; W],
    qd: &mut [[f64; N]; W],
    mut accel: impl FnMut(&mut [[f64; N]; W], &mut [[f64; N]; W], f64, &mut [[f64; N]; W]) -> Result<(), DynamicsError>,
) -> Result<(), DynamicsError> {
    debug_assert!(modes.iter().all(|m| m.n == 0 || m.h == h), "modes prepared for the step");
    let mut acc = [[0.0; N]; W];
    let (mut v_n, mut g_n) = ([[0.0; N]; W], [[0.0; N]; W]);
    // Stage n, at the start.
    accel(q, qd, 0.0, &mut acc)?;
    for l in 0..W {
        let n = modes[l].n;
        v_n[l] = modes[l].modal(&qd[l][..n]);
        g_n[l] = modes[l].modal_g(&acc[l][..n], &v_n[l]);
    }
    // Stage a: half a step under G_n.
    let (mut q_a, mut qd_a, mut v_a, mut g_a) = ([[0.0; N]; W], [[0.0; N]; W], [[0.0; N]; W], [[0.0; N]; W]);
    for l in 0..W {
        let n = modes[l].n;
        v_a[l] = modes[l].half_flow(&q[l][..n], &v_n[l], &g_n[l], &mut q_a[l][..n], &mut qd_a[l][..n]);
    }
    accel(&mut q_a, &mut qd_a, 0.5, &mut acc)?;
    for l in 0..W {
        g_a[l] = modes[l].modal_g(&acc[l][..modes[l].n], &v_a[l]);
    }
    // Stage b: half a step from the start under G_a.
    let (mut q_b, mut qd_b, mut v_b, mut g_b) = ([[0.0; N]; W], [[0.0; N]; W], [[0.0; N]; W], [[0.0; N]; W]);
    for l in 0..W {
        let n = modes[l].n;
        v_b[l] = modes[l].half_flow(&q[l][..n], &v_n[l], &g_a[l], &mut q_b[l][..n], &mut qd_b[l][..n]);
    }
    accel(&mut q_b, &mut qd_b, 0.5, &mut acc)?;
    for l in 0..W {
        g_b[l] = modes[l].modal_g(&acc[l][..modes[l].n], &v_b[l]);
    }
    // Stage c: half a step from a under 2·G_b − G_n.
    let (mut q_c, mut qd_c, mut v_c, mut g_c) = ([[0.0; N]; W], [[0.0; N]; W], [[0.0; N]; W], [[0.0; N]; W]);
    for l in 0..W {
        let n = modes[l].n;
        let g_ab: [f64; N] = std::array::from_fn(|r| 2.0 * g_b[l][r] - g_n[l][r]);
        v_c[l] = modes[l].half_flow(&q_a[l][..n], &v_a[l], &g_ab, &mut q_c[l][..n], &mut qd_c[l][..n]);
    }
    accel(&mut q_c, &mut qd_c, 1.0, &mut acc)?;
    for l in 0..W {
        g_c[l] = modes[l].modal_g(&acc[l][..modes[l].n], &v_c[l]);
    }
    // The step's end.
    for l in 0..W {
        let m = &modes[l];
        let (mut dq, mut v) = ([0.0; N], [0.0; N]);
        for r in 0..m.n {
            (dq[r], v[r]) = m.weights[r].full_step(v_n[l][r], [g_n[l][r], g_a[l][r], g_b[l][r], g_c[l][r]]);
        }
        let q_start = q[l];
        m.physical(&dq, Some(&q_start[..m.n]), &mut q[l][..m.n]);
        m.physical(&v, None, &mut qd[l][..m.n]);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::phi_functions;

    /// φ_k(z) by 40 terms of its series (exact to rounding for |z| <= 3).
    fn series(z: f64, k: usize) -> f64 {
        let mut term = 1.0 / (1..=k).map(|i| i as f64).product::<f64>();
        let mut sum = 0.0;
        for j in 0..40 {
            sum += term;
            term *= z / (j + k + 1) as f64;
        }
        sum
    }

    #[test]
    fn phi_functions_match_their_definitions_on_both_sides_of_the_switch() {
        for &z in &[-1e-8, -0.01, -0.5, -0.9999, -1.0001, -3.0] {
            let got = phi_functions(z);
            for (k, g) in got.iter().enumerate() {
                let want = series(z, k);
                assert!((g - want).abs() <= 4e-15 * want.abs(), "φ{k}({z}) = {g}, series {want}");
            }
        }
        let z: f64 = -40.0;
        let [e, p1, p2, p3, p4] = phi_functions(z);
        assert_eq!(e, z.exp());
        assert!((p1 - (e - 1.0) / z).abs() < 1e-16 && (p2 - (e - 1.0 - z) / (z * z)).abs() < 1e-16);
        assert!((p3 - (e - 1.0 - z - z * z / 2.0) / (z * z * z)).abs() < 1e-16);
        assert!((p4 - (e - 1.0 - z - z * z / 2.0 - z * z * z / 6.0) / (z * z * z * z)).abs() < 1e-16);
        assert_eq!(phi_functions(0.0), [1.0, 1.0, 0.5, 1.0 / 6.0, 1.0 / 24.0]);
    }
}
