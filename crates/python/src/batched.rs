//! The `aaria.Robot` type and how it runs a per-row computation over a batch: the kernel type,
//! the parallel run without the GIL, and the argument and result checks its methods share (the
//! methods themselves are in `robot.rs`).

use crate::arrays::{Input, common_batch, output};
use crate::errors::{classes, py_err};
use crate::guard::{caught, interruptible_if};
use crate::kernels::{ROWS_PER_TASK, check_stop};
use aaria_dynamics::{Data, DynamicsError, Model};
use aaria_robot::RobotDescription;
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use std::sync::Mutex;

/// Above this many output values a batched call runs on a thread of its own, so that Ctrl-C can
/// stop it (about a tenth of a second of work).
pub(crate) const INLINE_VALUES: usize = 1 << 22;

/// Per-row computation: `(model, data, inputs of one row, output of one row)`.
pub(crate) trait Kernel:
    Fn(&Model, &mut Data, &[&[f64]], &mut [f64]) -> Result<(), DynamicsError> + Sync
{
}
impl<F: Fn(&Model, &mut Data, &[&[f64]], &mut [f64]) -> Result<(), DynamicsError> + Sync> Kernel for F {}

/// A robot built from a concrete description (see `aaria.Robot.from_json`).
#[pyclass(name = "Robot", module = "aaria._core", frozen)]
pub(crate) struct PyRobot {
    pub(crate) description: RobotDescription,
    pub(crate) model: Model,
    /// Work space for single (unbatched) calls; batches make one per worker thread.
    pub(crate) data: Mutex<Data>,
}

impl PyRobot {
    pub(crate) fn build(description: RobotDescription) -> PyResult<Self> {
        let model = description.to_model().map_err(py_err)?;
        let data = Mutex::new(Data::new(&model));
        Ok(Self { description, model, data })
    }

    /// Runs `kernel` on every row of `inputs` (each of length `nv` per row), in parallel without
    /// the GIL when there is a batch axis: an array of `out_shape` per row.
    pub(crate) fn run<'py>(
        &self,
        py: Python<'py>,
        inputs: &[&Input<'py>],
        out_shape: &[usize],
        kernel: impl Kernel,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (out, batch) = self.run_values(py, inputs, out_shape.iter().product(), kernel)?;
        Ok(output(py, out, batch, out_shape))
    }

    /// [`PyRobot::run`] for a kernel that writes several results one after the other in each
    /// row: a dict of one array per `(name, shape)` of `blocks`, each with the batch axis.
    pub(crate) fn run_blocks<'py>(
        &self,
        py: Python<'py>,
        inputs: &[&Input<'py>],
        blocks: &[(&str, &[usize])],
        kernel: impl Kernel,
    ) -> PyResult<Bound<'py, PyDict>> {
        let sizes: Vec<usize> = blocks.iter().map(|(_, shape)| shape.iter().product()).collect();
        let per_row: usize = sizes.iter().sum();
        let (out, batch) = self.run_values(py, inputs, per_row, kernel)?;
        let rows = batch.unwrap_or(1);
        let dict = PyDict::new(py);
        let mut offset = 0;
        for ((name, shape), size) in blocks.iter().zip(&sizes) {
            let mut values = Vec::with_capacity(rows * size);
            for row in out.chunks_exact(per_row.max(1)).take(rows) {
                values.extend_from_slice(&row[offset..offset + size]);
            }
            dict.set_item(*name, output(py, values, batch, shape))?;
            offset += size;
        }
        Ok(dict)
    }

    /// The values of [`PyRobot::run`], `per_row` per row, and the batch size if any. A batch is
    /// cut into tasks of [`ROWS_PER_TASK`] rows, each with its own work space.
    fn run_values(
        &self,
        py: Python<'_>,
        inputs: &[&Input<'_>],
        per_row: usize,
        kernel: impl Kernel,
    ) -> PyResult<(Vec<f64>, Option<usize>)> {
        let batch = common_batch(inputs)?;
        let n = self.model.nv();
        let slices: Vec<&[f64]> = inputs.iter().map(|i| i.values()).collect();
        let mut out = vec![0.0; batch.unwrap_or(1) * per_row];
        let result = match batch {
            None => caught(|| {
                Ok(match self.data.try_lock() {
                    Ok(mut data) => kernel(&self.model, &mut data, &slices, &mut out),
                    Err(_) => kernel(&self.model, &mut Data::new(&self.model), &slices, &mut out),
                })
            })?,
            Some(_) => interruptible_if(py, out.len() >= INLINE_VALUES, |stop| {
                let task = per_row.max(1) * ROWS_PER_TASK;
                out.par_chunks_mut(task).enumerate().try_for_each(|(t, chunk)| {
                    check_stop(stop)?;
                    let mut data = Data::new(&self.model);
                    for (k, o) in chunk.chunks_mut(per_row.max(1)).enumerate() {
                        let r = t * ROWS_PER_TASK + k;
                        let mut rows: [&[f64]; 3] = [&[]; 3];
                        for (dst, s) in rows.iter_mut().zip(&slices) {
                            *dst = &s[r * n..(r + 1) * n];
                        }
                        kernel(&self.model, &mut data, &rows[..slices.len()], o)?;
                    }
                    Ok(())
                })
            })?,
        };
        result.map_err(py_err)?;
        check_finite_result(&out)?;
        Ok((out, batch))
    }

    /// `dict` with, when `parameters`, the blocks `dparameters` (`n × 10·n_bodies`) and
    /// `ddamping` (`n × n`) that `kernel` writes one after the other per row of `inputs`.
    pub(crate) fn with_parameters<'py>(
        &self,
        py: Python<'py>,
        dict: Bound<'py, PyDict>,
        parameters: bool,
        inputs: &[&Input<'py>],
        kernel: impl Kernel,
    ) -> PyResult<Bound<'py, PyDict>> {
        if parameters {
            let (n, p) = (self.model.nv(), aaria_dynamics::PARAMS_PER_BODY * self.model.n_bodies());
            let blocks = self.run_blocks(py, inputs, &[("dparameters", &[n, p]), ("ddamping", &[n, n])], kernel)?;
            dict.update(blocks.as_mapping())?;
        }
        Ok(dict)
    }
}

/// Finite inputs so large that float64 overflows give a non-finite result: a `NonFiniteError`
/// rather than NaN or inf handed back as if it were an answer.
pub(crate) fn check_finite_result(out: &[f64]) -> PyResult<()> {
    match out.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(classes::NonFiniteError::new_err(format!(
            "the result is not finite (value {i}): the inputs are too large for float64 arithmetic"
        ))),
    }
}

/// Converts several arguments of `n` values per row (see [`Input::new`]).
pub(crate) fn inputs<'py, const K: usize>(
    py: Python<'py>,
    n: usize,
    args: [(&Bound<'py, PyAny>, &str); K],
) -> PyResult<[Input<'py>; K]> {
    let mut out = Vec::with_capacity(K);
    for (obj, name) in args {
        out.push(Input::new(py, obj, name, n)?);
    }
    Ok(out.try_into().unwrap_or_else(|_| unreachable!("K inputs were pushed")))
}
