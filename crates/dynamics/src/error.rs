//! Errors of the algorithms (model errors are in [`crate::ModelError`]).

/// Why an algorithm call was refused or failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// An input slice has the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    SizeMismatch {
        /// Name of the argument.
        what: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// The work space was made for another model.
    #[error("data was allocated for a different model")]
    WrongData,
    /// The articulated inertia of a joint is not positive: the model is singular there.
    #[error("joint {dof}: articulated inertia is not positive ({value:e}); the model is singular")]
    Singular {
        /// Degree of freedom at which the elimination failed.
        dof: usize,
        /// The offending pivot.
        value: f64,
    },
    /// The state stopped being finite: the simulation diverged.
    #[error("the simulation diverged at t = {t} s (non-finite state)")]
    Diverged {
        /// Simulated time of the failed step, s.
        t: f64,
    },
    /// A step option is out of range.
    #[error("{0}")]
    BadOption(&'static str),
    /// The caller's stop flag was raised (an interrupt) at simulated time `t`.
    #[error("stopped on request at t = {t} s")]
    Stopped {
        /// Simulated time when the run stopped, s.
        t: f64,
    },
}

/// Checks the length of an input slice.
pub(crate) fn check_len(what: &'static str, s: &[f64], expected: usize) -> Result<(), DynamicsError> {
    if s.len() == expected { Ok(()) } else { Err(DynamicsError::SizeMismatch { what, expected, got: s.len() }) }
}
