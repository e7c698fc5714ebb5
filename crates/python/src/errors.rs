//! Core errors → the exception classes of `aaria.errors` (defined in Python so that they can
//! also be `ValueError`s). Every class the binding raises is a Rust type of [`classes`]; each core
//! error type has one function here that maps all its variants.

use aaria_dynamics::DynamicsError;
use aaria_imu::ImuError;
use aaria_robot::SpecError;
use pyo3::prelude::*;

/// The exception classes of `aaria.errors` as Rust types: `classes::ShapeError::new_err(message)`.
pub(crate) mod classes {
    pyo3::import_exception!(aaria.errors, SpecError);
    pyo3::import_exception!(aaria.errors, ShapeError);
    pyo3::import_exception!(aaria.errors, NonFiniteError);
    pyo3::import_exception!(aaria.errors, ArgumentError);
    pyo3::import_exception!(aaria.errors, SingularError);
    pyo3::import_exception!(aaria.errors, SimulationDiverged);
}

/// `aaria.errors.SpecError` with `message` and its `.path` set to `path`.
fn spec_error_at(py: Python<'_>, message: String, path: &str) -> PyErr {
    let err = classes::SpecError::new_err(message);
    let _ = err.value(py).setattr("path", path);
    err
}

/// A bad spec or robot description: `aaria.errors.SpecError` (a `ValueError`), with `.path`.
pub(crate) fn spec_error(py: Python<'_>, e: &SpecError) -> PyErr {
    spec_error_at(py, e.to_string(), e.path())
}

/// An IMU error: `ShapeError` for a wrong array length, otherwise `SpecError` (bad spec,
/// option, preset or mount) with `.path`.
pub(crate) fn imu_error(py: Python<'_>, e: &ImuError) -> PyErr {
    match e {
        ImuError::SizeMismatch { .. } => classes::ShapeError::new_err(e.to_string()),
        _ => spec_error_at(py, e.to_string(), e.field()),
    }
}

/// An algorithm failure.
pub(crate) fn dynamics_error(e: &DynamicsError) -> PyErr {
    let message = e.to_string();
    match e {
        DynamicsError::SizeMismatch { .. } | DynamicsError::WrongData => classes::ShapeError::new_err(message),
        DynamicsError::BadOption(_) => classes::ArgumentError::new_err(message),
        DynamicsError::Diverged { .. } => classes::SimulationDiverged::new_err(message),
        DynamicsError::Singular { .. } => classes::SingularError::new_err(message),
        // The enum is non-exhaustive: a variant added later is an algorithm failure too.
        _ => classes::SingularError::new_err(message),
    }
}
