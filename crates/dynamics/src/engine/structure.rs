//! Robots of one structure (the same joint kinds, in order) stepped together on the SIMD lanes,
//! their state kept per degree of freedom and lane: semi-implicit Euler with implicit damping on
//! [`aba_lanes`], or — one-joint robots under the exponential integrator — the closed form
//! ([`SingleJoint`]). For torque-driven robots without friction, position limits or prescribed
//! joints ([`StructureGroup::takes`]), whose efforts are known functions of time. Lanes do not
//! interact: a robot's bits do not depend on the others of its group.

use crate::error::DynamicsError;
use crate::exponential::ModeWeights;
use crate::integrate::Integrator;
use crate::lanes::{BatchData, LANES, aba_lanes, damped_net_lanes, euler_step_lanes};
use crate::model::{Actuation, JointKind, Model};
use crate::single_joint::SingleJoint;

/// The state and settings of up to [`LANES`] robots of one structure (module docs).
#[derive(Debug)]
pub struct StructureGroup<'m> {
    /// The structure (lane 0's robot): joint kinds and placements the lanes share.
    structure: &'m Model,
    n: usize,
    q: Vec<[f64; LANES]>,
    qd: Vec<[f64; LANES]>,
    qdd: Vec<[f64; LANES]>,
    effort: Vec<[f64; LANES]>,
    net: Vec<[f64; LANES]>,
    damping: Vec<[f64; LANES]>,
    limit: Vec<[f64; LANES]>,
    /// `h · damping`: the implicit damping of semi-implicit Euler.
    armature: Vec<[f64; LANES]>,
    zero: Vec<[f64; LANES]>,
    /// Each lane's robot in closed form, with its mode weights for the step (one joint, exponential).
    single: Option<([SingleJoint; LANES], [ModeWeights; LANES])>,
    /// The efforts at the end of the last exponential step (the next one's start).
    effort_end: [f64; LANES],
    data: BatchData,
    h: f64,
}

impl<'m> StructureGroup<'m> {
    /// Whether `model` can be stepped here under `integrator`: every joint torque-controlled,
    /// movable, without friction or position limits; semi-implicit Euler, or the exponential
    /// integrator on a one-joint robot.
    pub fn takes(model: &Model, integrator: Integrator) -> bool {
        let free = model.joints().iter().all(|j| {
            j.kind != JointKind::Fixed
                && j.actuation == Actuation::Effort
                && j.friction == 0.0
                && j.limits[0] == f64::NEG_INFINITY
                && j.limits[1] == f64::INFINITY
        });
        let integrator = match integrator {
            Integrator::SemiImplicitEuler => true,
            Integrator::Exponential => SingleJoint::new(model).is_some(),
            Integrator::Rk4 => false,
        };
        free && integrator
    }

    /// Joint kinds of a model: robots with equal keys can share a group.
    pub fn structure_key(model: &Model) -> Vec<JointKind> {
        model.joints().iter().map(|j| j.kind).collect()
    }

    /// The group of `models` (lane `l` steps `models[l]`; all of `models[0]`'s structure, each
    /// [taken](Self::takes)) at rest, for steps of `h` s under `integrator`.
    pub fn new(models: [&'m Model; LANES], integrator: Integrator, h: f64) -> Result<Self, DynamicsError> {
        let structure = models[0];
        let mut data = BatchData::new(structure);
        data.set_lanes(structure, models)?;
        let n = structure.nv();
        let per_dof = |f: &dyn Fn(&Model, usize) -> f64| -> Vec<[f64; LANES]> {
            (0..n).map(|k| std::array::from_fn(|l| f(models[l], k))).collect()
        };
        let damping = per_dof(&|m, k| m.joint_of_dof(k).damping);
        let joints = models.map(SingleJoint::new);
        let single = (integrator == Integrator::Exponential && joints.iter().all(Option::is_some)).then(|| {
            let joints = joints.map(|j| j.expect("checked above"));
            (joints, joints.map(|j| ModeWeights::new(j.damping_rate(), h)))
        });
        let zeros = vec![[0.0; LANES]; n];
        Ok(Self {
            structure,
            n,
            q: zeros.clone(),
            qd: zeros.clone(),
            qdd: zeros.clone(),
            effort: zeros.clone(),
            net: zeros.clone(),
            armature: damping.iter().map(|b| b.map(|x| h * x)).collect(),
            zero: zeros,
            damping,
            limit: per_dof(&|m, k| m.joint_of_dof(k).effort_limit),
            single,
            effort_end: [0.0; LANES],
            data,
            h,
        })
    }

    /// Holds the efforts `effort(lane, dof)` (N·m or N, saturated at each joint's limit) and the
    /// net efforts `effort − damping·qd` at the current state.
    pub fn hold_efforts(&mut self, effort: impl Fn(usize, usize) -> f64) {
        for k in 0..self.n {
            for l in 0..LANES {
                self.effort[k][l] = effort(l, k).clamp(-self.limit[k][l], self.limit[k][l]);
            }
        }
        damped_net_lanes(&self.effort, &self.damping, &self.qd, &mut self.net);
    }

    /// The accelerations at the current state under the held efforts (no implicit damping).
    pub fn evaluate(&mut self) -> Result<(), DynamicsError> {
        if let Some((joints, _)) = &self.single {
            for (l, joint) in joints.iter().enumerate() {
                self.qdd[0][l] = joint.acceleration(self.q[0][l], self.qd[0][l], self.effort[0][l]);
            }
            return Ok(());
        }
        self.data.set_armature(self.structure, &self.zero)?;
        aba_lanes(self.structure, &mut self.data, &self.q, &self.qd, &self.net, &mut self.qdd)
    }

    /// Starts a control step from the held efforts: semi-implicit Euler's implicit damping
    /// (`h · damping`) goes into the lanes.
    pub fn begin_step(&mut self) -> Result<(), DynamicsError> {
        if self.single.is_none() {
            self.data.set_armature(self.structure, &self.armature)?;
        }
        Ok(())
    }

    /// Substep `s` of a control step, from `t` to `t + h` (s): semi-implicit Euler under the
    /// efforts held from `t` (`effort(lane, dof, t)` after the first substep, which keeps those
    /// held), or the closed form with the efforts at the stage times (continuous inputs: the
    /// start's is the last step's end, then `t + h/2` and `t + h`, saturated).
    pub fn substep(
        &mut self,
        s: usize,
        t: f64,
        effort: impl Fn(usize, usize, f64) -> f64,
    ) -> Result<(), DynamicsError> {
        let h = self.h;
        let Some((joints, weights)) = &self.single else {
            if s > 0 {
                self.hold_efforts(|l, k| effort(l, k, t));
            }
            return euler_step_lanes(
                self.structure,
                &mut self.data,
                &mut self.q,
                &mut self.qd,
                &self.net,
                &mut self.qdd,
                h,
            );
        };
        if s == 0 {
            self.effort_end = self.effort[0];
        }
        for (l, joint) in joints.iter().enumerate() {
            let limit = self.limit[0][l];
            let [middle, end] = [0.5, 1.0].map(|f| effort(l, 0, t + f * h).clamp(-limit, limit));
            let efforts = [self.effort_end[l], middle, end];
            self.effort_end[l] = end;
            (self.q[0][l], self.qd[0][l]) = joint.exponential_step(&weights[l], self.q[0][l], self.qd[0][l], efforts);
        }
        Ok(())
    }

    /// The lanes whose state is no longer finite, put back at rest (so that a non-finite lane
    /// cannot make the shared sweep fail).
    pub fn stop_diverged(&mut self) -> [bool; LANES] {
        std::array::from_fn(|l| {
            let diverged = (0..self.n).any(|k| !(self.q[k][l].is_finite() && self.qd[k][l].is_finite()));
            if diverged {
                for k in 0..self.n {
                    self.q[k][l] = 0.0;
                    self.qd[k][l] = 0.0;
                }
            }
            diverged
        })
    }

    /// Lane `l`'s position of dof `k` (rad or m).
    pub fn q(&self, k: usize, l: usize) -> f64 {
        self.q[k][l]
    }

    /// Lane `l`'s velocity of dof `k` (rad/s or m/s).
    pub fn qd(&self, k: usize, l: usize) -> f64 {
        self.qd[k][l]
    }

    /// Lane `l`'s acceleration of dof `k` at the last [`evaluate`](Self::evaluate) (rad/s² or m/s²).
    pub fn qdd(&self, k: usize, l: usize) -> f64 {
        self.qdd[k][l]
    }

    /// Lane `l`'s held effort on dof `k` (N·m or N, saturated).
    pub fn effort(&self, k: usize, l: usize) -> f64 {
        self.effort[k][l]
    }
}
