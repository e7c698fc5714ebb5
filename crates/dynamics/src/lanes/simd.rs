//! 3-D vectors and matrices whose every component is four lanes: the state of four robots at
//! once, structure of arrays. Lanes are plain `[f64; 4]` with element-wise operations that the
//! compiler turns into one vector instruction each (AVX2 + FMA in the dispatched build).

use glam::{DMat3, DVec3};
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// Four f64 lanes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(align(32))]
pub(crate) struct L(pub(crate) [f64; 4]);

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for L {
            type Output = L;
            #[inline(always)]
            fn $f(self, o: L) -> L {
                L([self.0[0] $op o.0[0], self.0[1] $op o.0[1], self.0[2] $op o.0[2], self.0[3] $op o.0[3]])
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);

impl Neg for L {
    type Output = L;
    #[inline(always)]
    fn neg(self) -> L {
        L(self.0.map(|x| -x))
    }
}

impl L {
    pub(crate) const ZERO: L = L([0.0; 4]);

    #[inline(always)]
    pub(crate) fn splat(x: f64) -> L {
        L([x; 4])
    }

    /// `self·a + b` (two roundings, so every build gives the same bits).
    #[inline(always)]
    pub(crate) fn mul_add(self, a: L, b: L) -> L {
        self * a + b
    }

    #[inline(always)]
    pub(crate) fn recip(self) -> L {
        L(self.0.map(|x| 1.0 / x))
    }

    /// Sine and cosine of every lane: reduction by π/2 (Cody–Waite, two parts) and fdlibm's
    /// kernel polynomials on [−π/4, π/4], written on plain lane arithmetic so that it vectorises
    /// (errors below 4e-16 absolute for |x| ≤ 1e5; a lane with a larger or non-finite angle
    /// takes `f64::sin_cos`, without changing the other lanes' results).
    #[inline(always)]
    pub(crate) fn sin_cos(self) -> (L, L) {
        const PIO2_HI: f64 = 1.570_796_326_734_125_6;
        const PIO2_LO: f64 = 6.077_100_506_506_192e-11;
        const S: [f64; 6] = [
            -1.666_666_666_666_663_2e-1,
            8.333_333_333_322_49e-3,
            -1.984_126_982_985_795e-4,
            2.755_731_370_707_006_8e-6,
            -2.505_076_025_340_686_3e-8,
            1.589_690_995_211_55e-10,
        ];
        const C: [f64; 6] = [
            4.166_666_666_666_66e-2,
            -1.388_888_888_887_411e-3,
            2.480_158_728_947_673e-5,
            -2.755_731_435_139_066_3e-7,
            2.087_572_321_298_175e-9,
            -1.135_964_755_778_819_5e-11,
        ];
        let j = L(self.0.map(|x| (x * std::f64::consts::FRAC_2_PI).round()));
        let r = self - j * L::splat(PIO2_HI) - j * L::splat(PIO2_LO);
        let z = r * r;
        let poly = |k: &[f64; 6]| {
            let mut p = L::splat(k[5]);
            for &c in k[..5].iter().rev() {
                p = p * z + L::splat(c);
            }
            p
        };
        let sin_r = r + r * z * poly(&S);
        let cos_r = L::splat(1.0) - L::splat(0.5) * z + z * z * poly(&C);
        let mut sin = [0.0; 4];
        let mut cos = [0.0; 4];
        for l in 0..4 {
            let quadrant = (j.0[l] as i64).rem_euclid(4);
            let (s, c) = match quadrant {
                _ if self.0[l].is_nan() || self.0[l].abs() > 1e5 => self.0[l].sin_cos(),
                0 => (sin_r.0[l], cos_r.0[l]),
                1 => (cos_r.0[l], -sin_r.0[l]),
                2 => (-sin_r.0[l], -cos_r.0[l]),
                _ => (-cos_r.0[l], sin_r.0[l]),
            };
            sin[l] = s;
            cos[l] = c;
        }
        (L(sin), L(cos))
    }

    #[inline(always)]
    pub(crate) fn to_array(self) -> [f64; 4] {
        self.0
    }
}

impl From<[f64; 4]> for L {
    #[inline(always)]
    fn from(a: [f64; 4]) -> L {
        L(a)
    }
}

/// A 3-vector of lanes.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct V3 {
    pub(crate) x: L,
    pub(crate) y: L,
    pub(crate) z: L,
}

/// A 3×3 matrix of lanes, by columns.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct M3 {
    pub(crate) c: [V3; 3],
}

impl V3 {
    pub(crate) const ZERO: Self = Self { x: L::ZERO, y: L::ZERO, z: L::ZERO };

    #[inline(always)]
    pub(crate) fn splat(v: DVec3) -> Self {
        Self { x: L::splat(v.x), y: L::splat(v.y), z: L::splat(v.z) }
    }

    /// Lane `l` holds `v[l]`.
    pub(crate) fn from_lanes(v: [DVec3; 4]) -> Self {
        Self { x: L(v.map(|p| p.x)), y: L(v.map(|p| p.y)), z: L(v.map(|p| p.z)) }
    }

    #[inline(always)]
    pub(crate) fn dot(self, o: Self) -> L {
        self.x.mul_add(o.x, self.y.mul_add(o.y, self.z * o.z))
    }

    #[inline(always)]
    pub(crate) fn cross(self, o: Self) -> Self {
        Self { x: self.y * o.z - self.z * o.y, y: self.z * o.x - self.x * o.z, z: self.x * o.y - self.y * o.x }
    }
}

impl Add for V3 {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}
impl Sub for V3 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}
impl Neg for V3 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self { x: -self.x, y: -self.y, z: -self.z }
    }
}
impl Mul<L> for V3 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: L) -> Self {
        Self { x: self.x * s, y: self.y * s, z: self.z * s }
    }
}
impl AddAssign for V3 {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl SubAssign for V3 {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl M3 {
    #[inline(always)]
    pub(crate) fn splat(m: DMat3) -> Self {
        Self { c: [V3::splat(m.x_axis), V3::splat(m.y_axis), V3::splat(m.z_axis)] }
    }

    /// Lane `l` holds `m[l]`.
    pub(crate) fn from_lanes(m: [DMat3; 4]) -> Self {
        Self {
            c: [
                V3::from_lanes(m.map(|a| a.x_axis)),
                V3::from_lanes(m.map(|a| a.y_axis)),
                V3::from_lanes(m.map(|a| a.z_axis)),
            ],
        }
    }

    #[inline(always)]
    pub(crate) fn diagonal(d: L) -> Self {
        let z = L::ZERO;
        Self { c: [V3 { x: d, y: z, z }, V3 { x: z, y: d, z }, V3 { x: z, y: z, z: d }] }
    }

    /// `self · v`.
    #[inline(always)]
    pub(crate) fn mul_vec(&self, v: V3) -> V3 {
        self.c[0] * v.x + self.c[1] * v.y + self.c[2] * v.z
    }

    /// `selfᵀ · v`.
    #[inline(always)]
    pub(crate) fn tmul_vec(&self, v: V3) -> V3 {
        V3 { x: self.c[0].dot(v), y: self.c[1].dot(v), z: self.c[2].dot(v) }
    }

    /// `self · o`.
    #[inline(always)]
    pub(crate) fn mul_mat(&self, o: &M3) -> M3 {
        M3 { c: [self.mul_vec(o.c[0]), self.mul_vec(o.c[1]), self.mul_vec(o.c[2])] }
    }

    #[inline(always)]
    pub(crate) fn transpose(&self) -> M3 {
        let [a, b, c] = self.c;
        M3 { c: [V3 { x: a.x, y: b.x, z: c.x }, V3 { x: a.y, y: b.y, z: c.y }, V3 { x: a.z, y: b.z, z: c.z }] }
    }

    /// `a·bᵀ`.
    #[inline(always)]
    pub(crate) fn outer(a: V3, b: V3) -> M3 {
        M3 { c: [a * b.x, a * b.y, a * b.z] }
    }

    /// The skew matrix `[p]`.
    #[inline(always)]
    pub(crate) fn skew(p: V3) -> M3 {
        let z = L::ZERO;
        M3 { c: [V3 { x: z, y: p.z, z: -p.y }, V3 { x: -p.z, y: z, z: p.x }, V3 { x: p.y, y: -p.x, z }] }
    }
}

impl Add for M3 {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        M3 { c: [self.c[0] + o.c[0], self.c[1] + o.c[1], self.c[2] + o.c[2]] }
    }
}
impl Sub for M3 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        M3 { c: [self.c[0] - o.c[0], self.c[1] - o.c[1], self.c[2] - o.c[2]] }
    }
}
impl AddAssign for M3 {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl SubAssign for M3 {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

/// A spatial vector (angular, linear) of lanes: motion or force.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct S6 {
    pub(crate) ang: V3,
    pub(crate) lin: V3,
}

impl S6 {
    pub(crate) const ZERO: Self = Self { ang: V3::ZERO, lin: V3::ZERO };

    #[inline(always)]
    pub(crate) fn dot(self, o: Self) -> L {
        self.ang.dot(o.ang) + self.lin.dot(o.lin)
    }

    #[inline(always)]
    pub(crate) fn scale(self, s: L) -> Self {
        Self { ang: self.ang * s, lin: self.lin * s }
    }

    /// Motion cross motion.
    #[inline(always)]
    pub(crate) fn cross_motion(self, m: Self) -> Self {
        Self { ang: self.ang.cross(m.ang), lin: self.ang.cross(m.lin) + self.lin.cross(m.ang) }
    }

    /// Motion cross force.
    #[inline(always)]
    pub(crate) fn cross_force(self, f: Self) -> Self {
        Self { ang: self.ang.cross(f.ang) + self.lin.cross(f.lin), lin: self.ang.cross(f.lin) }
    }
}

impl Add for S6 {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self { ang: self.ang + o.ang, lin: self.lin + o.lin }
    }
}
impl AddAssign for S6 {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

/// A symmetric 6×6 matrix `[[aa, al], [alᵀ, ll]]` of lanes.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Sym6 {
    pub(crate) aa: M3,
    pub(crate) al: M3,
    pub(crate) ll: M3,
}

impl Sym6 {
    #[inline(always)]
    pub(crate) fn mul(&self, m: S6) -> S6 {
        S6 {
            ang: self.aa.mul_vec(m.ang) + self.al.mul_vec(m.lin),
            lin: self.al.tmul_vec(m.ang) + self.ll.mul_vec(m.lin),
        }
    }

    #[inline(always)]
    pub(crate) fn add_assign(&mut self, o: &Self) {
        self.aa += o.aa;
        self.al += o.al;
        self.ll += o.ll;
    }

    /// `self −= s·u·uᵀ`.
    #[inline(always)]
    pub(crate) fn sub_scaled_outer(&mut self, u: S6, s: L) {
        let us = u.scale(s);
        self.aa -= M3::outer(us.ang, u.ang);
        self.al -= M3::outer(us.ang, u.lin);
        self.ll -= M3::outer(us.lin, u.lin);
    }
}

#[cfg(test)]
mod tests {
    use super::L;

    #[test]
    fn lane_sin_cos_matches_libm() {
        let mut worst: f64 = 0.0;
        for i in 0..200_000 {
            let x = (i as f64 - 100_000.0) * 0.000_731 + (i % 7) as f64 * 1e-3;
            let (s, c) = L([x, -x, 0.5 * x, 3.0 * x]).sin_cos();
            for (l, v) in [x, -x, 0.5 * x, 3.0 * x].into_iter().enumerate() {
                let (rs, rc) = v.sin_cos();
                worst = worst.max((s.0[l] - rs).abs()).max((c.0[l] - rc).abs());
            }
        }
        assert!(worst < 4e-16, "worst error {worst:e}");
        let (s, c) = L([1e6, f64::NAN, 0.7, -0.0]).sin_cos();
        assert_eq!((s.0[0], c.0[0]), 1e6_f64.sin_cos());
        assert!(s.0[1].is_nan() && c.0[3] == 1.0);
        let (alone, _) = L([0.7, 0.0, 0.0, 0.0]).sin_cos();
        assert_eq!(s.0[2].to_bits(), alone.0[0].to_bits(), "a lane does not depend on the others");
    }
}
