//! `aaria.Robot`'s time stepping: `simulate`, and the derivatives of the step
//! (`step_jacobian`) and of a simulation (`simulate_sensitivities`).

use crate::arrays::{Input, output};
use crate::errors::{classes, py_err};
use crate::guard::interruptible_if;
use aaria_dynamics::{Columns, Data, DynamicsError, Integrator, Model, State, StepOptions, Trajectory};
use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::ops::Range;
use std::sync::atomic::AtomicBool;

/// Below this many integration steps a simulation runs in place (milliseconds at most); above,
/// on a thread of its own so that Ctrl-C can stop it.
const INLINE_STEPS: usize = 100_000;

/// The step options of `dt` (s), `substeps` (default 1) and an integrator's name.
pub(crate) fn step_options(dt: f64, substeps: Option<&Bound<'_, PyAny>>, integrator: &str) -> PyResult<StepOptions> {
    let substeps = crate::args::integer_or(substeps, "substeps", usize::MAX as u64, 1)? as usize;
    let integrator =
        integrator.parse::<Integrator>().map_err(|e| classes::ArgumentError::new_err(format!("integrator: {e}")))?;
    Ok(StepOptions { dt, substeps, integrator })
}

/// The arguments of a simulation: `q0`, `qd0` of shape `(n,)`, `tau` `(n,)` or `(steps, n)`;
/// returns their values and whether `tau` is per step.
fn simulation_inputs<'py>(
    py: Python<'py>,
    n: usize,
    (q0, qd0, tau): (&Bound<'py, PyAny>, &Bound<'py, PyAny>, &Bound<'py, PyAny>),
    steps: usize,
) -> PyResult<[Input<'py>; 3]> {
    let (q0, qd0, tau) = (Input::new(py, q0, "q0", n)?, Input::new(py, qd0, "qd0", n)?, Input::new(py, tau, "tau", n)?);
    if q0.batch.is_some() || qd0.batch.is_some() || tau.batch.is_some_and(|b| b != steps) {
        return Err(classes::ShapeError::new_err(format!(
            "q0, qd0 need shape ({n},) and tau ({n},) or ({steps}, {n})"
        )));
    }
    Ok([q0, qd0, tau])
}

/// The dict of a trajectory: `t (steps+1,)`, `q`, `qd`, `qdd`, `tau` `(steps+1, n)`.
fn trajectory_dict<'py>(py: Python<'py>, traj: Trajectory, n: usize) -> PyResult<Bound<'py, PyDict>> {
    let rows = traj.t.len();
    let dict = PyDict::new(py);
    dict.set_item("t", output(py, traj.t, None, &[rows]))?;
    for (name, v) in [("q", traj.q), ("qd", traj.qd), ("qdd", traj.qdd), ("tau", traj.tau)] {
        dict.set_item(name, output(py, v, None, &[rows, n]))?;
    }
    Ok(dict)
}

/// `Robot.simulate`: `steps` control steps from `(q0, qd0)` under `tau`.
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    model: &Model,
    x: (&Bound<'py, PyAny>, &Bound<'py, PyAny>, &Bound<'py, PyAny>),
    steps: usize,
    opts: StepOptions,
) -> PyResult<Bound<'py, PyDict>> {
    let n = model.nv();
    let [q0, qd0, tau] = simulation_inputs(py, n, x, steps)?;
    let per_step = tau.batch.is_some();
    let (q0, qd0, tau) = (q0.values(), qd0.values(), tau.values());
    // On its own thread when long, so that Ctrl-C stops it (it looks every 256 substeps).
    let run = |stop: &AtomicBool| aaria_dynamics::rollout_until(model, q0, qd0, tau, per_step, steps, &opts, stop);
    let traj = interruptible_if(py, steps.saturating_mul(opts.substeps) >= INLINE_STEPS, run)?.map_err(py_err)?;
    trajectory_dict(py, traj, n)
}

/// The blocks of a sensitivity's columns, under their Python names.
fn blocks(columns: &Columns, initial: bool) -> [(&'static str, Range<usize>); 5] {
    let (q, qd) = if initial { ("dq0", "dqd0") } else { ("dq", "dqd") };
    [
        (q, columns.q()),
        (qd, columns.qd()),
        ("dtau", columns.effort()),
        ("dparameters", columns.parameters()),
        ("ddamping", columns.damping()),
    ]
}

/// Sets each non-empty block of columns of `matrices` (`count` matrices of `2n × m`, row-major)
/// in `dict` as an array `(batch..., 2n, block)`.
fn set_blocks<'py>(
    py: Python<'py>,
    dict: &Bound<'py, PyDict>,
    (matrices, count, batch): (&[f64], usize, Option<usize>),
    n: usize,
    columns: &Columns,
    initial: bool,
) -> PyResult<()> {
    let m = columns.len();
    for (name, range) in blocks(columns, initial) {
        if range.is_empty() && name == "dtau" {
            continue;
        }
        let mut v = Vec::with_capacity(count * 2 * n * range.len());
        for matrix in matrices.chunks_exact(2 * n * m).take(count) {
            for row in matrix.chunks_exact(m) {
                v.extend_from_slice(&row[range.clone()]);
            }
        }
        dict.set_item(name, output(py, v, batch, &[2 * n, range.len()]))?;
    }
    Ok(())
}

fn bools<'py>(py: Python<'py>, values: Vec<bool>, shape: &[usize]) -> Bound<'py, PyAny> {
    ArrayD::from_shape_vec(IxDyn(shape), values).expect("as many flags as rows").into_pyarray(py).into_any()
}

/// `Robot.simulate_sensitivities`: `simulate`'s dict with the sensitivities of every row.
pub(crate) fn simulate_sensitivities<'py>(
    py: Python<'py>,
    model: &Model,
    x: (&Bound<'py, PyAny>, &Bound<'py, PyAny>, &Bound<'py, PyAny>),
    steps: usize,
    opts: StepOptions,
) -> PyResult<Bound<'py, PyDict>> {
    let n = model.nv();
    let [q0, qd0, tau] = simulation_inputs(py, n, x, steps)?;
    let per_step = tau.batch.is_some();
    let (q0, qd0, tau) = (q0.values(), qd0.values(), tau.values());
    let run =
        |stop: &AtomicBool| aaria_dynamics::rollout_sensitivities(model, q0, qd0, tau, per_step, steps, &opts, stop);
    let out = interruptible_if(py, steps.saturating_mul(opts.substeps) >= INLINE_STEPS / 100, run)?.map_err(py_err)?;
    let rows = out.events.len();
    let m = out.columns.len();
    // Row r's matrix: its position rows, then its velocity rows.
    let mut stacked = Vec::with_capacity(rows * 2 * n * m);
    for (dq, dqd) in out.dq.chunks_exact(n * m).zip(out.dqd.chunks_exact(n * m)) {
        stacked.extend_from_slice(dq);
        stacked.extend_from_slice(dqd);
    }
    let dict = trajectory_dict(py, out.trajectory, n)?;
    set_blocks(py, &dict, (&stacked, rows, Some(rows)), n, &out.columns, true)?;
    dict.set_item("events", bools(py, out.events, &[rows]))?;
    Ok(dict)
}

/// Values per row of `Robot.step_jacobian`'s kernel: the state after the step (2n), the
/// Jacobian (2n × columns), the event flag.
pub(crate) fn jacobian_row(model: &Model) -> usize {
    let n = model.nv();
    2 * n + 2 * n * Columns::new(model, true).len() + 1
}

/// `Robot.step_jacobian`'s per-row kernel: one control step from `(q, qd)` under `tau` and its
/// Jacobian, laid out as [`jacobian_row`] says.
pub(crate) fn jacobian_kernel(
    opts: StepOptions,
) -> impl Fn(&Model, &mut Data, &[&[f64]], &mut [f64]) -> Result<(), DynamicsError> + Sync {
    move |model, data, args, out| {
        let n = model.nv();
        let mut state = State { t: 0.0, q: args[0].to_vec(), qd: args[1].to_vec() };
        let (next, rest) = out.split_at_mut(2 * n);
        let (jacobian, flag) = rest.split_at_mut(rest.len() - 1);
        let event = aaria_dynamics::step_jacobian(model, data, &mut state, args[2], &opts, jacobian)?;
        next[..n].copy_from_slice(&state.q);
        next[n..].copy_from_slice(&state.qd);
        flag[0] = f64::from(u8::from(event));
        Ok(())
    }
}

/// `Robot.step_jacobian`'s dict from its kernel's rows `all` (`(batch..., jacobian_row)`).
pub(crate) fn jacobian_dict<'py>(
    py: Python<'py>,
    model: &Model,
    all: &Bound<'py, PyArrayDyn<f64>>,
    batch: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let n = model.nv();
    let columns = Columns::new(model, true);
    let per_row = jacobian_row(model);
    let all = all.readonly();
    let values = all.as_slice()?;
    let dict = PyDict::new(py);
    let (mut q, mut qd, mut jacobians, mut events) = (vec![], vec![], vec![], vec![]);
    for row in values.chunks_exact(per_row) {
        q.extend_from_slice(&row[..n]);
        qd.extend_from_slice(&row[n..2 * n]);
        jacobians.extend_from_slice(&row[2 * n..per_row - 1]);
        events.push(row[per_row - 1] != 0.0);
    }
    dict.set_item("q", output(py, q, batch, &[n]))?;
    dict.set_item("qd", output(py, qd, batch, &[n]))?;
    set_blocks(py, &dict, (&jacobians, batch.unwrap_or(1), batch), n, &columns, false)?;
    match batch {
        Some(rows) => dict.set_item("event", bools(py, events, &[rows]))?,
        None => dict.set_item("event", events[0])?,
    }
    Ok(dict)
}
