//! One joint on a fixed base in closed form, for the fast paths that step many such robots.
//!
//! A single revolute joint has a constant inertia `I` about its axis, no Coriolis term, and a
//! gravity torque `α·cos q + β·sin q` (the COM turns on a circle about the axis); a prismatic
//! one has a constant mass and a constant gravity force `α`. So `qdd = (u − α·cos q − β·sin q)/I`
//! with `u` the net effort, exactly what ABA gives, at the cost of one `sin_cos`.

use crate::data::Data;
use crate::exponential::ModeWeights;
use crate::model::{Actuation, JointKind, Model};
use crate::{crba, rnea};

/// The closed-form dynamics of a one-joint robot on a fixed base.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingleJoint {
    /// Inertia about (or mass along) the axis, kg·m² (kg).
    pub inertia: f64,
    /// Viscous damping, N·m·s/rad (N·s/m).
    pub damping: f64,
    /// Gravity effort `α` at `q = 0` and `β` at `q = π/2` (revolute), N·m (N).
    gravity: [f64; 2],
    inverse_inertia: f64,
    revolute: bool,
}

impl SingleJoint {
    /// The closed form of `model` when it has exactly one degree of freedom, a torque-driven
    /// movable joint (`None` otherwise). Fixed base: the caller must not move it.
    pub fn new(model: &Model) -> Option<Self> {
        if model.nv() != 1 {
            return None;
        }
        let joint = model.joint_of_dof(0);
        if joint.kind == JointKind::Fixed || joint.actuation != Actuation::Effort {
            return None;
        }
        let mut data = Data::new(model);
        let inertia = crba(model, &mut data, &[0.0]).ok()?[0];
        let mut gravity_at = |q: f64| rnea(model, &mut data, &[q], &[0.0], &[0.0]).ok().map(|t| t[0]);
        let revolute = joint.kind == JointKind::Revolute;
        let gravity = [gravity_at(0.0)?, if revolute { gravity_at(std::f64::consts::FRAC_PI_2)? } else { 0.0 }];
        let inverse_inertia = 1.0 / inertia;
        (inertia > 0.0).then_some(Self { inertia, damping: joint.damping, gravity, inverse_inertia, revolute })
    }

    /// The damping rate `b/I`, 1/s.
    pub fn damping_rate(&self) -> f64 {
        self.damping / self.inertia
    }

    /// Acceleration under the actuator effort `effort` without damping (`G` of the exponential
    /// integrator, whose damping rate is [`SingleJoint::damping_rate`]).
    pub fn undamped_acceleration(&self, q: f64, effort: f64) -> f64 {
        self.undamped_acceleration_near(&Angle::new(q), 0.0, effort)
    }

    /// [`SingleJoint::undamped_acceleration`] at `q + delta` from the sine and cosine of `q`.
    fn undamped_acceleration_near(&self, q: &Angle, delta: f64, effort: f64) -> f64 {
        let [alpha, beta] = self.gravity;
        let g = if self.revolute {
            let (s, c) = q.plus(delta);
            alpha * c + beta * s
        } else {
            alpha
        };
        (effort - g) * self.inverse_inertia
    }

    /// Acceleration at `(q, qd)` under the actuator effort `effort`, damping included.
    pub fn acceleration(&self, q: f64, qd: f64, effort: f64) -> f64 {
        self.undamped_acceleration(q, effort) - self.damping * self.inverse_inertia * qd
    }

    /// One exponential (ETDRK4) step of [`crate::exponential`] from `(q, qd)`, the actuator
    /// efforts at the step's start, middle and end in `effort`; `weights` are those of
    /// [`SingleJoint::damping_rate`] and the step. The damping is exact; `G` depends on `q` and
    /// time only, so no cancellation of large terms enters.
    pub fn exponential_step(&self, weights: &ModeWeights, q: f64, qd: f64, effort: [f64; 3]) -> (f64, f64) {
        // The stages' angles as offsets from q: one sin_cos per step.
        let angle = Angle::new(q);
        let g_n = self.undamped_acceleration_near(&angle, 0.0, effort[0]);
        let (da, qd_a) = weights.half_step(qd, g_n);
        let g_a = self.undamped_acceleration_near(&angle, da, effort[1]);
        let (db, _) = weights.half_step(qd, g_a);
        let g_b = self.undamped_acceleration_near(&angle, db, effort[1]);
        let (dc, _) = weights.half_step(qd_a, 2.0 * g_b - g_n);
        let g_c = self.undamped_acceleration_near(&angle, da + dc, effort[2]);
        let (dq, qd_end) = weights.full_step(qd, [g_n, g_a, g_b, g_c]);
        (q + dq, qd_end)
    }
}

/// An angle with its sine and cosine, to evaluate nearby angles by the addition theorem.
struct Angle {
    q: f64,
    sin: f64,
    cos: f64,
}

impl Angle {
    fn new(q: f64) -> Self {
        let (sin, cos) = q.sin_cos();
        Self { q, sin, cos }
    }

    /// `(sin, cos)` of `q + delta`: for |delta| ≤ 0.1 by the addition theorem with the Taylor
    /// series of `delta` (truncation below 3e-17), otherwise directly.
    fn plus(&self, delta: f64) -> (f64, f64) {
        if delta == 0.0 {
            return (self.sin, self.cos);
        }
        if delta.abs() > 0.1 {
            return (self.q + delta).sin_cos();
        }
        // Horner in δ² with the reciprocal factorials as constants (no division at run time).
        const SIN: [f64; 4] = [-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362_880.0];
        const COS: [f64; 5] = [-0.5, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40_320.0, -1.0 / 3_628_800.0];
        let d2 = delta * delta;
        let sin_d = delta * (1.0 + d2 * (SIN[0] + d2 * (SIN[1] + d2 * (SIN[2] + d2 * SIN[3]))));
        let cos_m1 = d2 * (COS[0] + d2 * (COS[1] + d2 * (COS[2] + d2 * (COS[3] + d2 * COS[4]))));
        (self.sin + (self.sin * cos_m1 + self.cos * sin_d), self.cos + (self.cos * cos_m1 - self.sin * sin_d))
    }
}
