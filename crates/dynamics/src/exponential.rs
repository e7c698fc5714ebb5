//! The exponential integrator: viscous damping integrated exactly, the rest to second order.
//!
//! The free joints obey `qdd = A·qd + G(t, q, qd)` with `A = −M_ff⁻¹·B` (`M_ff` the mass matrix
//! of the free joints, `B` their diagonal damping) and `G` everything else (efforts, gravity,
//! Coriolis, the prescribed joints, and the change of `A` with `q`). Over a step of length `h`
//! the linear part is solved exactly and `G` is interpolated linearly between the start and a
//! predicted end (Cox & Matthews' ETD2RK, with `q' = qd` carried along exactly):
//!
//! ```text
//! qd_a = e^{hA}·qd + h·φ1(hA)·G_n            q_a = q + h·φ1(hA)·qd + h²·φ2(hA)·G_n
//! qd'  = qd_a + h·φ2(hA)·(G_a − G_n)          q'  = q_a + h²·φ3(hA)·(G_a − G_n)
//! ```
//!
//! with `G_a = G(t + h, q_a, qd_a)` and `φ_k(z) = Σ_j z^j/(j + k)!`. Damping as stiff as
//! `h·b/I ≫ 1` is then both stable and accurate: the error depends on how fast `G` changes, not
//! on `b/I`. `A` is frozen at the start of each call to [`crate::advance`] (one control step):
//! `A = −L⁻ᵀ·V·Λ·Vᵀ·Lᵀ` from the Cholesky factor `M_ff = L·Lᵀ` and the eigen-decomposition of
//! the symmetric `L⁻¹·B·L⁻ᵀ = V·Λ·Vᵀ`, so every `φ_k(hA)` is a diagonal in the modal coordinates.
//! Without damping the scheme is Heun's second-order Runge–Kutta.

use crate::crba::{cholesky_in_place, crba};
use crate::data::Data;
use crate::error::DynamicsError;
use crate::model::{Actuation, JointKind, Model};
use nalgebra::{SMatrix, SymmetricEigen};

/// Most degrees of freedom the exponential integrator handles (the decomposition is padded to it
/// with decoupled undamped modes, so it lives on the stack).
pub const MAX_DOF: usize = 8;
const N: usize = MAX_DOF;
type Mat = SMatrix<f64, N, N>;

/// The frozen damping operator in modal coordinates: `x = T·y`, `y = T⁻¹·x`, `A = −T·Λ·T⁻¹`.
#[derive(Clone, Debug)]
pub(crate) struct Modes {
    from_modal: Mat,
    to_modal: Mat,
    rates: [f64; N],
    /// `(e^{−hλ}, φ1, φ2, φ3)` of `−hλ` per mode, for the step `h` they were made for.
    phi: [[f64; 4]; N],
    h: f64,
    /// True when no free joint is damped: `A = 0`, the transforms are skipped.
    undamped: bool,
}

impl Default for Modes {
    fn default() -> Self {
        Self {
            from_modal: Mat::identity(),
            to_modal: Mat::identity(),
            rates: [0.0; N],
            phi: [[1.0, 1.0, 0.5, 1.0 / 6.0]; N],
            h: 0.0,
            undamped: true,
        }
    }
}

/// `(e^z, φ1(z), φ2(z), φ3(z))` for `z <= 0`, accurate to rounding (series near 0).
pub fn phi_functions(z: f64) -> [f64; 4] {
    if z.abs() < 1.0 {
        // φ_k(z) = Σ_j z^j/(j+k)!, to j = 19 (truncation below 1e-18 for |z| < 1; the closed
        // forms below lose digits to cancellation there).
        let mut out = [0.0; 4];
        for (k, o) in out.iter_mut().enumerate() {
            let (mut term, mut sum) = (1.0 / factorial(k), 0.0);
            for j in 0..20 {
                sum += term;
                term *= z / (j + k + 1) as f64;
            }
            *o = sum;
        }
        return out;
    }
    let e = z.exp();
    let p1 = (e - 1.0) / z;
    let p2 = (p1 - 1.0) / z;
    let p3 = (p2 - 0.5) / z;
    [e, p1, p2, p3]
}

fn factorial(k: usize) -> f64 {
    (1..=k).map(|i| i as f64).product()
}

fn is_free(model: &Model, dof: usize) -> bool {
    let j = model.joint_of_dof(dof);
    j.kind != JointKind::Fixed && j.actuation == Actuation::Effort
}

impl Modes {
    /// Decomposes `A = −M_ff⁻¹·B` at `q` (CRBA into `data.mass_matrix`).
    pub(crate) fn update(&mut self, model: &Model, data: &mut Data, q: &[f64]) -> Result<(), DynamicsError> {
        let n = model.nv();
        if n > N {
            return Err(DynamicsError::BadOption("the exponential integrator handles at most 8 degrees of freedom"));
        }
        let damped = |k: usize| is_free(model, k) && model.joint_of_dof(k).damping > 0.0;
        self.undamped = !(0..n).any(damped);
        self.h = 0.0;
        if self.undamped {
            self.rates = [0.0; N];
            return Ok(());
        }
        crba(model, data, q)?;
        // The free block of M, padded with the identity (decoupled undamped modes).
        let mut m = [0.0; N * N];
        for r in 0..N {
            for c in 0..N {
                let inside = r < n && c < n && is_free(model, r) && is_free(model, c);
                m[r * N + c] = if inside { data.mass_matrix[r * n + c] } else { f64::from(u8::from(r == c)) };
            }
        }
        cholesky_in_place(&mut m, N)?;
        let l = Mat::from_fn(|r, c| if c <= r { m[r * N + c] } else { 0.0 });
        let l_inv = l.try_inverse().ok_or(DynamicsError::Singular { dof: 0, value: 0.0 })?;
        let b = Mat::from_fn(|r, c| if r == c && r < n && damped(r) { model.joint_of_dof(r).damping } else { 0.0 });
        let s = l_inv * b * l_inv.transpose();
        let eigen = SymmetricEigen::new((s + s.transpose()) * 0.5);
        self.from_modal = l_inv.transpose() * eigen.eigenvectors;
        self.to_modal = eigen.eigenvectors.transpose() * l.transpose();
        for (r, lambda) in self.rates.iter_mut().zip(eigen.eigenvalues.iter()) {
            *r = lambda.max(0.0);
        }
        Ok(())
    }

    /// The φ values for step `h` (recomputed only when `h` changes).
    fn prepare(&mut self, h: f64) {
        if self.h != h {
            for (p, lambda) in self.phi.iter_mut().zip(self.rates) {
                *p = phi_functions(-h * lambda);
            }
            self.h = h;
        }
    }

    /// `out = T·diag(w)·T⁻¹·x` with `w(r)` the weight of mode `r` (the identity transform when
    /// undamped), `n` entries.
    fn apply(&self, x: &[f64], w: impl Fn(usize) -> f64, out: &mut [f64]) {
        let n = x.len();
        if self.undamped {
            for (o, v) in out.iter_mut().zip(x) {
                *o = w(0) * v;
            }
            return;
        }
        let mut y = [0.0; N];
        for (r, yr) in y.iter_mut().enumerate() {
            *yr = w(r) * (0..n).map(|c| self.to_modal[(r, c)] * x[c]).sum::<f64>();
        }
        for (r, o) in out.iter_mut().enumerate() {
            *o = (0..N).map(|c| self.from_modal[(r, c)] * y[c]).sum();
        }
    }

    /// `out = φ(hA)·x` with `phi(&[e, φ1, φ2, φ3])` picking the function of each mode.
    fn apply_phi(&self, x: &[f64], phi: impl Fn(&[f64; 4]) -> f64, out: &mut [f64]) {
        self.apply(x, |r| phi(&self.phi[r]), out);
    }

    /// `out = A·x` with the frozen `A` (zero when undamped: the rates are zero then).
    fn times_a(&self, x: &[f64], out: &mut [f64]) {
        self.apply(x, |r| -self.rates[r], out);
    }
}

/// Vectors of one exponential step, preallocated in `Data`.
#[derive(Clone, Debug, Default)]
pub(crate) struct ExpWork {
    pub(crate) modes: Modes,
    g_start: Vec<f64>,
    g_end: Vec<f64>,
    tmp: Vec<f64>,
    tmp2: Vec<f64>,
}

impl ExpWork {
    pub(crate) fn new(nv: usize) -> Self {
        let z = || vec![0.0; nv];
        Self { modes: Modes::default(), g_start: z(), g_end: z(), tmp: z(), tmp2: z() }
    }
}

/// The state of one exponential step: `(q, qd)` in, `(q', qd')` out, given the accelerations
/// `accel(q, qd, at_end, out)` at the start (`at_end` false) and at the predicted end.
pub(crate) fn exponential_update(
    work: &mut ExpWork,
    h: f64,
    q: &mut [f64],
    qd: &mut [f64],
    mut accel: impl FnMut(&mut [f64], &mut [f64], bool, &mut [f64]) -> Result<(), DynamicsError>,
) -> Result<(), DynamicsError> {
    let ExpWork { modes, g_start, g_end, tmp, tmp2 } = work;
    modes.prepare(h);
    // G_n = qdd_n − A·qd_n.
    accel(q, qd, false, g_start)?;
    modes.times_a(qd, tmp);
    for (g, a) in g_start.iter_mut().zip(tmp.iter()) {
        *g -= a;
    }
    // Predictor: q_a into tmp, qd_a into tmp2 (keeping q, qd for the corrector).
    modes.apply_phi(qd, |p| h * p[1], tmp);
    modes.apply_phi(g_start, |p| h * h * p[2], tmp2);
    for k in 0..q.len() {
        tmp[k] += q[k] + tmp2[k];
    }
    modes.apply_phi(qd, |p| p[0], tmp2);
    modes.apply_phi(g_start, |p| h * p[1], g_end);
    for k in 0..q.len() {
        tmp2[k] += g_end[k];
    }
    // G_a at the predicted end.
    accel(tmp, tmp2, true, g_end)?;
    modes.times_a(tmp2, qd);
    for k in 0..q.len() {
        g_end[k] -= qd[k] + g_start[k]; // G_a − G_n
    }
    // Corrector.
    modes.apply_phi(g_end, |p| h * p[2], qd);
    modes.apply_phi(g_end, |p| h * h * p[3], g_start);
    for k in 0..q.len() {
        qd[k] += tmp2[k];
        q[k] = tmp[k] + g_start[k];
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
        let [e, p1, p2, p3] = phi_functions(z);
        assert_eq!(e, z.exp());
        assert!((p1 - (e - 1.0) / z).abs() < 1e-16 && (p2 - (e - 1.0 - z) / (z * z)).abs() < 1e-16);
        assert!((p3 - (e - 1.0 - z - z * z / 2.0) / (z * z * z)).abs() < 1e-16);
        assert_eq!(phi_functions(0.0), [1.0, 1.0, 0.5, 1.0 / 6.0]);
    }
}
