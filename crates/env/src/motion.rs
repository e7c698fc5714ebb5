//! Motion control from actions: each control step, an action entry of a motion-controlled joint
//! sets that joint's position target, and the joint follows a critically damped approach to it.
//!
//! From the joint's position `q0` and velocity `qd0` at the start of the control step `t0`, with
//! error `e0 = q0 − q*` and bandwidth `ω` (rad/s), the prescribed motion is the exact solution of
//! `ë + 2ω·ė + ω²·e = 0`:
//!
//! ```text
//! e(s) = (e0 + (qd0 + ω·e0)·s)·exp(−ω·s),   s = t − t0
//! ```
//!
//! so position and velocity are continuous across control steps, the target is approached without
//! ringing, and the efforts the motion needs come from hybrid dynamics.

use aaria_dynamics::Drive;
use aaria_robot::MAX_DOF;

/// The prescribed motion of the motion-controlled joints over one control step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct JointTargets {
    /// Which degrees of freedom are motion-controlled.
    pub motion: [bool; MAX_DOF],
    /// Start of the control step, s.
    t0: f64,
    /// Position error `q0 − q*` at `t0` (rad or m).
    e0: [f64; MAX_DOF],
    /// Velocity at `t0` (rad/s or m/s).
    qd0: [f64; MAX_DOF],
    /// Targets `q*` (rad or m).
    target: [f64; MAX_DOF],
    /// Bandwidth ω, rad/s.
    omega: f64,
}

impl JointTargets {
    /// No joint prescribed yet; `motion` marks the motion-controlled dofs, `omega` (rad/s) the
    /// bandwidth of the approach.
    pub(crate) fn new(motion: [bool; MAX_DOF], omega: f64) -> Self {
        Self { motion, omega, ..Self::default() }
    }

    /// Starts a control step at time `t0` from positions `q` and velocities `qd` towards
    /// `target` (entries of non-motion dofs are ignored).
    pub(crate) fn start(&mut self, t0: f64, q: &[f64], qd: &[f64], target: &[f64; MAX_DOF]) {
        self.t0 = t0;
        for k in 0..q.len().min(MAX_DOF) {
            self.e0[k] = q[k] - target[k];
            self.qd0[k] = qd[k];
        }
        self.target = *target;
    }

    /// Holds every motion-controlled joint still where it is (the start of an episode).
    pub(crate) fn hold(&mut self, t0: f64, q: &[f64]) {
        let mut target = [0.0; MAX_DOF];
        target[..q.len()].copy_from_slice(q);
        self.start(t0, q, &[0.0; MAX_DOF][..q.len()], &target);
    }

    /// Whether any joint is motion-controlled.
    pub(crate) fn any(&self) -> bool {
        self.motion.iter().any(|&m| m)
    }
}

impl Drive for JointTargets {
    fn prescribed(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let w = self.omega;
        let s = (t - self.t0).max(0.0);
        let decay = (-w * s).exp();
        for k in 0..q.len().min(MAX_DOF) {
            if !self.motion[k] {
                continue;
            }
            let (e0, v0) = (self.e0[k], self.qd0[k]);
            let b = v0 + w * e0;
            q[k] = self.target[k] + (e0 + b * s) * decay;
            qd[k] = (v0 - w * b * s) * decay;
            qdd[k] = (w * w * b * s - w * b - w * v0) * decay;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The prescribed motion solves ë + 2ωė + ω²e = 0 from the start state (checked by finite
    /// differences) and reaches the target.
    #[test]
    fn critically_damped_approach() {
        let mut targets = JointTargets::new(std::array::from_fn(|k| k == 0), 8.0);
        let mut goal = [0.0; MAX_DOF];
        goal[0] = 1.2;
        targets.start(2.0, &[0.3, 5.0], &[-0.7, 9.0], &goal);
        let at = |t: f64| {
            let (mut q, mut qd, mut qdd) = ([0.0, 5.0], [0.0, 9.0], [0.0, 7.0]);
            targets.prescribed(t, &mut q, &mut qd, &mut qdd);
            assert_eq!((q[1], qd[1], qdd[1]), (5.0, 9.0, 7.0), "a free joint is left alone");
            (q[0], qd[0], qdd[0])
        };
        assert!((at(2.0).0 - 0.3).abs() < 1e-15);
        assert!((at(2.0).1 + 0.7).abs() < 1e-15);
        let h = 1e-6;
        for t in [2.01, 2.1, 2.5, 3.0] {
            let (q, qd, qdd) = at(t);
            let ((qp, qdp, _), (qm, qdm, _)) = (at(t + h), at(t - h));
            assert!(((qp - qm) / (2.0 * h) - qd).abs() < 1e-6 * (1.0 + qd.abs()), "qd at {t}");
            assert!(((qdp - qdm) / (2.0 * h) - qdd).abs() < 1e-5 * (1.0 + qdd.abs()), "qdd at {t}");
            let e = q - 1.2;
            assert!((qdd + 16.0 * qd + 64.0 * e).abs() < 1e-9, "ODE at {t}");
        }
        assert!((at(6.0).0 - 1.2).abs() < 1e-9, "target reached");
    }
}
