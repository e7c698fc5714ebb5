//! A trajectory of one robot: [`step`] repeated under given actuator efforts, every state recorded.

use crate::data::Data;
use crate::error::{DynamicsError, check_len};
use crate::integrate::{NoDrive, State, StepOptions, evaluate_state, set_effort, step};
use crate::model::Model;
use std::sync::atomic::{AtomicBool, Ordering};

/// The recorded states of a [`rollout`]: `rows = steps + 1` (the start, then after each step).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// Time of each row, s (`rows`).
    pub t: Vec<f64>,
    /// Joint positions, rad or m (`rows × nv`, row-major).
    pub q: Vec<f64>,
    /// Joint velocities, rad/s or m/s (`rows × nv`).
    pub qd: Vec<f64>,
    /// Joint accelerations, rad/s² or m/s² (`rows × nv`).
    pub qdd: Vec<f64>,
    /// Actuator efforts after saturation, N·m or N (`rows × nv`).
    pub tau: Vec<f64>,
}

impl Trajectory {
    /// Room for `rows` rows of `n` joints, or an error when that much memory cannot be had.
    pub(crate) fn with_rows(rows: usize, n: usize) -> Result<Self, DynamicsError> {
        let too_long = || DynamicsError::BadOption("steps: the trajectory is too long to hold in memory");
        let values = rows.checked_mul(n).ok_or_else(too_long)?;
        let mut traj = Self::default();
        traj.t.try_reserve_exact(rows).map_err(|_| too_long())?;
        for v in [&mut traj.q, &mut traj.qd, &mut traj.qdd, &mut traj.tau] {
            v.try_reserve_exact(values).map_err(|_| too_long())?;
        }
        Ok(traj)
    }

    pub(crate) fn record(&mut self, state: &State, data: &Data) {
        self.t.push(state.t);
        self.q.extend_from_slice(&state.q);
        self.qd.extend_from_slice(&state.qd);
        self.qdd.extend_from_slice(&data.qdd);
        self.tau.extend_from_slice(&data.tau);
    }
}

/// Simulates `steps` calls of [`step`] (each `opts.substeps × opts.dt`) from `(q0, qd0)` at
/// `t = 0` on a fixed base, with the actuator efforts `effort` held: one row of `nv` for every
/// step, or `steps × nv` row-major with `per_step` (row `k` held during step `k`). Records the
/// start and the state after every step, with the accelerations and the saturated efforts.
pub fn rollout(
    model: &Model,
    q0: &[f64],
    qd0: &[f64],
    effort: &[f64],
    per_step: bool,
    steps: usize,
    opts: &StepOptions,
) -> Result<Trajectory, DynamicsError> {
    rollout_until(model, q0, qd0, effort, per_step, steps, opts, &AtomicBool::new(false))
}

/// Integration steps (substeps) between two looks at the stop flag of [`rollout_until`].
const STOP_CHECK_STEPS: usize = 256;

/// [`rollout`], looking at `stop` every `STOP_CHECK_STEPS` substeps (or every step when a step
/// has more substeps than that): once it is raised the run
/// ends with [`DynamicsError::Stopped`] (how a caller interrupts a long simulation).
#[allow(clippy::too_many_arguments)]
pub fn rollout_until(
    model: &Model,
    q0: &[f64],
    qd0: &[f64],
    effort: &[f64],
    per_step: bool,
    steps: usize,
    opts: &StepOptions,
    stop: &AtomicBool,
) -> Result<Trajectory, DynamicsError> {
    let rows = check_rollout(model, (q0, qd0), effort, per_step, steps)?;
    let n = model.nv();
    let mut traj = Trajectory::with_rows(rows, n)?;
    let mut data = Data::new(model);
    let effort_of = |k: usize| held_effort(effort, per_step, n, k);
    let mut state = start(model, &mut data, (q0, qd0), effort_of(0))?;
    traj.record(&state, &data);
    let check_every = (STOP_CHECK_STEPS / opts.substeps.max(1)).max(1);
    for k in 0..steps {
        if k % check_every == 0 && stop.load(Ordering::Relaxed) {
            return Err(DynamicsError::Stopped { t: state.t });
        }
        step(model, &mut data, &mut state, effort_of(k), &NoDrive, opts)?;
        traj.record(&state, &data);
    }
    Ok(traj)
}

/// Checks the arguments of a rollout of `steps` steps from `(q0, qd0)` under `effort` (one row,
/// or one per step with `per_step`); returns the rows it records (`steps + 1`).
pub(crate) fn check_rollout(
    model: &Model,
    (q0, qd0): (&[f64], &[f64]),
    effort: &[f64],
    per_step: bool,
    steps: usize,
) -> Result<usize, DynamicsError> {
    let n = model.nv();
    check_len("q0", q0, n)?;
    check_len("qd0", qd0, n)?;
    let rows = steps.checked_add(1).ok_or(DynamicsError::BadOption("steps: too many"))?;
    if per_step && steps == 0 {
        return Err(DynamicsError::BadOption("tau: per-step efforts need steps >= 1"));
    }
    check_len("tau", effort, if per_step { steps.saturating_mul(n) } else { n })?;
    Ok(rows)
}

/// The efforts held during step `k` of a rollout (`n` per row).
pub(crate) fn held_effort(effort: &[f64], per_step: bool, n: usize, k: usize) -> &[f64] {
    if per_step { &effort[k * n..(k + 1) * n] } else { effort }
}

/// The state a rollout starts from, at `t = 0`, evaluated under its first efforts `effort`
/// (accelerations and efforts in `data`, as the first recorded row has them).
pub(crate) fn start(
    model: &Model,
    data: &mut Data,
    (q0, qd0): (&[f64], &[f64]),
    effort: &[f64],
) -> Result<State, DynamicsError> {
    let mut state = State { t: 0.0, q: q0.to_vec(), qd: qd0.to_vec() };
    set_effort(model, data, effort)?;
    evaluate_state(model, data, &mut state, &NoDrive)?;
    Ok(state)
}
