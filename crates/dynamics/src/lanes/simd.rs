//! `W` f64 lanes ([`L`]), their masks and lane-wise choice: the state of `W` robots at once,
//! structure of arrays (3-D vectors and matrices of lanes are in [`super::vec3`]). Lanes are plain `[f64; W]` with element-wise operations that the compiler
//! turns into one vector instruction each for `W` = 4 (AVX2 in the dispatched build). Every
//! operation is the same IEEE operation on every lane, so a lane's result is the same bits for any
//! `W` and whatever the other lanes hold.

use std::ops::{Add, Mul, Neg, Sub};

/// A lane count the kernels are built for, and the alignment of its lanes: four lanes are one
/// 256-bit register and aligned to it; one lane is a plain `f64` (unpadded, so a single robot's
/// work space stays as small as the scalar path's).
pub trait Width {
    /// A zero-sized type of the lanes' alignment.
    type Align: Copy + std::fmt::Debug + PartialEq;
}

/// The lane count `W` as a type, for [`Width`].
#[derive(Debug)]
pub struct Lanes<const W: usize>;

/// 32-byte alignment.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(align(32))]
pub struct Align32;

impl Width for Lanes<1> {
    type Align = f64;
}

impl Width for Lanes<4> {
    type Align = Align32;
}

/// `W` f64 lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct L<const W: usize>(pub(crate) [f64; W], [<Lanes<W> as Width>::Align; 0])
where
    Lanes<W>: Width;

impl<const W: usize> L<W>
where
    Lanes<W>: Width,
{
    /// `W` lanes from their values.
    #[inline(always)]
    pub(crate) const fn new(v: [f64; W]) -> Self {
        Self(v, [])
    }
}

impl<const W: usize> Default for L<W>
where
    Lanes<W>: Width,
{
    fn default() -> Self {
        Self::ZERO
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const W: usize> $tr for L<W>
where
    Lanes<W>: Width,
{
            type Output = L<W>;
            #[inline(always)]
            fn $f(self, o: L<W>) -> L<W> {
                // A plain loop over the lanes (not `array::from_fn`, whose iterator machinery
                // did not vectorise): it unrolls to one vector instruction.
                let mut out = self.0;
                for l in 0..W {
                    out[l] = self.0[l] $op o.0[l];
                }
                L::new(out)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);

impl<const W: usize> Neg for L<W>
where
    Lanes<W>: Width,
{
    type Output = L<W>;
    #[inline(always)]
    fn neg(self) -> L<W> {
        L::new(self.0.map(|x| -x))
    }
}

/// Per lane, whether it takes the first of two values ([`Select::select`]), with whether all or
/// any lane does, known from construction so that kernels branch on a uniform mask for free.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Mask<const W: usize> {
    lanes: [bool; W],
    all: bool,
    any: bool,
}

impl<const W: usize> Mask<W> {
    pub(crate) fn new(lanes: [bool; W]) -> Self {
        Self { lanes, all: lanes.iter().all(|&x| x), any: lanes.iter().any(|&x| x) }
    }

    /// This mask with lane `l` set to `value`.
    pub(crate) fn with(mut self, l: usize, value: bool) -> Self {
        self.lanes[l] = value;
        Self::new(self.lanes)
    }

    #[inline(always)]
    pub(crate) fn lanes(&self) -> [bool; W] {
        self.lanes
    }

    #[inline(always)]
    pub(crate) fn all(&self) -> bool {
        self.all
    }

    #[inline(always)]
    pub(crate) fn any(&self) -> bool {
        self.any
    }
}

/// Lane-wise choice between two values of a lane type.
pub(crate) trait Select<const W: usize>: Copy
where
    Lanes<W>: Width,
{
    /// Lane `l` of `a` where `mask[l]`, else of `b` (bits copied, nothing computed).
    fn select(mask: &Mask<W>, a: Self, b: Self) -> Self;
}

impl<const W: usize> Select<W> for L<W>
where
    Lanes<W>: Width,
{
    #[inline(always)]
    fn select(mask: &Mask<W>, a: Self, b: Self) -> Self {
        // Branch-free on the bits, so that four lanes become one blend.
        let mut out = b.0;
        for l in 0..W {
            let m = u64::from(mask.lanes[l]).wrapping_neg();
            out[l] = f64::from_bits((a.0[l].to_bits() & m) | (b.0[l].to_bits() & !m));
        }
        L::new(out)
    }
}

impl<const W: usize> L<W>
where
    Lanes<W>: Width,
{
    pub(crate) const ZERO: L<W> = L::new([0.0; W]);

    #[inline(always)]
    pub(crate) fn splat(x: f64) -> L<W> {
        L::new([x; W])
    }

    /// `self·a + b` (two roundings, so every build gives the same bits).
    #[inline(always)]
    pub(crate) fn mul_add(self, a: L<W>, b: L<W>) -> L<W> {
        self * a + b
    }

    #[inline(always)]
    pub(crate) fn recip(self) -> L<W> {
        L::new(self.0.map(|x| 1.0 / x))
    }

    /// Sine and cosine of every lane: reduction by π/2 (Cody–Waite, two parts) and fdlibm's
    /// kernel polynomials on [−π/4, π/4], written on plain lane arithmetic so that it vectorises
    /// (errors below 4e-16 absolute for |x| ≤ 1e5; a lane with a larger or non-finite angle
    /// takes `f64::sin_cos`, without changing the other lanes' results).
    #[inline(always)]
    pub(crate) fn sin_cos(self) -> (L<W>, L<W>) {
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
        let j = L::new(self.0.map(|x| (x * std::f64::consts::FRAC_2_PI).round()));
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
        let mut sin = [0.0; W];
        let mut cos = [0.0; W];
        for l in 0..W {
            let quadrant = (j.0[l] as i64).rem_euclid(4);
            let (s, c) = match quadrant {
                _ if self.0[l].is_nan() || self.0[l].abs() > 1e5 => wide_sin_cos(self.0[l]),
                0 => (sin_r.0[l], cos_r.0[l]),
                1 => (cos_r.0[l], -sin_r.0[l]),
                2 => (-sin_r.0[l], -cos_r.0[l]),
                _ => (-cos_r.0[l], sin_r.0[l]),
            };
            sin[l] = s;
            cos[l] = c;
        }
        (L::new(sin), L::new(cos))
    }

    #[inline(always)]
    pub(crate) fn to_array(self) -> [f64; W] {
        self.0
    }
}

/// `x.sin_cos()` for an angle beyond the lanes' reduction, out of line: inlined, the compiler
/// computes it for every one-lane angle before choosing (a libm call per joint and sweep).
#[cold]
#[inline(never)]
fn wide_sin_cos(x: f64) -> (f64, f64) {
    x.sin_cos()
}

impl<const W: usize> From<[f64; W]> for L<W>
where
    Lanes<W>: Width,
{
    #[inline(always)]
    fn from(a: [f64; W]) -> L<W> {
        L::new(a)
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
            let (s, c) = L::new([x, -x, 0.5 * x, 3.0 * x]).sin_cos();
            for (l, v) in [x, -x, 0.5 * x, 3.0 * x].into_iter().enumerate() {
                let (rs, rc) = v.sin_cos();
                worst = worst.max((s.0[l] - rs).abs()).max((c.0[l] - rc).abs());
            }
        }
        assert!(worst < 4e-16, "worst error {worst:e}");
        let (s, c) = L::new([1e6, f64::NAN, 0.7, -0.0]).sin_cos();
        assert_eq!((s.0[0], c.0[0]), 1e6_f64.sin_cos());
        assert!(s.0[1].is_nan() && c.0[3] == 1.0);
        let (alone, _) = L::new([0.7, 0.0, 0.0, 0.0]).sin_cos();
        assert_eq!(s.0[2].to_bits(), alone.0[0].to_bits(), "a lane does not depend on the others");
    }
}
