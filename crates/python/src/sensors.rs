//! Sensor mounts between Python dicts of arrays and `aaria_imu::Mount`.

use crate::errors::classes;
use aaria_dynamics::glam::{DMat3, DVec3};
use aaria_imu::{Mount, THESIS_FRACTIONS};
use aaria_robot::Placement;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `{"body": (M,) int64, "position": (M, 3), "rotation": (M, 3, 3)}`.
pub(crate) fn mounts_to_dict<'py>(py: Python<'py>, mounts: &[Mount]) -> PyResult<Bound<'py, PyDict>> {
    let m = mounts.len();
    let body = Array1::from_iter(mounts.iter().map(|x| x.body as i64));
    let position = Array2::from_shape_fn((m, 3), |(i, k)| mounts[i].position[k]);
    let rotation = Array3::from_shape_fn((m, 3, 3), |(i, r, c)| mounts[i].rotation.col(c)[r]);
    let dict = PyDict::new(py);
    dict.set_item("body", body.into_pyarray(py))?;
    dict.set_item("position", position.into_pyarray(py))?;
    dict.set_item("rotation", rotation.into_pyarray(py))?;
    Ok(dict)
}

/// Mounts padded to `n_slots` fixed slots (`slots[k]` is mount k's), so that every environment's
/// labels have one shape: `body` is −1 and the rest zero in empty slots.
pub(crate) fn padded_mounts_to_dict<'py>(
    py: Python<'py>,
    mounts: &[Mount],
    slots: &[usize],
    n_slots: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let mut body = Array1::from_elem(n_slots, -1i64);
    let mut position = Array2::zeros((n_slots, 3));
    let mut rotation = Array3::zeros((n_slots, 3, 3));
    for (m, &s) in mounts.iter().zip(slots) {
        body[s] = m.body as i64;
        for r in 0..3 {
            position[(s, r)] = m.position[r];
            for c in 0..3 {
                rotation[(s, r, c)] = m.rotation.col(c)[r];
            }
        }
    }
    let dict = PyDict::new(py);
    dict.set_item("body", body.into_pyarray(py))?;
    dict.set_item("position", position.into_pyarray(py))?;
    dict.set_item("rotation", rotation.into_pyarray(py))?;
    Ok(dict)
}

fn float_array<'py>(py: Python<'py>, dict: &Bound<'py, PyAny>, key: &str, shape: &[usize]) -> PyResult<Vec<f64>> {
    let np = py.import("numpy")?;
    let item = dict.get_item(key).map_err(|_| classes::ArgumentError::new_err(format!("mounts: missing {key:?}")))?;
    let array = np.call_method1("ascontiguousarray", (item, np.getattr("float64")?))?;
    let array: PyReadonlyArrayDyn<'py, f64> = array.extract()?;
    if array.shape() != shape {
        return Err(classes::ShapeError::new_err(format!(
            "mounts[{key:?}]: expected shape {shape:?}, got {:?}",
            array.shape()
        )));
    }
    Ok(array.as_slice()?.to_vec())
}

/// Reads and validates mounts (body index below `n_bodies`, finite position, proper rotation).
pub(crate) fn mounts_from_dict(py: Python<'_>, dict: &Bound<'_, PyAny>, n_bodies: usize) -> PyResult<Vec<Mount>> {
    if !dict.is_instance_of::<pyo3::types::PyDict>() {
        let kind = crate::args::kind_of(dict);
        return Err(classes::ArgumentError::new_err(format!(
            "mounts: expected a dict with body, position and rotation (as imu_mounts returns), got {kind}"
        )));
    }
    let bodies: Vec<i64> = py
        .import("numpy")?
        .call_method1(
            "asarray",
            (dict.get_item("body").map_err(|_| classes::ArgumentError::new_err("mounts: missing \"body\""))?,),
        )?
        .call_method0("tolist")?
        .extract()
        .map_err(|_| classes::ShapeError::new_err("mounts[\"body\"]: expected a 1-D array of integers"))?;
    let m = bodies.len();
    let position = float_array(py, dict, "position", &[m, 3])?;
    let rotation = float_array(py, dict, "rotation", &[m, 3, 3])?;
    let mut mounts = Vec::with_capacity(m);
    for (i, &b) in bodies.iter().enumerate() {
        if b < 0 || b as usize >= n_bodies {
            return Err(classes::ArgumentError::new_err(format!(
                "mounts.body[{i}]: no body {b} (the robot has {n_bodies})"
            )));
        }
        let p = DVec3::from_slice(&position[3 * i..3 * i + 3]);
        let r = &rotation[9 * i..9 * i + 9];
        let rot = DMat3::from_cols_array(&[r[0], r[3], r[6], r[1], r[4], r[7], r[2], r[5], r[8]]);
        let mount = Mount::new(b as usize, p, rot);
        mount.validate().map_err(|e| classes::ArgumentError::new_err(format!("mounts[{i}].{e}")))?;
        mounts.push(mount);
    }
    Ok(mounts)
}

/// The IMU placement of `imu_mounts`' arguments: `"fractions"` of each link's length (default
/// the thesis's) or `"distances"` (m, `values` needed).
pub(crate) fn placement(placement: &str, values: Option<Vec<f64>>) -> PyResult<Placement> {
    match (placement, values) {
        ("fractions", v) => Ok(Placement::Fractions(v.unwrap_or_else(|| THESIS_FRACTIONS.to_vec()))),
        ("distances", Some(v)) => Ok(Placement::Distances(v)),
        ("distances", None) => Err(classes::ArgumentError::new_err("values: distances need values (m)")),
        (other, _) => Err(classes::ArgumentError::new_err(format!(
            "placement: unknown {other:?}, expected 'fractions' or 'distances'"
        ))),
    }
}
