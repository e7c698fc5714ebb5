//! Four episodes at once: robots of one structure stepped together in the SIMD lanes of
//! [`aaria_dynamics::aba_lanes`], with semi-implicit Euler and implicit damping, or (one-joint
//! robots) the exponential integrator, as the scalar stepper has them. Used for every episode
//! that qualifies ([`qualifies`]); lanes do not
//! interact, so an episode's record does not depend on which episodes share its lanes.

use super::episode::{Episode, EpisodeContext};
use aaria_dynamics::exponential::ModeWeights;
use aaria_dynamics::{
    Actuation, BatchData, DynamicsError, Integrator, JointKind, LANES, Model, SingleJoint, aba_lanes, damped_net_lanes,
    euler_step_lanes,
};

/// True when `episode` can run in lanes: semi-implicit Euler (or the exponential integrator on a
/// one-joint robot, in closed form: [`SingleJoint`]), no IMUs nor tool position, no gravity
/// compensation, every joint
/// torque-controlled and movable, no friction, no position limits.
pub(super) fn qualifies(ctx: &EpisodeContext<'_>, episode: &Episode) -> bool {
    let free = |m: &Model| {
        m.joints().iter().all(|j| {
            j.kind != JointKind::Fixed
                && j.actuation == Actuation::Effort
                && j.friction == 0.0
                && j.limits[0] == f64::NEG_INFINITY
                && j.limits[1] == f64::INFINITY
        })
    };
    let integrator = match ctx.setup.simulation.integrator {
        Integrator::SemiImplicitEuler => true,
        Integrator::Exponential => SingleJoint::new(episode.model()).is_some(),
        Integrator::Rk4 => false,
    };
    integrator
        && ctx.sensors.is_none()
        && !ctx.channels.tool
        && !ctx.setup.action.gravity_compensation
        && free(episode.model())
}

/// Every lane's robot in closed form, when each has one.
fn single_joints(models: &[&Model; LANES]) -> Option<[SingleJoint; LANES]> {
    let joints = models.map(SingleJoint::new);
    joints.iter().all(Option::is_some).then(|| joints.map(|j| j.expect("checked above")))
}

/// Joint kinds of a model: episodes with equal keys can share lanes.
pub(super) fn structure_key(model: &Model) -> Vec<JointKind> {
    model.joints().iter().map(|j| j.kind).collect()
}

/// Records copy by copy the episodes `group` (1 to 4 of one structure; short groups repeat their
/// last episode in the spare lanes) into `outs`; returns which diverged.
pub(super) fn record_group(
    ctx: &EpisodeContext<'_>,
    group: &[&Episode],
    outs: &mut [&mut [f32]],
) -> Result<Vec<bool>, DynamicsError> {
    let lane_of: [usize; LANES] = std::array::from_fn(|l| l.min(group.len() - 1));
    let models = lane_of.map(|i| group[i].model());
    let structure = models[0];
    let mut data = BatchData::new(structure);
    data.set_lanes(structure, models)?;
    let mut diverged = vec![false; group.len()];
    for c in 0..ctx.dataset.copies.len() {
        let lanes = Lanes::new(structure, &models, ctx.setup.simulation.integrator);
        let ended = lanes.run(ctx, c, &mut data, group, &lane_of, outs)?;
        for (d, e) in diverged.iter_mut().zip(ended) {
            *d |= e;
        }
    }
    Ok(diverged)
}

/// The state of four robots, per degree of freedom and lane.
struct Lanes {
    n: usize,
    q: Vec<[f64; LANES]>,
    qd: Vec<[f64; LANES]>,
    qdd: Vec<[f64; LANES]>,
    effort: Vec<[f64; LANES]>,
    net: Vec<[f64; LANES]>,
    damping: Vec<[f64; LANES]>,
    limit: Vec<[f64; LANES]>,
    /// Each lane's robot in closed form (one-joint robots, exponential integrator).
    single: Option<[SingleJoint; LANES]>,
    /// The efforts at the end of the last exponential step (the next one's start).
    effort_end: [f64; LANES],
}

impl Lanes {
    fn new(structure: &Model, models: &[&Model; LANES], integrator: Integrator) -> Self {
        let n = structure.nv();
        let per_dof = |f: &dyn Fn(&Model, usize) -> f64| -> Vec<[f64; LANES]> {
            (0..n).map(|k| std::array::from_fn(|l| f(models[l], k))).collect()
        };
        let zeros = vec![[0.0; LANES]; n];
        Self {
            n,
            q: zeros.clone(),
            qd: zeros.clone(),
            qdd: zeros.clone(),
            effort: zeros.clone(),
            net: zeros,
            effort_end: [0.0; LANES],
            damping: per_dof(&|m, k| m.joint_of_dof(k).damping),
            limit: per_dof(&|m, k| m.joint_of_dof(k).effort_limit),
            single: single_joints(models).filter(|_| integrator == Integrator::Exponential),
        }
    }

    /// Efforts of the profiles at `t` (saturated) and the net efforts `effort − damping·qd`.
    fn efforts(&mut self, group: &[&Episode], lane_of: &[usize; LANES], c: usize, t: f64) {
        for k in 0..self.n {
            for l in 0..LANES {
                self.effort[k][l] = group[lane_of[l]].profile(c, k).value(t).clamp(-self.limit[k][l], self.limit[k][l]);
            }
        }
        damped_net_lanes(&self.effort, &self.damping, &self.qd, &mut self.net);
    }

    fn run(
        mut self,
        ctx: &EpisodeContext<'_>,
        c: usize,
        data: &mut BatchData,
        group: &[&Episode],
        lane_of: &[usize; LANES],
        outs: &mut [&mut [f32]],
    ) -> Result<Vec<bool>, DynamicsError> {
        let structure = group[0].model();
        let sim = &ctx.setup.simulation;
        let h = sim.dt;
        let single = self.single;
        let weights = single.map(|joints| joints.map(|j| ModeWeights::new(j.damping_rate(), h)));
        let armature: Vec<[f64; LANES]> = self.damping.iter().map(|b| b.map(|x| h * x)).collect();
        let zero = vec![[0.0; LANES]; self.n];
        let width = ctx.channels.channels.len();
        let mut ended = vec![false; group.len()];
        for i in 0..ctx.samples {
            let t0 = i as f64 * ctx.setup.control_dt();
            self.efforts(group, lane_of, c, t0);
            self.sample_accelerations(structure, data, single.as_ref(), &zero)?;
            for (e, out) in outs.iter_mut().enumerate().filter(|(e, _)| !ended[*e]) {
                let row = &mut out[i * width..(i + 1) * width];
                for k in 0..self.n {
                    let tau = group[e].received_effort(k, self.effort[k][e], self.qd[k][e]);
                    for (q, v) in [tau, self.q[k][e], self.qd[k][e], self.qdd[k][e]].into_iter().enumerate() {
                        row[ctx.channels.joint_channel(c, q, k)] = v as f32;
                    }
                }
            }
            if single.is_none() {
                data.set_armature(structure, &armature)?;
            }
            for s in 0..sim.substeps {
                let t = t0 + s as f64 * h;
                if let (Some(joints), Some(weights)) = (&single, &weights) {
                    if s == 0 {
                        self.effort_end = self.effort[0];
                    }
                    self.exponential_step(joints, weights, group, lane_of, c, t, h);
                } else {
                    if s > 0 {
                        self.efforts(group, lane_of, c, t);
                    }
                    euler_step_lanes(structure, data, &mut self.q, &mut self.qd, &self.net, &mut self.qdd, h)?;
                }
                self.stop_diverged(lane_of, &mut ended);
            }
        }
        Ok(ended)
    }

    /// The accelerations at the sample (under `net`, no armature) into `qdd`.
    fn sample_accelerations(
        &mut self,
        structure: &Model,
        data: &mut BatchData,
        single: Option<&[SingleJoint; LANES]>,
        zero: &[[f64; LANES]],
    ) -> Result<(), DynamicsError> {
        if let Some(joints) = single {
            for (l, joint) in joints.iter().enumerate() {
                self.qdd[0][l] = joint.acceleration(self.q[0][l], self.qd[0][l], self.effort[0][l]);
            }
            return Ok(());
        }
        data.set_armature(structure, zero)?;
        aba_lanes(structure, data, &self.q, &self.qd, &self.net, &mut self.qdd)
    }

    /// One exponential step of each lane's one-joint robot from `t` (s) to `t + h`, in closed
    /// form ([`SingleJoint::exponential_step`] with each lane's `weights` for `h`), the profiles
    /// evaluated at the stage times (they are continuous inputs; the start's is `effort_end`).
    fn exponential_step(
        &mut self,
        joints: &[SingleJoint; LANES],
        weights: &[ModeWeights; LANES],
        group: &[&Episode],
        lane_of: &[usize; LANES],
        c: usize,
        t: f64,
        h: f64,
    ) {
        for (l, joint) in joints.iter().enumerate() {
            let limit = self.limit[0][l];
            let profile = group[lane_of[l]].profile(c, 0);
            let [middle, end] = [0.5, 1.0].map(|s| profile.value(t + s * h).clamp(-limit, limit));
            let effort = [self.effort_end[l], middle, end];
            self.effort_end[l] = end;
            (self.q[0][l], self.qd[0][l]) = joint.exponential_step(&weights[l], self.q[0][l], self.qd[0][l], effort);
        }
    }

    /// Marks lanes whose state is no longer finite as ended and puts them back at rest (so a
    /// non-finite lane cannot make the shared sweep fail); their later samples stay zero.
    fn stop_diverged(&mut self, lane_of: &[usize; LANES], ended: &mut [bool]) {
        for l in 0..LANES {
            if (0..self.n).any(|k| !(self.q[k][l].is_finite() && self.qd[k][l].is_finite())) {
                ended[lane_of[l]] = true;
                for k in 0..self.n {
                    self.q[k][l] = 0.0;
                    self.qd[k][l] = 0.0;
                }
            }
        }
    }
}
