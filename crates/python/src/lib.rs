//! `aaria._core`: the native module behind the `aaria` Python package. Conversion only: numpy
//! arrays in and out, the GIL released for batches, core errors mapped to `aaria.errors`.

mod arrays;
mod dataset;
mod env;
mod errors;
mod imu;
mod kernels;
mod robot;
mod sensors;

use pyo3::prelude::*;

/// The native module.
#[pymodule(gil_used = false)]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<imu::PyImu>()?;
    m.add_class::<env::PyBatch>()?;
    m.add_class::<dataset::PyDatasetGenerator>()?;
    Ok(())
}
