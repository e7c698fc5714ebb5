//! 3-D vectors and matrices whose every component is `W` lanes ([`L`]): the spatial algebra of
//! [`super::spatial`] is built on them. Every operation is the same IEEE operation on every lane.

use super::simd::{L, Lanes, Mask, Select, Width};
use glam::{DMat3, DVec3};
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// A 3-vector of lanes.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct V3<const W: usize>
where
    Lanes<W>: Width,
{
    pub(crate) x: L<W>,
    pub(crate) y: L<W>,
    pub(crate) z: L<W>,
}

/// A 3×3 matrix of lanes, by columns.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct M3<const W: usize>
where
    Lanes<W>: Width,
{
    pub(crate) c: [V3<W>; 3],
}

impl<const W: usize> V3<W>
where
    Lanes<W>: Width,
{
    pub(crate) const ZERO: Self = Self { x: L::ZERO, y: L::ZERO, z: L::ZERO };

    #[inline(always)]
    pub(crate) fn splat(v: DVec3) -> Self {
        Self { x: L::splat(v.x), y: L::splat(v.y), z: L::splat(v.z) }
    }

    /// Lane `l` holds `v[l]`.
    pub(crate) fn from_lanes(v: [DVec3; W]) -> Self {
        Self { x: L::new(v.map(|p| p.x)), y: L::new(v.map(|p| p.y)), z: L::new(v.map(|p| p.z)) }
    }

    #[inline(always)]
    pub(crate) fn dot(self, o: Self) -> L<W> {
        self.x.mul_add(o.x, self.y.mul_add(o.y, self.z * o.z))
    }

    #[inline(always)]
    pub(crate) fn cross(self, o: Self) -> Self {
        Self { x: self.y * o.z - self.z * o.y, y: self.z * o.x - self.x * o.z, z: self.x * o.y - self.y * o.x }
    }
}

impl<const W: usize> Add for V3<W>
where
    Lanes<W>: Width,
{
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}
impl<const W: usize> Sub for V3<W>
where
    Lanes<W>: Width,
{
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}
impl<const W: usize> Neg for V3<W>
where
    Lanes<W>: Width,
{
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self { x: -self.x, y: -self.y, z: -self.z }
    }
}
impl<const W: usize> Mul<L<W>> for V3<W>
where
    Lanes<W>: Width,
{
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: L<W>) -> Self {
        Self { x: self.x * s, y: self.y * s, z: self.z * s }
    }
}
impl<const W: usize> AddAssign for V3<W>
where
    Lanes<W>: Width,
{
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl<const W: usize> SubAssign for V3<W>
where
    Lanes<W>: Width,
{
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl<const W: usize> M3<W>
where
    Lanes<W>: Width,
{
    #[inline(always)]
    pub(crate) fn splat(m: DMat3) -> Self {
        Self { c: [V3::splat(m.x_axis), V3::splat(m.y_axis), V3::splat(m.z_axis)] }
    }

    /// Lane `l` holds `m[l]`.
    pub(crate) fn from_lanes(m: [DMat3; W]) -> Self {
        Self {
            c: [
                V3::from_lanes(m.map(|a| a.x_axis)),
                V3::from_lanes(m.map(|a| a.y_axis)),
                V3::from_lanes(m.map(|a| a.z_axis)),
            ],
        }
    }

    #[inline(always)]
    pub(crate) fn diagonal(d: L<W>) -> Self {
        let z = L::ZERO;
        Self { c: [V3 { x: d, y: z, z }, V3 { x: z, y: d, z }, V3 { x: z, y: z, z: d }] }
    }

    /// `self · v`.
    #[inline(always)]
    pub(crate) fn mul_vec(&self, v: V3<W>) -> V3<W> {
        self.c[0] * v.x + self.c[1] * v.y + self.c[2] * v.z
    }

    /// `selfᵀ · v`.
    #[inline(always)]
    pub(crate) fn tmul_vec(&self, v: V3<W>) -> V3<W> {
        V3 { x: self.c[0].dot(v), y: self.c[1].dot(v), z: self.c[2].dot(v) }
    }

    /// `self · o`.
    #[inline(always)]
    pub(crate) fn mul_mat(&self, o: &M3<W>) -> M3<W> {
        M3 { c: [self.mul_vec(o.c[0]), self.mul_vec(o.c[1]), self.mul_vec(o.c[2])] }
    }

    #[inline(always)]
    pub(crate) fn transpose(&self) -> M3<W> {
        let [a, b, c] = self.c;
        M3 { c: [V3 { x: a.x, y: b.x, z: c.x }, V3 { x: a.y, y: b.y, z: c.y }, V3 { x: a.z, y: b.z, z: c.z }] }
    }

    /// `a·bᵀ`.
    #[inline(always)]
    pub(crate) fn outer(a: V3<W>, b: V3<W>) -> M3<W> {
        M3 { c: [a * b.x, a * b.y, a * b.z] }
    }

    /// The skew matrix `[p]`.
    #[inline(always)]
    pub(crate) fn skew(p: V3<W>) -> M3<W> {
        let z = L::ZERO;
        M3 { c: [V3 { x: z, y: p.z, z: -p.y }, V3 { x: -p.z, y: z, z: p.x }, V3 { x: p.y, y: -p.x, z }] }
    }
}

impl<const W: usize> Add for M3<W>
where
    Lanes<W>: Width,
{
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        M3 { c: [self.c[0] + o.c[0], self.c[1] + o.c[1], self.c[2] + o.c[2]] }
    }
}
impl<const W: usize> Sub for M3<W>
where
    Lanes<W>: Width,
{
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        M3 { c: [self.c[0] - o.c[0], self.c[1] - o.c[1], self.c[2] - o.c[2]] }
    }
}
impl<const W: usize> AddAssign for M3<W>
where
    Lanes<W>: Width,
{
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl<const W: usize> SubAssign for M3<W>
where
    Lanes<W>: Width,
{
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl<const W: usize> Select<W> for V3<W>
where
    Lanes<W>: Width,
{
    #[inline(always)]
    fn select(mask: &Mask<W>, a: Self, b: Self) -> Self {
        Self { x: L::select(mask, a.x, b.x), y: L::select(mask, a.y, b.y), z: L::select(mask, a.z, b.z) }
    }
}

impl<const W: usize> Select<W> for M3<W>
where
    Lanes<W>: Width,
{
    #[inline(always)]
    fn select(mask: &Mask<W>, a: Self, b: Self) -> Self {
        // Spelled out: `array::from_fn`'s closure is compiled outside the AVX2 sweep and called.
        let column = |k: usize| V3::select(mask, a.c[k], b.c[k]);
        Self { c: [column(0), column(1), column(2)] }
    }
}
