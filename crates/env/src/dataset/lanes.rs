//! Four episodes at once: robots of one structure stepped together in the SIMD lanes of
//! [`aaria_dynamics::aba_lanes`], with semi-implicit Euler and implicit damping, or (one-joint
//! robots) the exponential integrator, as the scalar stepper has them. Used for every episode that qualifies ([`qualifies`]); lanes do not
//! interact, so an episode's record does not depend on which episodes share its lanes.

use super::episode::{Episode, EpisodeContext};
use aaria_dynamics::exponential::phi_functions;
use aaria_dynamics::{Actuation, BatchData, Data, DynamicsError, Integrator, JointKind, LANES, Model, aba_lanes, crba};

/// `b/M` of a one-joint robot (its mass matrix is constant), 1/s; zero for other robots.
fn damping_rate(model: &Model) -> f64 {
    if model.nv() != 1 {
        return 0.0;
    }
    let mut data = Data::new(model);
    match crba(model, &mut data, &[0.0]) {
        Ok(m) if m[0] > 0.0 => model.joint_of_dof(0).damping / m[0],
        _ => 0.0,
    }
}

/// True when `episode` can run in lanes: semi-implicit Euler (or the exponential integrator on a
/// one-joint robot, whose mass matrix is constant), no IMUs, no gravity compensation, every joint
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
    let integrator = match ctx.env.simulation.integrator {
        Integrator::SemiImplicitEuler => true,
        Integrator::Exponential => episode.model().nv() == 1,
        Integrator::Rk4 => false,
    };
    integrator && ctx.sensors.is_none() && !ctx.env.action.gravity_compensation && free(episode.model())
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
        let lanes = Lanes::new(structure, &models);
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
    /// Damping rate `b/M` of each lane's joint, 1/s (one-joint robots, exponential integrator).
    rate: [f64; LANES],
    /// The predicted state and its accelerations, and `G` at the start (exponential integrator).
    q_pred: Vec<[f64; LANES]>,
    qd_pred: Vec<[f64; LANES]>,
    qdd_pred: Vec<[f64; LANES]>,
}

impl Lanes {
    fn new(structure: &Model, models: &[&Model; LANES]) -> Self {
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
            net: zeros.clone(),
            damping: per_dof(&|m, k| m.joint_of_dof(k).damping),
            limit: per_dof(&|m, k| m.joint_of_dof(k).effort_limit),
            rate: std::array::from_fn(|l| damping_rate(models[l])),
            q_pred: zeros.clone(),
            qd_pred: zeros.clone(),
            qdd_pred: zeros,
        }
    }

    /// Efforts of the profiles at `t` (saturated) and the net efforts `effort − damping·qd`.
    fn efforts(&mut self, group: &[&Episode], lane_of: &[usize; LANES], c: usize, t: f64) {
        for k in 0..self.n {
            for l in 0..LANES {
                let e = group[lane_of[l]].profile(c, k).value(t).clamp(-self.limit[k][l], self.limit[k][l]);
                self.effort[k][l] = e;
                self.net[k][l] = e - self.damping[k][l] * self.qd[k][l];
            }
        }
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
        let sim = &ctx.env.simulation;
        let h = sim.dt;
        let armature: Vec<[f64; LANES]> = self.damping.iter().map(|b| b.map(|x| h * x)).collect();
        let phi: [[f64; 4]; LANES] = self.rate.map(|r| phi_functions(-h * r));
        let zero = vec![[0.0; LANES]; self.n];
        let width = ctx.channels.channels.len();
        let mut ended = vec![false; group.len()];
        for i in 0..ctx.samples {
            let t0 = i as f64 * ctx.env.control_dt();
            self.efforts(group, lane_of, c, t0);
            data.set_armature(structure, &zero)?;
            aba_lanes(structure, data, &self.q, &self.qd, &self.net, &mut self.qdd)?;
            for (e, out) in outs.iter_mut().enumerate().filter(|(e, _)| !ended[*e]) {
                let row = &mut out[i * width..(i + 1) * width];
                for k in 0..self.n {
                    for (q, v) in
                        [self.effort[k][e], self.q[k][e], self.qd[k][e], self.qdd[k][e]].into_iter().enumerate()
                    {
                        row[ctx.channels.joint_channel(c, q, k)] = v as f32;
                    }
                }
            }
            let exponential = sim.integrator == Integrator::Exponential;
            if !exponential {
                data.set_armature(structure, &armature)?;
            }
            for s in 0..sim.substeps {
                if s > 0 {
                    self.efforts(group, lane_of, c, t0 + s as f64 * h);
                }
                if exponential {
                    let t = t0 + s as f64 * h;
                    let end: [f64; LANES] = std::array::from_fn(|l| {
                        group[lane_of[l]].profile(c, 0).value(t + h).clamp(-self.limit[0][l], self.limit[0][l])
                    });
                    self.exponential_step(structure, data, &phi, &end, h)?;
                } else {
                    self.euler_step(structure, data, h)?;
                }
                self.stop_diverged(lane_of, &mut ended);
            }
        }
        Ok(ended)
    }

    /// One semi-implicit Euler step, damping implicit through the armature `h·b`.
    fn euler_step(&mut self, structure: &Model, data: &mut BatchData, h: f64) -> Result<(), DynamicsError> {
        aba_lanes(structure, data, &self.q, &self.qd, &self.net, &mut self.qdd)?;
        for k in 0..self.n {
            for l in 0..LANES {
                self.qd[k][l] += h * self.qdd[k][l];
                self.q[k][l] += h * self.qd[k][l];
            }
        }
        Ok(())
    }

    /// One exponential (ETD2RK) step of one-joint robots, as [`aaria_dynamics::exponential`]
    /// has it: `qdd = −λ·qd + G`, the damping rate λ = b/M exact, `G` linear over the step.
    /// `phi` holds `(e^{−hλ}, φ1, φ2, φ3)` per lane, `effort_end` the efforts at the end of the
    /// step (the profiles are continuous inputs); the armature must be zero.
    fn exponential_step(
        &mut self,
        structure: &Model,
        data: &mut BatchData,
        phi: &[[f64; 4]; LANES],
        effort_end: &[f64; LANES],
        h: f64,
    ) -> Result<(), DynamicsError> {
        aba_lanes(structure, data, &self.q, &self.qd, &self.net, &mut self.qdd)?;
        for l in 0..LANES {
            let [e, p1, p2, _] = phi[l];
            let g = self.qdd[0][l] + self.rate[l] * self.qd[0][l];
            self.qdd[0][l] = g; // G at the start, kept for the corrector
            self.qd_pred[0][l] = e * self.qd[0][l] + h * p1 * g;
            self.q_pred[0][l] = self.q[0][l] + h * p1 * self.qd[0][l] + h * h * p2 * g;
            self.net[0][l] = effort_end[l] - self.damping[0][l] * self.qd_pred[0][l];
        }
        aba_lanes(structure, data, &self.q_pred, &self.qd_pred, &self.net, &mut self.qdd_pred)?;
        for l in 0..LANES {
            let [_, _, p2, p3] = phi[l];
            let d = self.qdd_pred[0][l] + self.rate[l] * self.qd_pred[0][l] - self.qdd[0][l];
            self.qd[0][l] = self.qd_pred[0][l] + h * p2 * d;
            self.q[0][l] = self.q_pred[0][l] + h * h * p3 * d;
        }
        Ok(())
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
