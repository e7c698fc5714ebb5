//! `aaria._core`: the native module behind the `aaria` Python package. Conversion only: numpy
//! arrays in and out, the GIL released for batches, core errors mapped to `aaria.errors`.

mod args;
mod arrays;
mod batched;
mod dataset;
mod env;
mod errors;
mod guard;
mod imu;
mod kernels;
mod results;
mod robot;
mod sensors;
mod sources;
mod stepping;

use pyo3::prelude::*;

/// Checks a whole spec file (JSON text) as every consumer reads it; raises `SpecError` naming
/// the first offending field.
#[pyfunction]
fn check_spec(py: Python<'_>, spec: &str) -> PyResult<()> {
    let check = || {
        let file = aaria_robot::SpecFile::parse(spec)?;
        aaria_env::check_env_spec(&file)?;
        aaria_dataset::Generator::from_file(&file).map(|_| ())
    };
    guard::detached(py, check)?.map_err(errors::py_err)
}

/// Loads numpy and its C API capsules (the array API and rust-numpy's borrow checking) now, at
/// import. rust-numpy loads them lazily, on the first array it makes or borrows, which runs
/// Python code (numpy imports its modules); a Ctrl-C pending then (a long native call just
/// returned its arrays) raised inside that import and became a panic. Here a failure is an
/// `ImportError` (or the interrupt itself, raised by the import of numpy).
fn load_numpy_api(py: Python<'_>) -> PyResult<()> {
    py.import("numpy")?;
    use numpy::PyArrayMethods;
    let load = || numpy::PyArray1::<f64>::zeros(py, 0, false).readonly().as_slice().is_ok();
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(load)) {
        Ok(true) => Ok(()),
        _ => Err(pyo3::exceptions::PyImportError::new_err("aaria._core: numpy's C API could not be loaded")),
    }
}

/// The native module.
#[pymodule(gil_used = false)]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    load_numpy_api(m.py())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<batched::PyRobot>()?;
    m.add_class::<imu::PyImu>()?;
    m.add_class::<env::PyBatch>()?;
    m.add_class::<results::PyStep>()?;
    m.add_class::<dataset::PyDatasetGenerator>()?;
    m.add_function(wrap_pyfunction!(check_spec, m)?)?;
    m.add_function(wrap_pyfunction!(sources::resolve_spec, m)?)?;
    m.add_function(wrap_pyfunction!(sources::json_dumps, m)?)?;
    sources::locate_shipped_specs(m);
    m.add_function(wrap_pyfunction!(guard::_panic_for_tests, m)?)?;
    Ok(())
}
