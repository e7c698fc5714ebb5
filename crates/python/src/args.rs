//! Integer arguments read strictly: a Python `int` or a numpy integer (anything with
//! `__index__`), never a `bool`, a `float` or text, and within range; anything else is
//! `aaria.ArgumentError` naming the argument (pyo3's own conversion raises `TypeError` or
//! `OverflowError`, which escape `except aaria.AariaError`).

use crate::errors::classes;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyString};

/// Largest seed: seeds are 63-bit (datasets store them as int64).
pub(crate) const MAX_SEED: u64 = (1 << 63) - 1;

/// `value` as an integer in `0..=max`, or an `ArgumentError` naming `name`.
pub(crate) fn integer(value: &Bound<'_, PyAny>, name: &str, max: u64) -> PyResult<u64> {
    let refuse = || {
        let shown = value.repr().map_or_else(|_| "?".to_string(), |r| r.to_string());
        classes::ArgumentError::new_err(format!(
            "{name}: must be an integer from 0 to {max}, got {shown} ({})",
            kind_of(value)
        ))
    };
    if value.is_instance_of::<PyBool>() {
        return Err(refuse());
    }
    let index = value.call_method0("__index__").map_err(|_| refuse())?;
    let n: i128 = index.extract().map_err(|_| refuse())?;
    u64::try_from(n).ok().filter(|&n| n <= max).ok_or_else(refuse)
}

/// An optional integer argument (its signature default `None`): `default` when not given.
pub(crate) fn integer_or(value: Option<&Bound<'_, PyAny>>, name: &str, max: u64, default: u64) -> PyResult<u64> {
    value.map_or(Ok(default), |v| integer(v, name, max))
}

/// A count or size argument: an integer in `0..=max` as `usize`.
pub(crate) fn count(value: &Bound<'_, PyAny>, name: &str, max: usize) -> PyResult<usize> {
    Ok(integer(value, name, max as u64)? as usize)
}

/// An optional link-name argument: a `str`, or an `ArgumentError` naming `name`.
pub(crate) fn link_name(value: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<String>> {
    value
        .map(|v| {
            v.extract::<String>().map_err(|_| {
                classes::ArgumentError::new_err(format!("{name}: expected a link name (str), got {}", kind_of(v)))
            })
        })
        .transpose()
}

/// The type name of `value`, for messages.
pub(crate) fn kind_of(value: &Bound<'_, PyAny>) -> String {
    value.get_type().name().map_or_else(|_| "?".to_string(), |n| n.to_string())
}

/// A real-number argument: a Python or numpy number (not a `bool`, not text), as `f64`; its range
/// is the caller's to check.
pub(crate) fn real(value: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let refuse = || classes::ArgumentError::new_err(format!("{name}: expected a number, got {}", kind_of(value)));
    if value.is_instance_of::<PyBool>() || value.is_instance_of::<PyString>() {
        return Err(refuse());
    }
    value.extract::<f64>().map_err(|_| refuse())
}

/// A text argument (`str`), or an `ArgumentError` naming `name`.
pub(crate) fn text(value: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    value
        .extract::<String>()
        .map_err(|_| classes::ArgumentError::new_err(format!("{name}: expected text (str), got {}", kind_of(value))))
}

/// A sequence of numbers (a list, tuple or 1-D array; not text), or an `ArgumentError`.
pub(crate) fn reals(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let refuse =
        || classes::ArgumentError::new_err(format!("{name}: expected a sequence of numbers, got {}", kind_of(value)));
    if value.is_instance_of::<PyString>() {
        return Err(refuse());
    }
    value.extract::<Vec<f64>>().map_err(|_| refuse())
}

/// Extractors for `#[pyo3(from_py_with = ...)]`, one per argument so that the error names it.
pub(crate) mod named {
    use pyo3::prelude::*;

    macro_rules! extractor {
        ($fn:ident -> $ty:ty = $conv:ident($name:literal)) => {
            pub(crate) fn $fn(value: &Bound<'_, PyAny>) -> PyResult<$ty> {
                super::$conv(value, $name)
            }
        };
    }
    extractor!(dt -> f64 = real("dt"));
    extractor!(timestep -> f64 = real("timestep"));
    extractor!(rate_hz -> f64 = real("rate_hz"));
    extractor!(misalignment_sigma -> f64 = real("misalignment_sigma"));
    extractor!(integrator -> String = text("integrator"));
    extractor!(placement -> String = text("placement"));
    extractor!(preset -> String = text("preset"));
    extractor!(name -> String = text("name"));

    /// `values` of `imu_mounts`: None or a sequence of numbers.
    pub(crate) fn values(value: &Bound<'_, PyAny>) -> PyResult<Option<Vec<f64>>> {
        if value.is_none() { Ok(None) } else { super::reals(value, "values").map(Some) }
    }
}
