//! The excitation task of `AariaExcite-v0`: the kinematics are known, the agent chooses the
//! excitation, and the environment identifies the rest by least squares as the data come in.
//!
//! **Parameters** `θ` (length `10·n_bodies + nv`): the standard inertial parameters of every body
//! ([`aaria_dynamics::PARAMS_PER_BODY`] each, in that order; the payload is part of the tool's
//! body) and then the viscous damping of every joint. Joint efforts are linear in them:
//! `τ = Y(q, q̇, q̈)·π + diag(q̇)·b` — one row `φ_k` per joint.
//!
//! **Measurements**, after every control step: the state `(q, q̇, q̈)` exactly and the actuator
//! efforts with Gaussian noise of standard deviation `σ_k = effort_noise · scale_k` (the action
//! scale of joint `k`, N·m or N).
//!
//! **Estimate**: the posterior mean under a Gaussian prior `N(θ₀, diag(s²))`,
//! `θ̂ = A⁻¹·r`, `A = diag(1/s²) + Σ φφᵀ/σ²`, `r = diag(1/s²)·θ₀ + Σ φ·τ̃/σ²` (ridge regression
//! toward the prior, defined from the first step). `θ₀` is the parameters of the *nominal
//! robot*: the known kinematics with the spec's mean link density, payload and damping
//! ([`Nominal`]); `s_j = |θ₀_j| + 0.1·m_j`, `m_j` the largest `|θ₀|` of the body's parameters of
//! the same kind (mass; first moments; inertia), and `s = b₀ + 0.1` for a damping.
//!
//! **Error**: on `V` joint states drawn per episode (positions within the limits and ±π,
//! velocities ±2 rad/s or ±0.5 m/s, accelerations ±10 rad/s² or ±2 m/s²), the relative error of
//! the efforts the estimate predicts, `e = ‖Φ_val·(θ̂ − θ)‖ / ‖Φ_val·θ‖`, each row over its `σ_k`:
//! 1 predicts nothing, 0 exactly. Parameters the efforts do not depend on do not count.

use crate::task::sysid::PRIOR_DRAWS;
use aaria_dynamics::{Data, DynamicsError, JointKind, Model, PARAMS_PER_BODY, inertial_parameters, regressor};
use aaria_robot::MAX_DOF;
use aaria_robot::SpecError;
use aaria_robot::{JointDescription, JointType, PayloadDescription, RobotDescription};
use aaria_robot::{RobotSpec, Stream};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

/// Most validation states a spec may ask for.
pub const MAX_VALIDATION_STATES: usize = 1024;

/// Values of the `information` observation part with `slots` joint slots: [`PARAMS_PER_BODY`]
/// per body slot, then one damping per joint slot (66 for six slots).
pub fn information_size(slots: usize) -> usize {
    (PARAMS_PER_BODY + 1) * slots
}

/// Values of the `dh` observation part with `slots` joint slots: per joint slot `[type, alpha, a,
/// theta, d]` (type 1 revolute, −1 prismatic, 0.5 fixed, 0 no joint), then the tool's `[alpha,
/// a, theta, d]` (34 for six slots).
pub fn kinematics_size(slots: usize) -> usize {
    5 * slots + 4
}

/// Writes the known kinematics of `robot` (see [`kinematics_size`]; the slots follow from the
/// length of `dst`) into `dst`, rad and m.
pub(crate) fn write_kinematics(robot: &RobotDescription, dst: &mut [f32]) {
    let slots = (dst.len() - 4) / 5;
    for (slot, joint) in dst.chunks_exact_mut(5).zip(&robot.joints).take(slots) {
        let kind = match joint.kind {
            JointType::Revolute => 1.0,
            JointType::Prismatic => -1.0,
            JointType::Fixed => 0.5,
        };
        slot.copy_from_slice(&[kind, joint.alpha, joint.a, joint.theta, joint.d].map(|v| v as f32));
    }
    let tool = robot.tool.unwrap_or_default();
    dst[5 * slots..].copy_from_slice(&[tool.alpha, tool.a, tool.theta, tool.d].map(|v| v as f32));
}

/// The spec's mean values of what the excitation task does not know.
#[derive(Clone, Debug, PartialEq)]
pub struct Nominal {
    /// Mean density of the links with geometry, kg/m³.
    pub density: f64,
    /// Mean payload (absent counts as a zero mass), in the payload description's fields.
    pub payload: PayloadDescription,
    /// Mean viscous damping of revolute and prismatic joints, N·m·s/rad and N·s/m.
    pub damping: [f64; 2],
    /// Per joint index, the mean of the explicit mass, COM and inertia (joints without `link`).
    explicit: Vec<ExplicitMean>,
}

#[derive(Clone, Debug, Default, PartialEq)]
struct ExplicitMean {
    count: usize,
    mass: f64,
    com: [f64; 3],
    inertia: [[f64; 3]; 3],
}

fn kind_slot(kind: JointType) -> usize {
    usize::from(kind == JointType::Prismatic)
}

impl Nominal {
    /// Means over [`PRIOR_DRAWS`] robots of the spec (structure seeds 0, 1, …).
    pub fn from_robots(robots: &RobotSpec) -> Result<Self, SpecError> {
        let (mut density, mut damping) = ((0.0, 0usize), [(0.0, 0usize); 2]);
        let mut payload = PayloadDescription { mass: 0.0, com: [0.0; 3], inertia: [[0.0; 3]; 3] };
        let mut explicit: Vec<ExplicitMean> = Vec::new();
        for seed in 0..PRIOR_DRAWS {
            let robot = robots.sample(seed)?;
            for (i, joint) in robot.joints.iter().enumerate() {
                let slot = &mut damping[kind_slot(joint.kind)];
                *slot = (slot.0 + joint.damping, slot.1 + 1);
                match (&joint.link, joint.mass) {
                    (Some(link), _) => density = (density.0 + link.density, density.1 + 1),
                    (None, mass) => {
                        if explicit.len() <= i {
                            explicit.resize(i + 1, ExplicitMean::default());
                        }
                        add_explicit(&mut explicit[i], mass.unwrap_or(0.0), joint);
                    }
                }
            }
            if let Some(p) = &robot.payload {
                payload.mass += p.mass;
                add_scaled(payload.com.as_mut_slice(), &p.com, 1.0);
                add_scaled(payload.inertia.as_flattened_mut(), p.inertia.as_flattened(), 1.0);
            }
        }
        let mean = |(sum, count): (f64, usize)| if count > 0 { sum / count as f64 } else { 0.0 };
        let draws = PRIOR_DRAWS as f64;
        payload.mass /= draws;
        payload.com.iter_mut().chain(payload.inertia.as_flattened_mut()).for_each(|v| *v /= draws);
        for e in &mut explicit {
            let n = e.count.max(1) as f64;
            e.mass /= n;
            e.com.iter_mut().chain(e.inertia.as_flattened_mut()).for_each(|v| *v /= n);
        }
        Ok(Self { density: mean(density), payload, damping: damping.map(mean), explicit })
    }

    /// `robot` (its kinematics, geometry and limits) with the unknowns at their means.
    pub fn robot(&self, robot: &RobotDescription) -> RobotDescription {
        let mut nominal = robot.clone();
        for (i, joint) in nominal.joints.iter_mut().enumerate() {
            joint.damping = self.damping[kind_slot(joint.kind)];
            match (&mut joint.link, self.explicit.get(i)) {
                (Some(link), _) => link.density = self.density,
                (None, Some(mean)) => {
                    joint.mass = Some(mean.mass);
                    joint.com = Some(mean.com);
                    joint.inertia = Some(mean.inertia);
                }
                (None, None) => {}
            }
        }
        nominal.payload = (self.payload.mass > 0.0).then_some(self.payload);
        nominal
    }
}

fn add_explicit(mean: &mut ExplicitMean, mass: f64, joint: &JointDescription) {
    mean.count += 1;
    mean.mass += mass;
    add_scaled(&mut mean.com, &joint.com.unwrap_or([0.0; 3]), 1.0);
    add_scaled(mean.inertia.as_flattened_mut(), joint.inertia.unwrap_or([[0.0; 3]; 3]).as_flattened(), 1.0);
}

fn add_scaled(out: &mut [f64], values: &[f64], scale: f64) {
    for (o, v) in out.iter_mut().zip(values) {
        *o += scale * v;
    }
}

/// The parameter vector `θ` of a model: inertial parameters of every body, then damping.
fn parameters(model: &Model) -> Vec<f64> {
    let mut theta = inertial_parameters(model);
    theta.extend((0..model.nv()).map(|k| model.joint_of_dof(k).damping));
    theta
}

/// Prior standard deviations `s` around the nominal parameters `theta0` (see the module docs).
fn prior_spread(theta0: &[f64], n_bodies: usize) -> Vec<f64> {
    const KINDS: [std::ops::Range<usize>; 3] = [0..1, 1..4, 4..10];
    let mut spread = vec![0.0; theta0.len()];
    for b in 0..n_bodies {
        let body = &theta0[b * PARAMS_PER_BODY..(b + 1) * PARAMS_PER_BODY];
        for kind in KINDS {
            let largest = body[kind.clone()].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            for p in kind {
                spread[b * PARAMS_PER_BODY + p] = body[p].abs() + 0.1 * largest + f64::MIN_POSITIVE.sqrt();
            }
        }
    }
    for j in n_bodies * PARAMS_PER_BODY..theta0.len() {
        spread[j] = theta0[j].abs() + 0.1;
    }
    spread
}

/// Adds `weight · row·rowᵀ` to the row-major square matrix `out`.
fn add_outer(out: &mut [f64], row: &[f64], weight: f64) {
    let n = row.len();
    for (i, &ri) in row.iter().enumerate() {
        if ri == 0.0 {
            continue;
        }
        let w = weight * ri;
        for (o, &rj) in out[i * n..(i + 1) * n].iter_mut().zip(row) {
            *o += w * rj;
        }
    }
}

/// `xᵀ·M·x` for a row-major square `M`.
fn quadratic_form(m: &[f64], x: &[f64]) -> f64 {
    let n = x.len();
    (0..n).map(|i| x[i] * m[i * n..(i + 1) * n].iter().zip(x).map(|(a, b)| a * b).sum::<f64>()).sum()
}

/// What the estimator needs to know about the episode.
#[derive(Clone, Copy, Debug)]
pub struct EstimatorSettings {
    /// Effort noise over the action scale.
    pub effort_noise: f64,
    /// Validation states.
    pub validation_states: usize,
    /// Action scale of each joint, N·m or N.
    pub effort_scale: [f64; MAX_DOF],
}

/// The running least-squares estimate of one episode (see the module docs). Buffers are
/// allocated once per episode; a sample allocates nothing.
#[derive(Debug)]
pub struct Estimator {
    n_bodies: usize,
    /// Noise standard deviation of each joint's effort, N·m or N.
    sigma: [f64; MAX_DOF],
    prior_mean: Vec<f64>,
    prior_precision: Vec<f64>,
    /// `A`, row-major `n × n`.
    information: Vec<f64>,
    /// `r`.
    moment: Vec<f64>,
    estimate: Vec<f64>,
    truth: Vec<f64>,
    /// `Φ_valᵀ·Φ_val` (rows over their σ), row-major `n × n`.
    validation_gram: Vec<f64>,
    truth_energy: f64,
    factor: Vec<f64>,
    row: Vec<f64>,
    data: Data,
    rng: Pcg64,
    /// Samples added.
    pub(crate) samples: usize,
    /// `e` of the current estimate.
    pub(crate) error: f64,
}

impl Estimator {
    /// Samples added.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// `e` of the current estimate: its normalised error.
    pub fn error(&self) -> f64 {
        self.error
    }

    /// The estimator of an episode of `model` (the truth) whose known part is `nominal` (the
    /// same kinematics, the unknowns at the spec's means); draws the validation states and the
    /// measurement noise from `seed`'s estimation stream.
    pub fn new(model: &Model, nominal: &Model, settings: &EstimatorSettings, seed: u64) -> Result<Self, SpecError> {
        let (nb, nv) = (model.n_bodies(), model.nv());
        if nb > MAX_DOF {
            return Err(SpecError::invalid(
                "robot.joints",
                format!("the excitation task needs at most {MAX_DOF} bodies"),
            ));
        }
        let prior_mean = parameters(nominal);
        let prior_precision: Vec<f64> = prior_spread(&prior_mean, nb).iter().map(|s| 1.0 / (s * s)).collect();
        let n = prior_mean.len();
        let mut information = vec![0.0; n * n];
        for j in 0..n {
            information[j * n + j] = prior_precision[j];
        }
        let moment = prior_mean.iter().zip(&prior_precision).map(|(m, p)| m * p).collect();
        let sigma = std::array::from_fn(|k| settings.effort_noise * settings.effort_scale[k].max(f64::MIN_POSITIVE));
        let mut estimator = Self {
            n_bodies: nb,
            sigma,
            estimate: prior_mean.clone(),
            truth: parameters(model),
            prior_mean,
            prior_precision,
            information,
            moment,
            validation_gram: vec![0.0; n * n],
            truth_energy: 0.0,
            factor: vec![0.0; n * n],
            row: vec![0.0; n],
            data: Data::new(model),
            rng: Stream::Estimation.rng(seed),
            samples: 0,
            error: 1.0,
        };
        estimator
            .draw_validation(model, settings.validation_states, nv)
            .map_err(|e| SpecError::invalid("robot", e.to_string()))?;
        estimator.error = estimator.error_of_estimate();
        Ok(estimator)
    }

    /// Draws the validation states and accumulates their Gram matrix.
    fn draw_validation(&mut self, model: &Model, states: usize, nv: usize) -> Result<(), DynamicsError> {
        let (mut q, mut qd, mut qdd) = ([0.0; MAX_DOF], [0.0; MAX_DOF], [0.0; MAX_DOF]);
        for _ in 0..states {
            for k in 0..nv {
                let joint = model.joint_of_dof(k);
                let pi = std::f64::consts::PI;
                let (lo, hi) = (joint.limits[0].max(-pi), joint.limits[1].min(pi));
                let (v, a) = if joint.kind == JointKind::Prismatic { (0.5, 2.0) } else { (2.0, 10.0) };
                q[k] = if hi > lo { self.rng.random_range(lo..hi) } else { lo };
                qd[k] = self.rng.random_range(-v..v);
                qdd[k] = self.rng.random_range(-a..a);
            }
            regressor(model, &mut self.data, &q[..nv], &qd[..nv], &qdd[..nv])?;
            for k in 0..nv {
                self.fill_row(k, qd[k]);
                add_outer(&mut self.validation_gram, &self.row, 1.0 / (self.sigma[k] * self.sigma[k]));
            }
        }
        self.truth_energy = quadratic_form(&self.validation_gram, &self.truth);
        Ok(())
    }

    /// Row `k` of the regressor in `self.data` with the damping column, into `self.row`.
    fn fill_row(&mut self, k: usize, qd_k: f64) {
        let (n, cols) = (self.row.len(), PARAMS_PER_BODY * self.n_bodies);
        self.row[..cols].copy_from_slice(&self.data.regressor[k * cols..(k + 1) * cols]);
        self.row[cols..n].fill(0.0);
        self.row[cols + k] = qd_k;
    }

    /// Adds the measurement at state `(q, qd, qdd)` under actuator efforts `tau` (exact; the
    /// estimator adds its noise) and updates the estimate and its error.
    pub fn add_sample(
        &mut self,
        model: &Model,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &[f64],
    ) -> Result<(), DynamicsError> {
        regressor(model, &mut self.data, q, qd, qdd)?;
        for k in 0..model.nv() {
            self.fill_row(k, qd[k]);
            let noise: f64 = StandardNormal.sample(&mut self.rng);
            let measured = tau[k] + self.sigma[k] * noise;
            let weight = 1.0 / (self.sigma[k] * self.sigma[k]);
            add_outer(&mut self.information, &self.row, weight);
            add_scaled(&mut self.moment, &self.row, weight * measured);
        }
        self.samples += 1;
        self.solve()?;
        self.error = self.error_of_estimate();
        Ok(())
    }

    fn solve(&mut self) -> Result<(), DynamicsError> {
        let n = self.estimate.len();
        self.factor.copy_from_slice(&self.information);
        aaria_dynamics::cholesky_in_place(&mut self.factor, n)?;
        self.estimate.copy_from_slice(&self.moment);
        aaria_dynamics::cholesky_solve(&self.factor, n, &mut self.estimate);
        Ok(())
    }

    fn error_of_estimate(&mut self) -> f64 {
        for ((d, e), t) in self.row.iter_mut().zip(&self.estimate).zip(&self.truth) {
            *d = e - t;
        }
        // The Gram matrix is positive semi-definite, but for an estimate within ~1e-8 of the
        // truth the rounded form can come out a hair below zero: its square root was NaN.
        let energy = quadratic_form(&self.validation_gram, &self.row).max(0.0);
        (energy / self.truth_energy.max(f64::MIN_POSITIVE)).sqrt()
    }

    /// Writes `ln(A_jj · s_j²)` — how much the data have narrowed each parameter's prior, 0 before
    /// any data — into the [`information_size`] slots of `dst` (the joint slots follow from its
    /// length; body `b` parameter `p` at `10·b + p`, the damping of joint `k` at `10·slots + k`;
    /// absent slots left as they are).
    pub fn write_information(&self, dst: &mut [f32]) {
        let n = self.estimate.len();
        let cols = PARAMS_PER_BODY * self.n_bodies;
        let slots = dst.len() / (PARAMS_PER_BODY + 1);
        for j in 0..n {
            let slot = if j < cols { j } else { PARAMS_PER_BODY * slots + (j - cols) };
            dst[slot] = (self.information[j * n + j] / self.prior_precision[j]).ln() as f32;
        }
    }

    /// What the samples so far have changed, as plain data.
    pub(crate) fn running_state(&self) -> EstimatorState {
        EstimatorState {
            information: self.information.clone(),
            moment: self.moment.clone(),
            estimate: self.estimate.clone(),
            rng: self.rng.clone(),
            samples: self.samples,
            error: self.error,
        }
    }

    /// Continues from `state` (of an estimator of the same robot); on error (the field and why)
    /// nothing changes.
    pub(crate) fn set_running_state(&mut self, state: &EstimatorState) -> Result<(), (&'static str, String)> {
        let n = self.estimate.len();
        for (name, got, want) in [
            ("information", state.information.len(), n * n),
            ("moment", state.moment.len(), n),
            ("estimate", state.estimate.len(), n),
        ] {
            if got != want {
                return Err((name, format!("expected {want} values, got {got}")));
            }
        }
        self.information.copy_from_slice(&state.information);
        self.moment.copy_from_slice(&state.moment);
        self.estimate.copy_from_slice(&state.estimate);
        (self.rng, self.samples, self.error) = (state.rng.clone(), state.samples, state.error);
        Ok(())
    }

    /// Number of parameters, `10·n_bodies + nv`.
    pub fn n_params(&self) -> usize {
        self.estimate.len()
    }

    /// Bodies of the robot (10 parameters each).
    pub fn n_bodies(&self) -> usize {
        self.n_bodies
    }

    /// The current estimate `θ̂`.
    pub fn estimate(&self) -> &[f64] {
        &self.estimate
    }

    /// The true parameters `θ`.
    pub fn truth(&self) -> &[f64] {
        &self.truth
    }

    /// The prior mean `θ₀` (the nominal robot's parameters).
    pub fn prior_mean(&self) -> &[f64] {
        &self.prior_mean
    }

    /// The information matrix `A` (row-major, prior included).
    pub fn information(&self) -> &[f64] {
        &self.information
    }

    /// The validation Gram matrix `Φ_valᵀ·Φ_val` the error is measured with (row-major).
    pub fn validation_gram(&self) -> &[f64] {
        &self.validation_gram
    }
}

/// What an [`Estimator`]'s samples have changed, as plain data: the information matrix and
/// moment (prior included), the estimate, the measurement-noise stream and the sample count.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct EstimatorState {
    /// `A`, row-major `n × n`.
    pub information: Vec<f64>,
    /// `r`.
    pub moment: Vec<f64>,
    /// `θ̂`.
    pub estimate: Vec<f64>,
    /// The measurement noise stream where the next sample draws.
    pub rng: Pcg64,
    /// Samples added.
    pub samples: usize,
    /// `e` of the estimate.
    pub error: f64,
}
