//! Core errors → the exception classes of `aaria.errors` (defined in Python so that they can
//! also be `ValueError`s), as Polars' `error.rs` does it: one error type, [`CoreError`], with a
//! `From` for each core crate's error, and one mapping, `impl From<CoreError> for PyErr`, with an
//! arm for every variant of every core error (no wildcard: the core error enums are not
//! `#[non_exhaustive]`, so a variant added to one fails to compile here until it is mapped). Call sites convert with `?` through [`py_err`]; every
//! class the binding raises is a Rust type of [`classes`].

use aaria_dynamics::DynamicsError;
use aaria_env::BatchError;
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
    pyo3::import_exception!(aaria.errors, InternalError);
}

/// Any error of the core crates, on its way to Python.
#[derive(Debug)]
pub(crate) enum CoreError {
    /// A bad spec or robot description.
    Spec(SpecError),
    /// A bad IMU spec, option or array (its field path, when the spec is the user's, under `at`).
    Imu { error: ImuError, at: Option<String> },
    /// An algorithm failure or a bad array.
    Dynamics(DynamicsError),
    /// A bad action, index or spec of the environments.
    Batch(BatchError),
    /// A thread pool that could not be made.
    Threads(String),
    /// Work stopped on request (the interrupt is raised by whoever asked it to stop).
    Stopped,
}

impl From<aaria_dataset::GenerateError> for CoreError {
    fn from(e: aaria_dataset::GenerateError) -> Self {
        match e {
            aaria_dataset::GenerateError::Spec(s) => Self::Spec(s),
            aaria_dataset::GenerateError::Stopped => Self::Stopped,
            e @ aaria_dataset::GenerateError::Threads(_) => Self::Threads(e.to_string()),
        }
    }
}

impl From<SpecError> for CoreError {
    fn from(e: SpecError) -> Self {
        Self::Spec(e)
    }
}

impl From<ImuError> for CoreError {
    fn from(error: ImuError) -> Self {
        Self::Imu { error, at: None }
    }
}

impl From<DynamicsError> for CoreError {
    fn from(e: DynamicsError) -> Self {
        Self::Dynamics(e)
    }
}

impl From<BatchError> for CoreError {
    fn from(e: BatchError) -> Self {
        match e {
            BatchError::Spec(s) => Self::Spec(s),
            e @ (BatchError::ActionShape { .. }
            | BatchError::NonFinite { .. }
            | BatchError::Index { .. }
            | BatchError::TooManyEnvs { .. }
            | BatchError::Parameter { .. }
            | BatchError::Stopped) => Self::Batch(e),
        }
    }
}

/// `aaria.errors.SpecError` with `message` and its `.path` set to `path`.
fn spec_error_at(message: String, path: &str) -> PyErr {
    let err = classes::SpecError::new_err(message);
    Python::attach(|py| {
        let _ = err.value(py).setattr("path", path);
    });
    err
}

/// The one mapping of core errors to exception classes.
impl From<CoreError> for PyErr {
    fn from(e: CoreError) -> Self {
        match e {
            CoreError::Spec(e) => spec_error_at(e.to_string(), e.path()),
            CoreError::Imu { error, at } => match error {
                ImuError::SizeMismatch { .. } => classes::ShapeError::new_err(error.to_string()),
                ImuError::UnknownPreset { .. } | ImuError::InvalidField { .. } => {
                    spec_error_at(error.to_string(), at.as_deref().unwrap_or(error.field()))
                }
            },
            CoreError::Dynamics(e) => {
                let message = e.to_string();
                match e {
                    DynamicsError::SizeMismatch { .. } | DynamicsError::WrongData => {
                        classes::ShapeError::new_err(message)
                    }
                    DynamicsError::BadOption(_) => classes::ArgumentError::new_err(message),
                    DynamicsError::Diverged { .. } => classes::SimulationDiverged::new_err(message),
                    // A non-finite pivot is a state gone non-finite (huge efforts), not a singular model.
                    DynamicsError::Singular { value, .. } if !value.is_finite() => {
                        classes::SimulationDiverged::new_err(format!(
                            "the simulation diverged: its state stopped being finite ({message})"
                        ))
                    }
                    DynamicsError::Singular { .. } => classes::SingularError::new_err(message),
                    DynamicsError::Stopped { .. } => pyo3::exceptions::PyKeyboardInterrupt::new_err(message),
                }
            }
            CoreError::Threads(message) => classes::ArgumentError::new_err(message),
            CoreError::Stopped => pyo3::exceptions::PyKeyboardInterrupt::new_err("stopped on request"),
            CoreError::Batch(e) => {
                let message = e.to_string();
                match e {
                    BatchError::NonFinite { .. } => classes::NonFiniteError::new_err(message),
                    BatchError::ActionShape { .. } => classes::ShapeError::new_err(message),
                    BatchError::Stopped => pyo3::exceptions::PyKeyboardInterrupt::new_err(message),
                    BatchError::Index { .. } | BatchError::TooManyEnvs { .. } | BatchError::Parameter { .. } => {
                        classes::ArgumentError::new_err(message)
                    }
                    // Converted to `CoreError::Spec` on the way in; mapped the same way if it comes here.
                    BatchError::Spec(e) => spec_error_at(message, e.path()),
                }
            }
        }
    }
}

/// Any core error as its Python exception: `.map_err(py_err)?`.
pub(crate) fn py_err(e: impl Into<CoreError>) -> PyErr {
    PyErr::from(e.into())
}
