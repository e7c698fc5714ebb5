//! The `aaria.Robot` type and how it runs a per-row computation over a batch: the kernel type,
//! the parallel run without the GIL, and the argument and result checks its methods share (the
//! methods themselves are in `robot.rs`).

use crate::arrays::{Input, common_batch, output, split_columns};
use crate::errors::{classes, py_err};
use crate::guard::{caught, interruptible_if};
use crate::kernels::check_stop;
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
    /// the GIL when there is a batch axis.
    pub(crate) fn run<'py>(
        &self,
        py: Python<'py>,
        inputs: &[&Input<'py>],
        out_shape: &[usize],
        kernel: impl Kernel,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let batch = common_batch(inputs)?;
        let n = self.model.nv();
        let per_row: usize = out_shape.iter().product();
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
                out.par_chunks_mut(per_row.max(1)).enumerate().try_for_each_init(
                    || Data::new(&self.model),
                    |data, (r, o)| {
                        check_stop(stop)?;
                        let mut rows: [&[f64]; 3] = [&[]; 3];
                        for (dst, s) in rows.iter_mut().zip(&slices) {
                            *dst = &s[r * n..(r + 1) * n];
                        }
                        kernel(&self.model, data, &rows[..slices.len()], o)
                    },
                )
            })?,
        };
        result.map_err(py_err)?;
        check_finite_result(&out)?;
        Ok(output(py, out, batch, out_shape))
    }

    /// `dict` with, when `parameters`, the blocks `dparameters` and `ddamping` of `kernel`
    /// (`n × (10·n_bodies + n)` per row of `inputs`).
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
            let all = self.run(py, inputs, &[n, p + n], kernel)?;
            split_columns(py, &dict, &all, ["dparameters", "ddamping"], p)?;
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
