//! The crate's error type. Every variant names the offending input by its field path.

/// Why a spec, option, mount or argument was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ImuError {
    /// [`crate::ImuSpec::preset`] was given a name it does not know.
    #[error("preset: unknown name {name:?} (known: {})", .known.join(", "))]
    UnknownPreset {
        /// The name that was asked for.
        name: String,
        /// The names that exist.
        known: &'static [&'static str],
    },
    /// A field has a value outside its domain.
    #[error("{field}: {reason}")]
    InvalidField {
        /// Path of the field, e.g. `gyro.noise_density` or `mounts[2].position.x`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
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
}

impl ImuError {
    /// The field path this error is about (`"preset"` for an unknown preset).
    pub fn field(&self) -> &str {
        match self {
            ImuError::UnknownPreset { .. } => "preset",
            ImuError::InvalidField { field, .. } => field,
            ImuError::SizeMismatch { what, .. } => what,
        }
    }

    pub(crate) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        ImuError::InvalidField { field: field.into(), reason: reason.into() }
    }

    /// Puts `prefix.` in front of the field path (for nested structures).
    pub(crate) fn within(self, prefix: &str) -> Self {
        match self {
            ImuError::InvalidField { field, reason } => {
                let field = if prefix.is_empty() { field } else { format!("{prefix}.{field}") };
                ImuError::InvalidField { field, reason }
            }
            other => other,
        }
    }
}

/// `Ok` if `x` is finite and ≥ 0.
pub(crate) fn non_negative(field: &str, x: f64) -> Result<(), ImuError> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(ImuError::invalid(field, format!("must be finite and >= 0, got {x}")))
    }
}

/// `Ok` if `x` is finite (any sign).
pub(crate) fn finite(field: &str, x: f64) -> Result<(), ImuError> {
    if x.is_finite() { Ok(()) } else { Err(ImuError::invalid(field, format!("must be finite, got {x}"))) }
}

/// Checks the length of an input slice.
pub(crate) fn check_len(what: &'static str, got: usize, expected: usize) -> Result<(), ImuError> {
    if got == expected { Ok(()) } else { Err(ImuError::SizeMismatch { what, expected, got }) }
}
