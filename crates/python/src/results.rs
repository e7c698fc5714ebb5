//! What a step of the native batch gives Python, by name: the arrays of `Batch.step` and the
//! `Step` of `Batch.step_one`.

use crate::arrays::output;
use aaria_env::Batch;
use numpy::ndarray::Array1;
use numpy::{IntoPyArray, PyArray1, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// What one step of a batch of one gave (`Batch.step_one`), by the names `Batch.step` uses.
#[pyclass(name = "Step", module = "aaria._core", frozen, get_all)]
pub(crate) struct PyStep {
    /// The observation, `(obs_size,)` float32.
    obs: Py<PyArray1<f32>>,
    /// The reward: `reward_task + reward_ctrl`.
    reward: f64,
    /// The task reached a terminal state.
    terminated: bool,
    /// The episode was cut: time limit or divergence.
    truncated: bool,
    /// The simulation diverged (the state is the last finite one).
    diverged: bool,
    /// The task's reward term.
    reward_task: f64,
    /// The control cost term.
    reward_ctrl: f64,
    /// The normalised estimate error (0 for a task without an estimate).
    estimate_error: f64,
    /// The labels after the step (without the robot), when asked for.
    labels: Option<Py<PyDict>>,
}

impl PyStep {
    /// The step of the one environment that gave observation `obs`, `outcome` and
    /// `estimate_error`, with its `labels` when asked for.
    pub(crate) fn new(
        py: Python<'_>,
        obs: Vec<f32>,
        outcome: aaria_env::StepOutcome,
        estimate_error: f64,
        labels: Option<Py<PyDict>>,
    ) -> Self {
        let o = outcome;
        Self {
            obs: Array1::from_vec(obs).into_pyarray(py).unbind(),
            reward: o.reward,
            terminated: o.terminated,
            truncated: o.truncated,
            diverged: o.diverged,
            reward_task: o.reward_task,
            reward_ctrl: o.reward_ctrl,
            estimate_error,
            labels,
        }
    }
}

/// A copy of the observations with their shape `(num_envs, obs_size)`.
pub(crate) fn obs_array_parts(b: &Batch) -> (Vec<f32>, [usize; 2]) {
    (b.observations().to_vec(), [b.num_envs(), b.layout().size])
}

pub(crate) fn obs_array<'py>(py: Python<'py>, (obs, shape): (Vec<f32>, [usize; 2])) -> Bound<'py, PyArrayDyn<f32>> {
    numpy::ndarray::ArrayD::from_shape_vec(numpy::ndarray::IxDyn(&shape), obs).expect("obs shape").into_pyarray(py)
}

/// Every environment's normalised estimate error (0 for tasks without one).
pub(crate) fn estimate_errors_of(b: &Batch) -> Vec<f64> {
    (0..b.num_envs()).map(|i| b.sim(i).estimate_error()).collect()
}

/// `(reward float64, terminated, truncated, diverged bool)` arrays of the step's outcomes.
pub(crate) fn outcome_arrays<'py>(
    py: Python<'py>,
    outcomes: &[aaria_env::StepOutcome],
) -> (Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>) {
    let flags =
        |f: fn(&aaria_env::StepOutcome) -> bool| Array1::from_iter(outcomes.iter().map(f)).into_pyarray(py).into_any();
    let reward = output(py, outcomes.iter().map(|o| o.reward).collect(), None, &[outcomes.len()]);
    (reward, flags(|o| o.terminated), flags(|o| o.truncated), flags(|o| o.diverged))
}

/// `(task, ctrl)` reward-term arrays of the step's outcomes.
pub(crate) fn reward_term_arrays<'py>(
    py: Python<'py>,
    outcomes: &[aaria_env::StepOutcome],
) -> (Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<f64>>) {
    let (task, ctrl): (Vec<f64>, Vec<f64>) = outcomes.iter().map(|o| (o.reward_task, o.reward_ctrl)).unzip();
    let n = task.len();
    (output(py, task, None, &[n]), output(py, ctrl, None, &[n]))
}
