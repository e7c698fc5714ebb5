//! Spatial (6-D) vectors and the symmetric 6×6 articulated inertias of `W` lanes, built on the
//! 3-D lane types of [`super::simd`]: a lane's result is the same bits for any `W`.

use super::simd::{L, Lanes, Mask, Select, Width};
use super::vec3::{M3, V3};
use std::ops::{Add, AddAssign};

/// A spatial vector (angular, linear) of lanes: motion or force.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct S6<const W: usize>
where
    Lanes<W>: Width,
{
    pub(crate) ang: V3<W>,
    pub(crate) lin: V3<W>,
}

impl<const W: usize> S6<W>
where
    Lanes<W>: Width,
{
    pub(crate) const ZERO: Self = Self { ang: V3::ZERO, lin: V3::ZERO };

    #[inline(always)]
    pub(crate) fn dot(self, o: Self) -> L<W> {
        self.ang.dot(o.ang) + self.lin.dot(o.lin)
    }

    #[inline(always)]
    pub(crate) fn scale(self, s: L<W>) -> Self {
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

impl<const W: usize> Add for S6<W>
where
    Lanes<W>: Width,
{
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self { ang: self.ang + o.ang, lin: self.lin + o.lin }
    }
}
impl<const W: usize> AddAssign for S6<W>
where
    Lanes<W>: Width,
{
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

/// A symmetric 6×6 matrix `[[aa, al], [alᵀ, ll]]` of lanes.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Sym6<const W: usize>
where
    Lanes<W>: Width,
{
    pub(crate) aa: M3<W>,
    pub(crate) al: M3<W>,
    pub(crate) ll: M3<W>,
}

impl<const W: usize> Sym6<W>
where
    Lanes<W>: Width,
{
    #[inline(always)]
    pub(crate) fn mul(&self, m: S6<W>) -> S6<W> {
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
    pub(crate) fn sub_scaled_outer(&mut self, u: S6<W>, s: L<W>) {
        let us = u.scale(s);
        self.aa -= M3::outer(us.ang, u.ang);
        self.al -= M3::outer(us.ang, u.lin);
        self.ll -= M3::outer(us.lin, u.lin);
    }
}

impl<const W: usize> Select<W> for S6<W>
where
    Lanes<W>: Width,
{
    #[inline(always)]
    fn select(mask: &Mask<W>, a: Self, b: Self) -> Self {
        Self { ang: V3::select(mask, a.ang, b.ang), lin: V3::select(mask, a.lin, b.lin) }
    }
}

impl<const W: usize> Select<W> for Sym6<W>
where
    Lanes<W>: Width,
{
    #[inline(always)]
    fn select(mask: &Mask<W>, a: Self, b: Self) -> Self {
        Self { aa: M3::select(mask, a.aa, b.aa), al: M3::select(mask, a.al, b.al), ll: M3::select(mask, a.ll, b.ll) }
    }
}
