//! Derivatives of the step: the Jacobian of one control step ([`crate::advance`]) of the
//! semi-implicit Euler and RK4 integrators, and the forward sensitivities of a rollout, with
//! respect to the state, the held efforts, the standard inertial parameters and the joints'
//! viscous damping — exact for the discrete map the integrators compute, not for the continuous
//! flow.
//!
//! Each stage of an integrator evaluates `q̈ = (M + diag(a))⁻¹ (τ − b∘q̇ − h(q, q̇))` (`a` the
//! armature that makes its damping implicit: `h·b` for Euler; for RK4 what a joint needs so that
//! `h·b/D ≤ 2`, usually none), i.e. the root of `r = RNEA(q, q̇, q̈; π) + a∘q̈ + b∘q̇ − τ = 0`.
//! Its tangent along a column `x` is `∂q̈ = −(M + diag(a))⁻¹ (∂r/∂q·∂q + ∂r/∂q̇·∂q̇ + ∂r/∂x)` with
//! `∂r/∂q`, `∂r/∂q̇` from [`crate::rnea_derivatives`] (plus `diag(b)`), `∂r/∂π = Y(q, q̇, q̈)` (the
//! [`crate::regressor`]), `∂r/∂b_k = q̇_k + (∂a_k/∂b_k)·q̈_k` and `∂r/∂τ_k = −1` for an effort
//! inside its limit (0 when saturated). The stage tangents are combined as the stages are.
//!
//! Not differentiated: the change with `q` of RK4's stiff-damping armature where it acts (held
//! at its value), and the impulse phases (Coulomb friction, position limits): a step in which
//! one changed the state is reported as an *event*, its derivatives those of the smooth
//! dynamics alone. The exponential integrator and motion-controlled joints are refused.

use crate::aba::{Armature, Sweep, sweep_unchecked};
use crate::data::{BaseMotion, Data};
use crate::error::{DynamicsError, check_len};
use crate::integrate::{Integrator, StepOptions, end_step, finish_substep, prepare_advance, stage_input};
use crate::integrate::{NoDrive, State, evaluate_state};
use crate::model::{Actuation, JointKind, Model};
use crate::regressor::regressor_from_motion;
use crate::rollout::{Trajectory, check_rollout, held_effort, start};
use crate::{cholesky_in_place, cholesky_solve, rnea_derivatives};
use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

/// The columns of a sensitivity, in this order: the initial positions and velocities (`nv` each),
/// optionally the held efforts (`nv`), the standard inertial parameters (`10·n_bodies`, as
/// [`crate::inertial_parameters`]) and the joints' viscous damping (`nv`, by degree of freedom).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Columns {
    nv: usize,
    parameters: usize,
    effort: bool,
}

impl Columns {
    /// The columns of `model`'s sensitivities, with the efforts' block when `effort`.
    pub fn new(model: &Model, effort: bool) -> Self {
        Self { nv: model.nv(), parameters: crate::PARAMS_PER_BODY * model.n_bodies(), effort }
    }

    /// Number of columns.
    pub fn len(&self) -> usize {
        self.nv * (3 + usize::from(self.effort)) + self.parameters
    }

    /// Always false: a robot has at least one column (its damping's block may be empty only with
    /// no degree of freedom, where every block is).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The columns of the initial positions.
    pub fn q(&self) -> Range<usize> {
        0..self.nv
    }

    /// The columns of the initial velocities.
    pub fn qd(&self) -> Range<usize> {
        self.nv..2 * self.nv
    }

    /// The columns of the held efforts (empty without them).
    pub fn effort(&self) -> Range<usize> {
        2 * self.nv..2 * self.nv + if self.effort { self.nv } else { 0 }
    }

    /// The columns of the standard inertial parameters.
    pub fn parameters(&self) -> Range<usize> {
        let start = self.effort().end;
        start..start + self.parameters
    }

    /// The columns of the viscous damping.
    pub fn damping(&self) -> Range<usize> {
        let start = self.parameters().end;
        start..start + self.nv
    }
}

/// The tangents of a state along every column: `q` and `qd`, row-major `nv × columns`.
#[derive(Clone, Debug)]
pub struct Tangents {
    /// `∂q/∂x`, row `k` the position of degree of freedom `k`.
    pub q: Vec<f64>,
    /// `∂q̇/∂x`.
    pub qd: Vec<f64>,
}

impl Tangents {
    /// The tangents of the initial state: the identity in the state's columns, zero elsewhere.
    pub fn identity(columns: Columns) -> Self {
        let (n, m) = (columns.nv, columns.len());
        let mut t = Self { q: vec![0.0; n * m], qd: vec![0.0; n * m] };
        for k in 0..n {
            t.q[k * m + columns.q().start + k] = 1.0;
            t.qd[k * m + columns.qd().start + k] = 1.0;
        }
        t
    }
}

/// Work space of [`advance_with_tangents`] for one model and set of columns (allocated once).
#[derive(Clone, Debug)]
pub struct SensitivityWork {
    columns: Columns,
    /// The stage state and its tangents.
    q: Vec<f64>,
    qd: Vec<f64>,
    stage: Tangents,
    /// Per RK4 stage, its velocities and accelerations (the slopes of `q` and `q̇`).
    stage_qd: [Vec<f64>; 4],
    stage_qdd: [Vec<f64>; 4],
    /// Per stage, the tangents of the slopes of `q` and `q̇` (`nv × columns`).
    k_q: [Vec<f64>; 4],
    k_qd: [Vec<f64>; 4],
    /// The tangents of the last stage's accelerations (`nv × columns`).
    slope: Vec<f64>,
    /// `∂r/∂q`, `∂r/∂q̇` (`nv × nv`), the stage's armature, accelerations and one column.
    dr_dq: Vec<f64>,
    dr_dqd: Vec<f64>,
    armature: Vec<f64>,
    qdd: Vec<f64>,
    column: Vec<f64>,
    /// The state before the impulse phases of a substep.
    before: State,
}

impl SensitivityWork {
    /// A work space for `model` and `columns`.
    pub fn new(model: &Model, columns: Columns) -> Self {
        let (n, m) = (model.nv(), columns.len());
        let zeros = |len: usize| vec![0.0; len];
        Self {
            columns,
            q: zeros(n),
            qd: zeros(n),
            stage: Tangents { q: zeros(n * m), qd: zeros(n * m) },
            stage_qd: std::array::from_fn(|_| zeros(n)),
            stage_qdd: std::array::from_fn(|_| zeros(n)),
            k_q: std::array::from_fn(|_| zeros(n * m)),
            k_qd: std::array::from_fn(|_| zeros(n * m)),
            slope: zeros(n * m),
            dr_dq: zeros(n * n),
            dr_dqd: zeros(n * n),
            armature: zeros(n),
            qdd: zeros(n),
            column: zeros(n),
            before: State { t: 0.0, q: zeros(n), qd: zeros(n) },
        }
    }
}

/// [`crate::advance`] on a fixed base (no drive) with the tangents of the state carried along:
/// on return `state` is exactly what `advance` gives and `tangents` holds its derivatives along
/// `work`'s columns (the efforts' columns, if any, being the efforts held over this call).
/// Returns true when an impulse phase (friction, a position limit) changed the state in one of
/// the substeps: the tangents then hold the smooth dynamics' derivatives only.
pub fn advance_with_tangents(
    model: &Model,
    data: &mut Data,
    state: &mut State,
    effort: &[f64],
    opts: &StepOptions,
    tangents: &mut Tangents,
    work: &mut SensitivityWork,
) -> Result<bool, DynamicsError> {
    check_differentiable(model, opts)?;
    let (n, m) = (model.nv(), work.columns.len());
    check_len("tangents.q", &tangents.q, n * m)?;
    check_len("tangents.qd", &tangents.qd, n * m)?;
    if work.columns != Columns::new(model, work.columns.effort) {
        return Err(DynamicsError::BadOption("work: made for another model"));
    }
    data.base = BaseMotion::FIXED;
    prepare_advance(model, data, state, effort, &NoDrive, opts)?;
    let mut event = false;
    for _ in 0..opts.substeps {
        let h = opts.dt;
        match opts.integrator {
            Integrator::SemiImplicitEuler => euler_tangents(model, data, state, effort, h, tangents, work)?,
            _ => rk4_tangents(model, data, state, effort, h, tangents, work)?,
        }
        end_step(data, state, &NoDrive, h);
        work.before.clone_from(state);
        finish_substep(model, data, state, h, opts.integrator)?;
        event |= work.before.q != state.q || work.before.qd != state.qd;
    }
    Ok(event)
}

/// Refuses what the step's derivatives do not cover.
fn check_differentiable(model: &Model, opts: &StepOptions) -> Result<(), DynamicsError> {
    if opts.integrator == Integrator::Exponential {
        return Err(DynamicsError::BadOption(
            "integrator: derivatives of the step exist for `rk4` and `euler`, not `exponential`",
        ));
    }
    let prescribed = |j: &crate::model::Joint| j.kind != JointKind::Fixed && j.actuation == Actuation::Motion;
    if model.joints.iter().any(prescribed) {
        return Err(DynamicsError::BadOption("robot: derivatives of the step need every joint effort-controlled"));
    }
    Ok(())
}

/// One semi-implicit Euler substep (`q̇ += h·q̈; q += h·q̇`) of `state` and its tangents.
fn euler_tangents(
    model: &Model,
    data: &mut Data,
    state: &mut State,
    effort: &[f64],
    h: f64,
    tangents: &mut Tangents,
    work: &mut SensitivityWork,
) -> Result<(), DynamicsError> {
    let n = model.nv();
    work.q.copy_from_slice(&state.q);
    work.qd.copy_from_slice(&state.qd);
    work.stage.q.copy_from_slice(&tangents.q);
    work.stage.qd.copy_from_slice(&tangents.qd);
    stage_tangents(model, data, effort, Armature::ImplicitDamping(h), work)?;
    for k in 0..n {
        state.qd[k] += h * work.qdd[k];
        state.q[k] += h * state.qd[k];
    }
    for (i, (tq, tqd)) in tangents.q.iter_mut().zip(tangents.qd.iter_mut()).enumerate() {
        *tqd += h * work.slope[i];
        *tq += h * *tqd;
    }
    Ok(())
}

/// One RK4 substep of `state` (the same operations as [`crate::advance`]'s) and its tangents.
fn rk4_tangents(
    model: &Model,
    data: &mut Data,
    state: &mut State,
    effort: &[f64],
    h: f64,
    tangents: &mut Tangents,
    work: &mut SensitivityWork,
) -> Result<(), DynamicsError> {
    let n = model.nv();
    let fractions = [0.0, 0.5, 0.5, 1.0];
    for s in 0..4 {
        for k in 0..n {
            let (dq, dqd) = if s == 0 { (0.0, 0.0) } else { (work.stage_qd[s - 1][k], work.stage_qdd[s - 1][k]) };
            work.q[k] = state.q[k] + fractions[s] * h * dq;
            work.qd[k] = state.qd[k] + fractions[s] * h * dqd;
        }
        for i in 0..tangents.q.len() {
            let (dq, dqd) = if s == 0 { (0.0, 0.0) } else { (work.k_q[s - 1][i], work.k_qd[s - 1][i]) };
            work.stage.q[i] = tangents.q[i] + fractions[s] * h * dq;
            work.stage.qd[i] = tangents.qd[i] + fractions[s] * h * dqd;
        }
        stage_tangents(model, data, effort, Armature::StiffDamping(h), work)?;
        work.k_qd[s].copy_from_slice(&work.slope);
        work.stage_qd[s].copy_from_slice(&work.qd);
        work.stage_qdd[s].copy_from_slice(&work.qdd);
        work.k_q[s].copy_from_slice(&work.stage.qd);
    }
    let combine = |k: &[Vec<f64>; 4], i: usize| h / 6.0 * (k[0][i] + 2.0 * (k[1][i] + k[2][i]) + k[3][i]);
    for k in 0..n {
        state.q[k] += combine(&work.stage_qd, k);
        state.qd[k] += combine(&work.stage_qdd, k);
    }
    for i in 0..tangents.q.len() {
        tangents.q[i] += combine(&work.k_q, i);
        tangents.qd[i] += combine(&work.k_qd, i);
    }
    Ok(())
}

/// The accelerations of the stage at `(work.q, work.qd)` into `work.qdd` (the integrator's own
/// sweep, armature included, under the saturated efforts `prepare_advance` held in `data`), and
/// their tangents along the stage state's tangents `work.stage` into `work.slope` (`nv × columns`).
fn stage_tangents(
    model: &Model,
    data: &mut Data,
    effort: &[f64],
    armature: Armature,
    work: &mut SensitivityWork,
) -> Result<(), DynamicsError> {
    let n = model.nv();
    data.lend(
        |s| &mut s.u,
        |data, u| {
            stage_input(model, &data.scratch.effort, 0.0, &mut work.q, &mut work.qd, &NoDrive, u);
            sweep_unchecked(model, data, &work.q, &work.qd, u, Sweep { hybrid: true, bias: true, armature })
        },
    )?;
    work.qdd.copy_from_slice(&data.qdd);
    armature_values(model, data, armature, &mut work.armature);
    rnea_derivatives(model, data, (&work.q, &work.qd, &work.qdd), &mut work.dr_dq, &mut work.dr_dqd)?;
    for (i, j) in model.joints.iter().enumerate() {
        if let Some(k) = model.dof_of(i) {
            work.dr_dqd[k * n + k] += j.damping;
        }
    }
    // rnea_derivatives left rnea's velocities and accelerations of this stage in data (the
    // regressor's columns come from them) and the mass matrix in data.mass_matrix.
    regressor_from_motion(model, data);
    for k in 0..n {
        data.mass_matrix[k * n + k] += work.armature[k];
    }
    cholesky_in_place(&mut data.mass_matrix, n)?;
    solve_columns(model, data, effort, armature, work);
    Ok(())
}

/// The armature the stage's sweep added at each degree of freedom (from its articulated
/// inertias, as [`crate::aba`] computed it).
fn armature_values(model: &Model, data: &Data, armature: Armature, out: &mut [f64]) {
    for i in 0..model.n_bodies() {
        if let Some(k) = model.dof_of(i) {
            let rigid = data.axis[i].dot(data.u_col[i]);
            out[k] = armature.value(model, i, rigid);
        }
    }
}

/// `work.slope[:, c] = −(M + diag(a))⁻¹ (∂r/∂q·stage.q[:, c] + ∂r/∂q̇·stage.qd[:, c] + ∂r/∂x_c)` for
/// every column `c`, the factor of `M + diag(a)` in `data.mass_matrix`.
fn solve_columns(model: &Model, data: &Data, effort: &[f64], armature: Armature, work: &mut SensitivityWork) {
    let (n, m) = (model.nv(), work.columns.len());
    for k in 0..n {
        for c in 0..m {
            let mut r = 0.0;
            for j in 0..n {
                r +=
                    work.dr_dq[k * n + j] * work.stage.q[j * m + c] + work.dr_dqd[k * n + j] * work.stage.qd[j * m + c];
            }
            work.slope[k * m + c] = r;
        }
    }
    add_direct_terms(model, data, effort, armature, work);
    for c in 0..m {
        for k in 0..n {
            work.column[k] = work.slope[k * m + c];
        }
        cholesky_solve(&data.mass_matrix, n, &mut work.column);
        for k in 0..n {
            work.slope[k * m + c] = -work.column[k];
        }
    }
}

/// Adds `∂r/∂x` at fixed state to `work.slope`, block by block: −1 for the effort of a dof
/// inside its limit, the regressor for the parameters, `q̇_k + (∂a_k/∂b_k)·q̈_k` for the damping
/// of dof `k`.
fn add_direct_terms(model: &Model, data: &Data, effort: &[f64], armature: Armature, work: &mut SensitivityWork) {
    let (n, columns) = (model.nv(), work.columns);
    let (m, p) = (columns.len(), columns.parameters);
    for k in 0..n {
        let row = &mut work.slope[k * m..(k + 1) * m];
        if columns.effort && effort[k].abs() < model.joint_of_dof(k).effort_limit {
            row[columns.effort().start + k] += -1.0;
        }
        for (x, y) in row[columns.parameters()].iter_mut().zip(&data.regressor[k * p..(k + 1) * p]) {
            *x += y;
        }
        let rate = match armature {
            Armature::ImplicitDamping(h) => h,
            Armature::StiffDamping(h) if work.armature[k] > 0.0 => h / crate::aba::RK4_DAMPING_LIMIT,
            _ => 0.0,
        };
        row[columns.damping().start + k] += work.qd[k] + rate * work.qdd[k];
    }
}

/// The Jacobian of one control step (`opts.substeps` physics steps under the efforts `effort`
/// held, fixed base) at `state`, which it advances as [`crate::advance`] does: `jacobian` is
/// row-major `2·nv × columns` (rows: the positions then the velocities after the step; columns:
/// [`Columns::new`]`(model, true)`). Returns true when an impulse phase acted (see
/// [`advance_with_tangents`]). Allocates its tangents and work space; a caller taking many steps
/// keeps a [`SensitivityWork`] and calls [`advance_with_tangents`].
pub fn step_jacobian(
    model: &Model,
    data: &mut Data,
    state: &mut State,
    effort: &[f64],
    opts: &StepOptions,
    jacobian: &mut [f64],
) -> Result<bool, DynamicsError> {
    let columns = Columns::new(model, true);
    let (n, m) = (model.nv(), columns.len());
    check_len("jacobian", jacobian, 2 * n * m)?;
    let mut tangents = Tangents::identity(columns);
    let mut work = SensitivityWork::new(model, columns);
    let event = advance_with_tangents(model, data, state, effort, opts, &mut tangents, &mut work)?;
    jacobian[..n * m].copy_from_slice(&tangents.q);
    jacobian[n * m..].copy_from_slice(&tangents.qd);
    Ok(event)
}

/// A [`rollout`](crate::rollout) with the forward sensitivities of every recorded state.
#[derive(Clone, Debug)]
pub struct Sensitivities {
    /// The states, exactly those of [`crate::rollout`].
    pub trajectory: Trajectory,
    /// The columns: [`Columns::new`]`(model, false)` (initial state, parameters, damping).
    pub columns: Columns,
    /// `∂q/∂x` of every row, `rows × nv × columns` row-major (row 0 the identity's).
    pub dq: Vec<f64>,
    /// `∂q̇/∂x`, likewise.
    pub dqd: Vec<f64>,
    /// Per row, whether an impulse phase acted in the step that led to it (row 0: false).
    pub events: Vec<bool>,
}

/// [`crate::rollout_until`] with the sensitivities of every recorded state to the initial state,
/// the standard inertial parameters and the joints' damping (see [`advance_with_tangents`]);
/// `stop` is looked at every step.
#[allow(clippy::too_many_arguments)]
pub fn rollout_sensitivities(
    model: &Model,
    q0: &[f64],
    qd0: &[f64],
    effort: &[f64],
    per_step: bool,
    steps: usize,
    opts: &StepOptions,
    stop: &AtomicBool,
) -> Result<Sensitivities, DynamicsError> {
    let rows = check_rollout(model, (q0, qd0), effort, per_step, steps)?;
    check_differentiable(model, opts)?;
    let n = model.nv();
    let columns = Columns::new(model, false);
    let size = rows.checked_mul(n * columns.len()).ok_or(DynamicsError::BadOption("steps: too many"))?;
    let mut out = Sensitivities {
        trajectory: Trajectory::with_rows(rows, n)?,
        columns,
        dq: Vec::new(),
        dqd: Vec::new(),
        events: Vec::with_capacity(rows),
    };
    for v in [&mut out.dq, &mut out.dqd] {
        v.try_reserve_exact(size)
            .map_err(|_| DynamicsError::BadOption("steps: the sensitivities are too long to hold in memory"))?;
    }
    let (mut data, mut work) = (Data::new(model), SensitivityWork::new(model, columns));
    let mut tangents = Tangents::identity(columns);
    let effort_of = |k: usize| held_effort(effort, per_step, n, k);
    let mut state = start(model, &mut data, (q0, qd0), effort_of(0))?;
    out.record(&state, &data, &tangents, false);
    for k in 0..steps {
        if stop.load(Ordering::Relaxed) {
            return Err(DynamicsError::Stopped { t: state.t });
        }
        let event = advance_with_tangents(model, &mut data, &mut state, effort_of(k), opts, &mut tangents, &mut work)?;
        evaluate_state(model, &mut data, &mut state, &NoDrive)?;
        out.record(&state, &data, &tangents, event);
    }
    Ok(out)
}

impl Sensitivities {
    fn record(&mut self, state: &State, data: &Data, tangents: &Tangents, event: bool) {
        self.trajectory.record(state, data);
        self.dq.extend_from_slice(&tangents.q);
        self.dqd.extend_from_slice(&tangents.qd);
        self.events.push(event);
    }
}
