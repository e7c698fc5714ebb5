//! Joint axes as lines in space → modified-DH frames (Craig), exactly.
//!
//! Given the base frame `F_0` and, at `q = 0`, every movable joint's axis as a line (a point and
//! a unit direction, base coordinates) and the tip frame, frame `F_i` gets `z_i` along axis `i`,
//! its origin on axis `i` at the foot of the common normal to the next axis (the tip frame's z
//! line after the last joint), and `x_i` along that normal. Parallel axes leave the normal free:
//! it is taken through the foot of the previous normal (`d_i = 0`); coincident axes keep the
//! previous `x`. Each row `(alpha_{i-1}, a_{i-1}, theta_i, d_i)` is then read off
//! `F_{i-1}⁻¹·F_i`, and the tool row off `F_n⁻¹·tip`; the frames reproduce every axis line and the
//! tip frame to rounding. Only the first row is constrained — `F_0` is the base link's frame — and
//! is refused when axis 1 does not meet the base x axis at a right angle.

use aaria_dynamics::glam::{DMat3, DVec3};

/// Lengths and sines below this count as zero (m, or dimensionless).
pub(super) const EPS: f64 = 1e-9;

/// Axes whose directions differ by less than this (rad) are made exactly parallel (or
/// anti-parallel): a URDF's rounded π (`rpy="3.14159265 0 0"`) meant parallel axes, and the common
/// normal of axes that nearly are is ill-conditioned (kilometres away, or NaN).
pub(super) const PARALLEL_RAD: f64 = 1e-6;

/// `dir` replaced by `±reference` when it is within [`PARALLEL_RAD`] of parallel to it.
pub(super) fn snapped(dir: DVec3, reference: DVec3) -> DVec3 {
    if dir.cross(reference).length() < PARALLEL_RAD { reference * dir.dot(reference).signum() } else { dir }
}

/// A rigid frame in base coordinates: `rot` columns are its axes, `origin` its origin (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Frame {
    pub(super) rot: DMat3,
    pub(super) origin: DVec3,
}

impl Frame {
    pub(super) const IDENTITY: Frame = Frame { rot: DMat3::IDENTITY, origin: DVec3::ZERO };

    /// `self · other` (other given in self's coordinates).
    pub(super) fn compose(&self, other: &Frame) -> Frame {
        Frame { rot: self.rot * other.rot, origin: self.origin + self.rot * other.origin }
    }

    /// `self⁻¹ · other`: `other` in self's coordinates.
    pub(super) fn relative(&self, other: &Frame) -> Frame {
        let inv = self.rot.transpose();
        Frame { rot: inv * other.rot, origin: inv * (other.origin - self.origin) }
    }

    /// A point given in base coordinates, in this frame's coordinates.
    pub(super) fn local_point(&self, p: DVec3) -> DVec3 {
        self.rot.transpose() * (p - self.origin)
    }
}

/// A line: a point on it and a unit direction (base coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Line {
    pub(super) point: DVec3,
    pub(super) dir: DVec3,
}

/// One MDH row: Craig's `(alpha_{i-1}, a_{i-1}, theta_i, d_i)` (rad, m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Row {
    pub(super) alpha: f64,
    pub(super) a: f64,
    pub(super) theta: f64,
    pub(super) d: f64,
}

/// Why a frame cannot follow from the previous one by one MDH row.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct NotMdh(pub(super) String);

/// The row taking `prev` to `next`, if `next`'s z axis is perpendicular to `prev`'s x axis and
/// its z line meets `prev`'s x line (within [`EPS`]).
pub(super) fn row_between(prev: &Frame, next: &Frame) -> Result<Row, NotMdh> {
    let rel = prev.relative(next);
    let z = rel.rot.z_axis;
    if z.x.abs() > EPS {
        return Err(NotMdh(format!("its axis makes {:.3e} rad with the normal to the previous x axis", z.x.asin())));
    }
    let alpha = (-z.y).atan2(z.z);
    // Rx(alpha)·Rz(theta) = rel.rot, so Rx(-alpha)·rel.rot = Rz(theta).
    let rz = DMat3::from_rotation_x(-alpha) * rel.rot;
    let theta = rz.x_axis.y.atan2(rz.x_axis.x);
    let (a, d) = (rel.origin.x, rel.origin.dot(z));
    let miss = rel.origin - DVec3::new(a, 0.0, 0.0) - z * d;
    if miss.length() > EPS {
        return Err(NotMdh(format!("its axis passes {:.3e} m from the previous x axis", miss.length())));
    }
    Ok(Row { alpha, a, theta, d })
}

/// The closest points of two non-parallel lines: parameters `(s, t)` along `l1`, `l2`.
pub(super) fn closest(l1: &Line, l2: &Line) -> (f64, f64) {
    let w = l1.point - l2.point;
    let (b, d, e) = (l1.dir.dot(l2.dir), l1.dir.dot(w), l2.dir.dot(w));
    let denom = 1.0 - b * b;
    ((b * e - d) / denom, (e - b * d) / denom)
}

/// Frame `F_i` on `axis`: origin at the foot of the common normal to `next`, x along it.
/// `foot` is where the previous normal meets `axis` (used when the normal is free) and
/// `prev_x` the previous x axis (kept for coincident axes). Returns the frame and the foot of
/// its normal on `next`.
pub(super) fn frame_on(axis: &Line, next: &Line, foot: DVec3, prev_x: DVec3) -> (Frame, DVec3) {
    let z = axis.dir;
    let cross = z.cross(next.dir);
    let (origin, x, next_foot) = if cross.length() > EPS {
        let (s, t) = closest(axis, next);
        let (o, q) = (axis.point + z * s, next.point + next.dir * t);
        let gap = q - o;
        let x = if gap.length() > EPS { gap.normalize() } else { cross.normalize() };
        (o, x, q)
    } else {
        // Parallel: the normal through `foot`.
        let o = foot;
        let offset = next.point - o;
        let gap = offset - z * offset.dot(z);
        if gap.length() > EPS {
            (o, gap.normalize(), o + gap)
        } else {
            let kept = prev_x - z * prev_x.dot(z);
            let x = if kept.length() > EPS { kept.normalize() } else { z.any_orthonormal_vector() };
            (o, x, o)
        }
    };
    let x = (x - z * x.dot(z)).normalize();
    (Frame { rot: DMat3::from_cols(x, z.cross(x), z), origin }, next_foot)
}

/// Two rows taking the base frame `F_0` to a frame on `axis` (z along it, origin on it), for a
/// first axis that one row cannot reach: the first row's z is perpendicular to both the base x
/// axis and `axis` through the base origin, the second follows the common normal of that line
/// and `axis`. Returns the rows and the frame they reach.
pub(super) fn base_rows(axis: &Line) -> ([Row; 2], Frame) {
    let cross = DVec3::X.cross(axis.dir);
    let w = if cross.length() > EPS { cross.normalize() } else { DVec3::Z };
    let through = Line { point: DVec3::ZERO, dir: w };
    let (h1, _) = frame_on(&through, axis, DVec3::ZERO, DVec3::X);
    let (h2, _) = frame_on(
        axis,
        axis,
        {
            let (_, t) = closest(&through, axis);
            axis.point + axis.dir * t
        },
        h1.rot.x_axis,
    );
    let first = row_between(&Frame::IDENTITY, &h1).expect("z ⟂ x0 through the origin");
    let second = row_between(&h1, &h2).expect("x of h1 is the common normal to the axis");
    ([first, second], h2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame_of(row: &Row) -> Frame {
        let rot = DMat3::from_rotation_x(row.alpha) * DMat3::from_rotation_z(row.theta);
        Frame { rot, origin: DVec3::new(row.a, 0.0, 0.0) + rot.z_axis * row.d }
    }

    #[test]
    fn a_row_is_read_back_from_its_frame() {
        let row = Row { alpha: -1.1, a: 0.3, theta: 2.5, d: -0.2 };
        let got = row_between(&Frame::IDENTITY, &frame_of(&row)).unwrap();
        for (g, e) in [(got.alpha, row.alpha), (got.a, row.a), (got.theta, row.theta), (got.d, row.d)] {
            assert!((g - e).abs() < 1e-12, "{got:?} vs {row:?}");
        }
        let skew = Frame { rot: DMat3::from_rotation_y(0.2), origin: DVec3::ZERO };
        assert!(row_between(&Frame::IDENTITY, &skew).is_err());
        let off = Frame { rot: DMat3::IDENTITY, origin: DVec3::new(0.0, 0.1, 0.0) };
        assert!(row_between(&Frame::IDENTITY, &off).is_err());
    }

    #[test]
    fn frames_follow_skew_parallel_and_coincident_axes() {
        let axis = Line { point: DVec3::new(0.1, 0.2, 0.3), dir: DVec3::Z };
        let cases = [
            Line { point: DVec3::new(1.0, -0.5, 2.0), dir: DVec3::new(0.3, 0.4, 0.5).normalize() },
            Line { point: DVec3::new(0.6, 0.2, 0.0), dir: DVec3::Z },
            Line { point: DVec3::new(0.1, 0.2, 5.0), dir: -DVec3::Z },
        ];
        for next in cases {
            let (f, foot) = frame_on(&axis, &next, DVec3::new(0.1, 0.2, 0.7), DVec3::X);
            // z along the axis, origin on it, x perpendicular to both axes, foot on `next`.
            assert!((f.rot.z_axis - axis.dir).length() < 1e-12);
            assert!((f.origin - axis.point).cross(axis.dir).length() < 1e-12);
            assert!(f.rot.x_axis.dot(next.dir).abs() < 1e-12);
            assert!((foot - next.point).cross(next.dir).length() < 1e-12);
            let along = foot - f.origin;
            assert!(along.cross(f.rot.x_axis).length() < 1e-12, "normal not along x");
        }
    }
}
