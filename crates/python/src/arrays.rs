//! numpy inputs and outputs with an optional leading batch axis.

use crate::errors::classes;
use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{IntoPyArray, PyArrayDyn, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// `obj` (any array-like of real numbers: bool, integer or float) as a C-contiguous float64
/// array; complex numbers, strings and objects are a `ShapeError` naming the argument `name`
/// (numpy would drop an imaginary part or fail with its own error).
pub(crate) fn real_f64_array<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'py, f64>>() {
        if a.is_c_contiguous() {
            return Ok(a);
        }
    }
    let np = py.import("numpy")?;
    let cannot = |e: PyErr| classes::ShapeError::new_err(format!("{name}: cannot be read as a float64 array ({e})"));
    let array = np.call_method1("asarray", (obj,)).map_err(cannot)?;
    let kind: String = array.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "b" | "i" | "u" | "f") {
        let dtype = array.getattr("dtype")?.str()?.to_string();
        return Err(classes::ShapeError::new_err(format!("{name}: must be real numbers, got an array of {dtype}")));
    }
    np.call_method1("ascontiguousarray", (array, np.getattr("float64")?))
        .map_err(cannot)?
        .extract::<PyReadonlyArrayDyn<'py, f64>>()
        .map_err(cannot)
}

/// A float64, C-contiguous view of an argument of shape `(n,)` or `(batch, n)`.
pub(crate) struct Input<'py> {
    array: PyReadonlyArrayDyn<'py, f64>,
    /// `Some(b)` when the argument had a leading batch axis of length `b`.
    pub(crate) batch: Option<usize>,
}

impl<'py> Input<'py> {
    /// Converts `obj` (any array-like) and checks its last axis has length `n` and every value is
    /// finite; errors name the argument.
    pub(crate) fn new(py: Python<'py>, obj: &Bound<'py, PyAny>, name: &str, n: usize) -> PyResult<Self> {
        let array = real_f64_array(py, obj, name)?;
        let shape = array.shape().to_vec();
        let batch = match shape.as_slice() {
            [m] if *m == n => None,
            [b, m] if *m == n => Some(*b),
            _ => {
                return Err(classes::ShapeError::new_err(format!(
                    "{name}: expected shape ({n},) or (batch, {n}), got {shape:?}"
                )));
            }
        };
        let input = Self { array, batch };
        if let Some(pos) = input.values().iter().position(|v| !v.is_finite()) {
            return Err(classes::NonFiniteError::new_err(format!("{name}: value at flat index {pos} is not finite")));
        }
        Ok(input)
    }

    /// The values, row-major.
    pub(crate) fn values(&self) -> &[f64] {
        self.array.as_slice().expect("made C-contiguous above")
    }
}

/// The common batch size of several inputs, or a `ShapeError`.
pub(crate) fn common_batch(inputs: &[&Input<'_>]) -> PyResult<Option<usize>> {
    let first = inputs[0].batch;
    if inputs.iter().any(|i| i.batch != first) {
        return Err(classes::ShapeError::new_err("all arguments need the same leading batch shape"));
    }
    Ok(first)
}

/// A new array of `shape`, prefixed by the batch axis if any.
pub(crate) fn output<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    batch: Option<usize>,
    shape: &[usize],
) -> Bound<'py, PyArrayDyn<f64>> {
    let mut dims: Vec<usize> = batch.into_iter().collect();
    dims.extend_from_slice(shape);
    ArrayD::from_shape_vec(IxDyn(&dims), values).expect("output size matches its shape").into_pyarray(py)
}
