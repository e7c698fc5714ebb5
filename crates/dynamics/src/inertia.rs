//! Rigid-body inertia, link inertia from geometry, and the symmetric 6×6 articulated inertia.

use crate::spatial::{Force, Motion, Transform, skew};
use glam::{DMat3, DVec3};

/// Number of standard inertial parameters per body. Body `i` has, in this order,
/// `[m, m·cx, m·cy, m·cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz]`: the mass `m` (kg), the centre of mass `c`
/// (m) and the rotational inertia `I` **about the origin** of the body's joint frame (not about
/// the centre of mass), in that frame's axes (kg·m²). `Ixy`, `Ixz`, `Iyz` are entries of the
/// inertia matrix (`−∫xy dm`, …), not products of inertia of the opposite sign. The body is
/// [`crate::Model::body_inertia`]: the body carrying the tool includes the payload. Joint efforts are
/// linear in these parameters.
pub const PARAMS_PER_BODY: usize = 10;

/// Relative tolerance used by the physical-validity checks of an inertia.
const VALIDITY_RTOL: f64 = 1e-9;

/// `a bᵀ` as a 3×3 matrix.
#[inline]
fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// `[p]·m`, column by column as cross products.
#[inline]
fn skew_mul(p: DVec3, m: DMat3) -> DMat3 {
    DMat3::from_cols(p.cross(m.x_axis), p.cross(m.y_axis), p.cross(m.z_axis))
}

/// The inertia of one rigid body, expressed in some frame `F`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyInertia {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in `F`, m.
    pub com: DVec3,
    /// Rotational inertia about the centre of mass, in the axes of `F`, kg·m².
    pub inertia: DMat3,
}

/// Why an inertia is not physically possible.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum InertiaError {
    /// The mass is negative or not finite.
    #[error("mass must be finite and >= 0, got {0}")]
    Mass(f64),
    /// A component of the centre of mass or the inertia is not finite.
    #[error("centre of mass and inertia must be finite")]
    NonFinite,
    /// The inertia matrix is not symmetric.
    #[error("inertia must be symmetric (|I - Iᵀ| = {0:e})")]
    NotSymmetric(f64),
    /// The inertia matrix has a negative principal moment.
    #[error("inertia must be positive semi-definite (a principal moment is negative)")]
    NotPositive,
    /// The principal moments break the triangle inequality `I1 + I2 >= I3`.
    #[error("principal moments must satisfy the triangle inequality I1 + I2 >= I3")]
    Triangle,
}

/// True when a symmetric 3×3 matrix is positive semi-definite within `tol`
/// (every principal minor non-negative).
/// Whether the symmetric `m`, whose entries are of size up to `scale`, is positive
/// semi-definite to `tol` on its eigenvalues: the principal minors of order k may be as negative
/// as a perturbation of `tol` in one eigenvalue makes them (`tol·scale^(k−1)`), so a body on the
/// boundary (a thin rod, a flat disc) passes whatever the rounding of its entries.
fn is_psd(m: DMat3, tol: f64, scale: f64) -> bool {
    let (a, b, c) = (m.x_axis.x, m.y_axis.y, m.z_axis.z);
    let (ab, ac, bc) = (m.y_axis.x, m.z_axis.x, m.z_axis.y);
    let tol2 = tol * scale.max(tol);
    a >= -tol
        && b >= -tol
        && c >= -tol
        && a * b - ab * ab >= -tol2
        && a * c - ac * ac >= -tol2
        && b * c - bc * bc >= -tol2
        && m.determinant() >= -tol2 * scale.max(tol)
}

impl BodyInertia {
    /// No mass at all.
    pub const ZERO: Self = Self { mass: 0.0, com: DVec3::ZERO, inertia: DMat3::ZERO };

    /// Builds an inertia from mass (kg), centre of mass (m) and inertia about it (kg·m²).
    pub const fn new(mass: f64, com: DVec3, inertia: DMat3) -> Self {
        Self { mass, com, inertia }
    }

    /// A point mass (kg) at `position` (m).
    pub fn point_mass(mass: f64, position: DVec3) -> Self {
        Self::new(mass, position, DMat3::ZERO)
    }

    /// A solid rod of rectangular cross-section `width` (along y) × `height` (along z), m, that
    /// runs along x from 0 to `length` (m, either sign), of `density` kg/m³.
    pub fn rod_x(length: f64, width: f64, height: f64, density: f64) -> Self {
        let l = length.abs();
        let m = density * width * height * l;
        let ixx = m * (width * width + height * height) / 12.0;
        let iyy = m * (l * l + height * height) / 12.0;
        let izz = m * (l * l + width * width) / 12.0;
        let inertia = DMat3::from_diagonal(DVec3::new(ixx, iyy, izz));
        Self::new(m, DVec3::new(0.5 * length, 0.0, 0.0), inertia)
    }

    /// A solid cylinder of `radius` (m) whose axis runs along z from `z0` to `z1` (m), of
    /// `density` kg/m³.
    pub fn cylinder_z(z0: f64, z1: f64, radius: f64, density: f64) -> Self {
        let l = (z1 - z0).abs();
        let m = density * std::f64::consts::PI * radius * radius * l;
        let ixx = m * (3.0 * radius * radius + l * l) / 12.0;
        let izz = 0.5 * m * radius * radius;
        let inertia = DMat3::from_diagonal(DVec3::new(ixx, ixx, izz));
        Self::new(m, DVec3::new(0.0, 0.0, 0.5 * (z0 + z1)), inertia)
    }

    /// Checks that this inertia can belong to a real body: finite, mass ≥ 0, inertia symmetric,
    /// positive semi-definite and obeying the triangle inequality of principal moments.
    pub fn validate(&self) -> Result<(), InertiaError> {
        if !(self.mass.is_finite() && self.mass >= 0.0) {
            return Err(InertiaError::Mass(self.mass));
        }
        let i = self.inertia;
        if !(self.com.is_finite() && i.is_finite()) {
            return Err(InertiaError::NonFinite);
        }
        let scale = i.x_axis.x.abs() + i.y_axis.y.abs() + i.z_axis.z.abs();
        let tol = VALIDITY_RTOL * scale.max(f64::MIN_POSITIVE);
        let asym = (i - i.transpose()).to_cols_array().iter().fold(0.0_f64, |a, x| a.max(x.abs()));
        if asym > tol.max(1e-12) {
            return Err(InertiaError::NotSymmetric(asym));
        }
        if !is_psd(i, tol, scale) {
            return Err(InertiaError::NotPositive);
        }
        // Σ = ½·tr(I)·1 − I has eigenvalues (Ij + Ik − Ii)/2: PSD ⇔ triangle inequalities.
        let sigma = DMat3::from_diagonal(DVec3::splat(0.5 * scale)) - i;
        if !is_psd(sigma, tol, scale) {
            return Err(InertiaError::Triangle);
        }
        Ok(())
    }

    /// The same body expressed in frame `a`, given `a_m_f` (this inertia is expressed in `f`).
    pub fn transformed(&self, a_m_f: &Transform) -> Self {
        let r = a_m_f.rot;
        Self::new(self.mass, a_m_f.transform_point(self.com), r * self.inertia * r.transpose())
    }

    /// The inertia of two bodies rigidly joined, both expressed in the same frame
    /// (parallel-axis theorem about the combined centre of mass).
    pub fn combined(&self, other: &Self) -> Self {
        let m = self.mass + other.mass;
        if m <= 0.0 {
            return Self::ZERO;
        }
        let com = (self.com * self.mass + other.com * other.mass) / m;
        let shift = |b: &Self| {
            let r = b.com - com;
            b.inertia + (DMat3::from_diagonal(DVec3::splat(r.length_squared())) - outer(r, r)) * b.mass
        };
        Self::new(m, com, shift(self) + shift(other))
    }

    /// Momentum `I·v` (the spatial force), with `v` expressed in the same frame.
    #[inline]
    pub fn mul_motion(&self, v: Motion) -> Force {
        let lin = (v.lin - self.com.cross(v.ang)) * self.mass;
        Force { ang: self.inertia * v.ang + self.com.cross(lin), lin }
    }

    /// Kinetic energy ½·vᵀ·I·v, J.
    #[inline]
    pub fn kinetic_energy(&self, v: Motion) -> f64 {
        0.5 * v.dot(self.mul_motion(v))
    }

    /// The 6×6 spatial inertia about the frame origin.
    pub fn to_spatial(&self) -> SymMat6 {
        let (m, c) = (self.mass, self.com);
        // −m·[c][c] = m·(|c|²·1 − c·cᵀ).
        let mc = c * m;
        let aa = self.inertia + DMat3::from_diagonal(DVec3::splat(mc.dot(c))) - outer(mc, c);
        SymMat6 { aa, al: skew(mc), ll: DMat3::from_diagonal(DVec3::splat(m)) }
    }
}

/// A symmetric 6×6 matrix `[[aa, al], [alᵀ, ll]]` acting on motions `(ang, lin)` and giving forces;
/// used for articulated-body inertias.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SymMat6 {
    /// Angular–angular block (symmetric).
    pub aa: DMat3,
    /// Angular–linear block.
    pub al: DMat3,
    /// Linear–linear block (symmetric).
    pub ll: DMat3,
}

impl Default for SymMat6 {
    fn default() -> Self {
        Self::ZERO
    }
}

impl SymMat6 {
    /// The zero matrix.
    pub const ZERO: Self = Self { aa: DMat3::ZERO, al: DMat3::ZERO, ll: DMat3::ZERO };

    /// `self · m`.
    #[inline]
    pub fn mul_motion(&self, m: Motion) -> Force {
        Force { ang: self.aa * m.ang + self.al * m.lin, lin: self.al.transpose() * m.ang + self.ll * m.lin }
    }

    /// `self −= s · u uᵀ`, with `u` read as the 6-vector `(ang, lin)`.
    #[inline]
    pub fn sub_scaled_outer(&mut self, u: Force, s: f64) {
        let us = u * s;
        self.aa -= outer(us.ang, u.ang);
        self.al -= outer(us.ang, u.lin);
        self.ll -= outer(us.lin, u.lin);
    }

    /// Element-wise sum.
    #[inline]
    pub fn add(&self, o: &Self) -> Self {
        Self { aa: self.aa + o.aa, al: self.al + o.al, ll: self.ll + o.ll }
    }

    /// `self += o`.
    #[inline]
    pub fn add_assign(&mut self, o: &Self) {
        self.aa += o.aa;
        self.al += o.al;
        self.ll += o.ll;
    }

    /// The same inertia expressed in the parent frame, given `parent_m_child` (this matrix is in
    /// the child frame): `Xᵀ · I · X` with `X` the motion transform from parent to child.
    pub fn to_parent(&self, parent_m_child: &Transform) -> Self {
        let r = parent_m_child.rot;
        let rt = r.transpose();
        let a = r * self.aa * rt;
        let b = r * self.al * rt;
        let c = r * self.ll * rt;
        let p = parent_m_child.trans;
        // aa = A + [p]Bᵀ − B[p] − [p]C[p], with [p]Bᵀ − B[p] = X + Xᵀ for X = [p]Bᵀ,
        // and −[p]C[p] = ([p]·([p]C)ᵀ)ᵀ.
        let x = skew_mul(p, b.transpose());
        let pc = skew_mul(p, c);
        let pcp = skew_mul(p, pc.transpose()).transpose();
        Self { aa: a + x + x.transpose() + pcp, al: b + pc, ll: c }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> BodyInertia {
        let i =
            DMat3::from_cols(DVec3::new(0.3, 0.01, -0.02), DVec3::new(0.01, 0.25, 0.03), DVec3::new(-0.02, 0.03, 0.2));
        BodyInertia::new(2.5, DVec3::new(0.1, -0.2, 0.05), i)
    }

    fn motion() -> Motion {
        Motion::new(DVec3::new(0.3, -1.0, 2.0), DVec3::new(0.5, 0.2, -0.7))
    }

    #[test]
    fn spatial_matrix_matches_fast_product() {
        let b = sample();
        let f1 = b.mul_motion(motion());
        let f2 = b.to_spatial().mul_motion(motion());
        assert!((f1 - f2).ang.length() + (f1 - f2).lin.length() < 1e-14);
    }

    #[test]
    fn to_parent_is_congruence() {
        let b = sample().to_spatial();
        let x = Transform::new(DMat3::from_rotation_y(0.7) * DMat3::from_rotation_x(-0.4), DVec3::new(0.3, 1.0, -0.2));
        let m_parent = motion();
        let direct = b.to_parent(&x).mul_motion(m_parent);
        let via = x.act_force(b.mul_motion(x.inv_act_motion(m_parent)));
        assert!((direct - via).ang.length() + (direct - via).lin.length() < 1e-13);
    }

    #[test]
    fn combined_matches_spatial_sum() {
        let a = sample();
        let b = BodyInertia::rod_x(0.7, 0.04, 0.03, 2700.0);
        let sum = a.to_spatial().add(&b.to_spatial());
        let c = a.combined(&b).to_spatial();
        for (x, y) in [(sum.aa, c.aa), (sum.al, c.al), (sum.ll, c.ll)] {
            assert!(x.abs_diff_eq(y, 1e-13));
        }
    }

    #[test]
    fn geometry_inertias_are_valid_and_exact() {
        let rod = BodyInertia::rod_x(1.0, 0.04, 0.04, 1000.0);
        assert!((rod.mass - 1.6).abs() < 1e-12);
        // About the joint axis z through the rod end: m L²/3 + m w²/12.
        let about_end = rod.inertia.z_axis.z + rod.mass * 0.25;
        assert!((about_end - (1.6 / 3.0 + 1.6 * 0.0016 / 12.0)).abs() < 1e-12);
        rod.validate().unwrap();
        BodyInertia::cylinder_z(-0.3, 0.0, 0.02, 7800.0).validate().unwrap();
    }

    #[test]
    fn impossible_inertias_are_rejected() {
        let mut b = sample();
        b.mass = -1.0;
        assert!(matches!(b.validate(), Err(InertiaError::Mass(_))));
        let diag = |x, y, z| BodyInertia::new(1.0, DVec3::ZERO, DMat3::from_diagonal(DVec3::new(x, y, z)));
        assert_eq!(diag(1.0, -0.1, 1.0).validate(), Err(InertiaError::NotPositive));
        assert_eq!(diag(1.0, 1.0, 2.5).validate(), Err(InertiaError::Triangle));
        let mut asym = diag(1.0, 1.0, 1.0);
        asym.inertia.y_axis.x = 0.1;
        assert!(matches!(asym.validate(), Err(InertiaError::NotSymmetric(_))));
        assert_eq!(diag(1.0, 1.0, 2.0).validate(), Ok(()));
    }
}

#[cfg(test)]
mod boundary_tests {
    use super::*;

    /// A flat disc (`Izz = Ixx + Iyy`, on the triangle boundary) stays valid however it is turned
    /// and scaled, whatever the rounding; a body a part in 10⁶ past the boundary does not.
    #[test]
    fn bodies_on_the_boundary_pass_at_every_scale_and_turn() {
        let disc = DMat3::from_diagonal(DVec3::new(0.0735, 0.0125, 0.086));
        let past = DMat3::from_diagonal(DVec3::new(0.0735, 0.0125, 0.086 * (1.0 + 1e-6)));
        for k in 0..2000 {
            let (f, angle) = (0.9 + 0.2 * (k as f64 * 0.618_034).fract(), k as f64 * 0.37);
            let r = DMat3::from_rotation_x(angle)
                * DMat3::from_rotation_z(1.3 * angle)
                * DMat3::from_rotation_y(0.7 * angle);
            let body = |i: DMat3| BodyInertia::new(f, DVec3::ZERO, r * (i * f) * r.transpose());
            assert_eq!(body(disc).validate(), Ok(()), "k {k}");
            assert_eq!(body(past).validate(), Err(InertiaError::Triangle), "k {k}");
        }
    }
}
