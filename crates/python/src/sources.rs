//! What Python passes as a robot or a spec, turned into JSON text here, in native code: JSON
//! text, a dict (numpy numbers and arrays are numbers and lists), a path (`str` or
//! `os.PathLike`), or — for a spec — the name of a spec the package ships (`aaria/specs/*.json`
//! beside this module). The spec's robot is resolved by `aaria_robot::resolve_spec`.

use crate::args::kind_of;
use crate::errors::{classes, py_err};
use aaria_robot::{LEADING_BLANK, SpecError, SpecOverrides};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::{Map, Number, Value};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The folder of the shipped specs: `specs/` beside the native module, set at import.
static SHIPPED_SPECS: OnceLock<PathBuf> = OnceLock::new();

/// Remembers where the shipped specs are, from the module's `__file__`.
pub(crate) fn locate_shipped_specs(module: &Bound<'_, PyModule>) {
    if let Ok(file) = module.getattr("__file__").and_then(|f| f.extract::<PathBuf>())
        && let Some(folder) = file.parent()
    {
        let _ = SHIPPED_SPECS.set(folder.join("specs"));
    }
}

/// A SpecError at `path`.
fn spec_error(path: &str, message: impl Into<String>) -> PyErr {
    py_err(SpecError::invalid(path, message))
}

/// `value` as a JSON value; what JSON cannot hold (a non-finite number, a key that is not text,
/// an object of another type) is a SpecError at its path (`.` for the value itself).
pub(crate) fn to_json(value: &Bound<'_, PyAny>, path: &str) -> PyResult<Value> {
    let here = || if path.is_empty() { ".".to_string() } else { path.to_string() };
    if value.is_none() {
        return Ok(Value::Null);
    }
    if value.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        return Ok(match (value.extract::<i64>(), value.extract::<u64>()) {
            (Ok(n), _) => Value::from(n),
            (_, Ok(n)) => Value::from(n),
            _ => Value::from(value.extract::<f64>()?),
        });
    }
    if value.is_instance_of::<PyFloat>() {
        let x: f64 = value.extract()?;
        return Number::from_f64(x).map(Value::Number).ok_or_else(|| spec_error(&here(), "must be finite"));
    }
    if let Ok(text) = value.cast::<PyString>() {
        return Ok(Value::String(text.to_str()?.to_string()));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        let mut map = Map::new();
        for (key, item) in dict.iter() {
            let Ok(key) = key.cast::<PyString>().map(|k| k.to_string()) else {
                let shown = key.repr().map_or_else(|_| "?".into(), |r| r.to_string());
                return Err(spec_error(&here(), format!("has a key {shown} that is not text")));
            };
            let inner = if path.is_empty() { key.clone() } else { format!("{path}.{key}") };
            map.insert(key, to_json(&item, &inner)?);
        }
        return Ok(Value::Object(map));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items = value.try_iter()?.enumerate().map(|(i, item)| to_json(&item?, &format!("{path}[{i}]")));
        return items.collect::<PyResult<Vec<_>>>().map(Value::Array);
    }
    if is_numpy(value) {
        return to_json(&value.call_method0("tolist")?, path);
    }
    let kind = kind_of(value);
    Err(spec_error(&here(), format!("cannot be JSON ({kind})")))
}

/// Whether `value` is a numpy array or scalar (its type lives in numpy).
fn is_numpy(value: &Bound<'_, PyAny>) -> bool {
    let module = value.get_type().module().map(|m| m.to_string()).unwrap_or_default();
    module == "numpy" && value.hasattr("tolist").unwrap_or(false)
}

/// A path argument (`str` or `os.PathLike`), if `value` is one.
fn as_path(value: &Bound<'_, PyAny>) -> Option<PathBuf> {
    if value.is_instance_of::<PyString>() || value.hasattr("__fspath__").unwrap_or(false) {
        value.extract::<PathBuf>().ok()
    } else {
        None
    }
}

/// [`aaria_robot::read_text_file`] as a Python error.
fn read_text(path: &Path, field: &str, kind: &str) -> PyResult<String> {
    aaria_robot::read_text_file(path, field, kind).map_err(py_err)
}

/// `source` as JSON object text (a string whose first character, after white space and a
/// byte-order mark, is `{`), if it is one.
fn inline_json(source: &Bound<'_, PyAny>) -> Option<String> {
    let text = source.cast::<PyString>().ok()?.to_str().ok()?.trim_start_matches(LEADING_BLANK);
    text.starts_with('{').then(|| text.to_string())
}

/// JSON text of a robot or section: JSON text (starting with `{`), a dict, or a path to a file.
pub(crate) fn json_text(source: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Some(text) = inline_json(source) {
        return Ok(text);
    }
    if source.is_instance_of::<PyDict>() {
        return Ok(to_json(source, "")?.to_string());
    }
    match as_path(source) {
        Some(path) => read_text(&path, ".", "JSON text (which starts with '{')"),
        None => {
            let kind = kind_of(source);
            Err(spec_error(".", format!("expected JSON text, a dict or a path, got {kind}")))
        }
    }
}

/// Names of the shipped specs, sorted.
fn shipped_names() -> Vec<String> {
    let Some(folder) = SHIPPED_SPECS.get() else { return Vec::new() };
    let mut names: Vec<String> = std::fs::read_dir(folder)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.strip_suffix(".json").map(str::to_string))
        .collect();
    names.sort();
    names
}

/// A spec argument as JSON text and the folder of its file (for relative `urdf` paths): JSON
/// text, a dict, a path, or a shipped spec's name.
pub(crate) fn spec_source(source: &Bound<'_, PyAny>) -> PyResult<(String, Option<PathBuf>)> {
    if let Some(text) = inline_json(source) {
        return Ok((text, None));
    }
    if source.is_instance_of::<PyDict>() {
        return Ok((to_json(source, "")?.to_string(), None));
    }
    let Some(path) = as_path(source) else {
        let kind = kind_of(source);
        return Err(classes::ArgumentError::new_err(format!(
            "spec: expected a shipped spec name, a path, JSON text or a dict, got {kind}"
        )));
    };
    if path.is_file() {
        return Ok((read_text(&path, ".", "JSON text (which starts with '{')")?, path.parent().map(Path::to_path_buf)));
    }
    let name = path.display().to_string();
    match SHIPPED_SPECS.get().map(|f| f.join(format!("{name}.json"))).filter(|p| !name.contains('/') && p.is_file()) {
        Some(shipped) => Ok((read_text(&shipped, ".", "JSON")?, None)),
        None => Err(spec_error(
            ".",
            format!("no spec file {name:?} and no shipped spec of that name (have {:?})", shipped_names()),
        )),
    }
}

/// The spec `text` (of a file in `folder`) with its robot resolved and the overrides applied
/// (`aaria.specs.spec_text` passes them: `robot` a robot section or a preset's name,
/// `observation` part names or a section), as JSON text.
#[pyfunction]
#[pyo3(signature = (text, folder=None, robot=None, observation=None))]
pub(crate) fn resolve_spec(
    py: Python<'_>,
    text: &str,
    folder: Option<PathBuf>,
    robot: Option<&Bound<'_, PyAny>>,
    observation: Option<&Bound<'_, PyAny>>,
) -> PyResult<String> {
    let robot = robot.map(|r| to_json(r, "robot")).transpose()?;
    let observation = observation.map(|o| to_json(o, "observation")).transpose()?;
    let overrides = SpecOverrides { robot, observation };
    crate::guard::detached(py, || aaria_robot::resolve_spec(text, folder.as_deref(), &overrides))?.map_err(py_err)
}

/// URDF text of `source`: XML text (starting with `<`) or a path (`str` or `os.PathLike`).
pub(crate) fn urdf_source(source: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(text) = source.cast::<PyString>() {
        return aaria_robot::urdf_text(text.to_str()?, None).map_err(py_err);
    }
    match as_path(source) {
        Some(path) => read_text(&path, "urdf", "URDF text (which starts with '<')"),
        None => {
            let kind = kind_of(source);
            Err(spec_error("urdf", format!("expected URDF text or a path, got {kind}")))
        }
    }
}

/// JSON text of a Python value (`aaria._json.dumps`): numpy numbers and arrays as numbers and
/// lists; what JSON cannot hold is a SpecError at its path.
#[pyfunction]
pub(crate) fn json_dumps(value: &Bound<'_, PyAny>) -> PyResult<String> {
    Ok(to_json(value, "")?.to_string())
}
