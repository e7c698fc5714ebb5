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
    // On its own thread when long, so that Ctrl-C stops it (it looks every 256 substeps).
    let traj = run_simulation(py, model, x, (steps, opts), INLINE_STEPS, |q0, qd0, tau, per_step, stop| {
        aaria_dynamics::rollout_until(model, q0, qd0, tau, per_step, steps, &opts, stop)
    })?;
    trajectory_dict(py, traj, model.nv())
}

/// Converts a simulation's arguments and runs `run(q0, qd0, tau, per_step, stop)` in place, or
/// on a thread of its own that Ctrl-C can stop when it takes `inline_steps` substeps or more.
fn run_simulation<'py, T: Send>(
    py: Python<'py>,
    model: &Model,
    x: (&Bound<'py, PyAny>, &Bound<'py, PyAny>, &Bound<'py, PyAny>),
    (steps, opts): (usize, StepOptions),
    inline_steps: usize,
    run: impl FnOnce(&[f64], &[f64], &[f64], bool, &AtomicBool) -> Result<T, DynamicsError> + Send,
) -> PyResult<T> {
    let [q0, qd0, tau] = simulation_inputs(py, model.nv(), x, steps)?;
    let per_step = tau.batch.is_some();
    let (q0, qd0, tau) = (q0.values(), qd0.values(), tau.values());
    let long = steps.saturating_mul(opts.substeps) >= inline_steps;
    interruptible_if(py, long, |stop| run(q0, qd0, tau, per_step, stop))?.map_err(py_err)
}

/// The blocks of a sensitivity's columns, under their Python names: those of the initial state
/// (`initial`: a simulation's, no efforts' block) or of the state before a step.
fn blocks(columns: &Columns, initial: bool) -> Vec<(&'static str, Range<usize>)> {
    let (q, qd) = if initial { ("dq0", "dqd0") } else { ("dq", "dqd") };
    let efforts = (!initial).then(|| ("dtau", columns.effort()));
    [(q, columns.q()), (qd, columns.qd())]
        .into_iter()
        .chain(efforts)
        .chain([("dparameters", columns.parameters()), ("ddamping", columns.damping())])
        .collect()
}

/// Sets each block of columns of `matrices` (`count` matrices of `2n × m`, row-major) in `dict`
/// as an array `(batch..., 2n, block)`.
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
        let mut v = Vec::with_capacity(count * 2 * n * range.len());
        for matrix in matrices.chunks_exact((2 * n * m).max(1)).take(count) {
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
    // About a hundred times a plain step's work per step: on its own thread from 1 000 substeps.
    let out = run_simulation(py, model, x, (steps, opts), INLINE_STEPS / 100, |q0, qd0, tau, per_step, stop| {
        aaria_dynamics::rollout_sensitivities(model, q0, qd0, tau, per_step, steps, &opts, stop)
    })?;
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

/// The blocks `Robot.step_jacobian`'s kernel writes per row: the state after the step, the
/// Jacobian (`2n × columns`), the event flag (1 or 0).
pub(crate) fn jacobian_blocks(model: &Model) -> [(&'static str, Vec<usize>); 4] {
    let n = model.nv();
    [("q", vec![n]), ("qd", vec![n]), ("jacobian", vec![2 * n, Columns::new(model, true).len()]), ("event", vec![])]
}

/// `Robot.step_jacobian`'s per-row kernel: one control step from `(q, qd)` under `tau` and its
/// Jacobian, laid out as [`jacobian_blocks`] says.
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

/// `Robot.step_jacobian`'s dict from its kernel's blocks (`dict`, as
/// [`jacobian_blocks`] names them): the Jacobian split into its blocks of columns, the event
/// flag a bool (an array of them with a batch axis).
pub(crate) fn jacobian_dict<'py>(
    py: Python<'py>,
    model: &Model,
    dict: Bound<'py, PyDict>,
    batch: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let jacobian = dict.get_item("jacobian")?.expect("the kernel's block").cast_into::<PyArrayDyn<f64>>()?;
    dict.del_item("jacobian")?;
    let columns = Columns::new(model, true);
    set_blocks(py, &dict, (jacobian.readonly().as_slice()?, batch.unwrap_or(1), batch), model.nv(), &columns, false)?;
    let event = dict.get_item("event")?.expect("the kernel's block").call_method1("astype", ("bool",))?;
    dict.set_item("event", if batch.is_some() { event } else { event.call_method0("item")? })?;
    Ok(dict)
}
