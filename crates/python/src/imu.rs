//! `aaria.Imu`: one simulated IMU turning ideal rates and specific forces into readings.

use crate::arrays::{output, real_f64_array};
use crate::errors::{CoreError, classes, py_err};
use crate::guard::detached;
use crate::sources::json_text;
use aaria_imu::glam::DVec3;
use aaria_imu::{Components, Imu, ImuOptions, ImuSpec, PRESET_NAMES, Progress};
use numpy::{PyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use std::sync::Mutex;

/// Parses JSON `text` into `T`, errors as a `SpecError` whose path is prefixed by `what`.
pub(crate) fn parse_json<T: serde::de::DeserializeOwned>(text: &str, what: &str) -> PyResult<T> {
    aaria_robot::from_json_text(text).map_err(|e| py_err(e.within(what)))
}

/// `(gyro, accel)` arrays.
type Readings<'py> = (Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<f64>>);

/// A simulated 6-axis IMU (see docs/imu.md).
#[pyclass(name = "Imu", module = "aaria._core", frozen)]
pub(crate) struct PyImu {
    spec: ImuSpec,
    imu: Mutex<Imu>,
}

#[pymethods]
impl PyImu {
    /// `preset` names a shipped sensor (`Imu.presets()`); `spec` (dict, JSON text or path) replaces
    /// it with your own. Readings come out at `rate_hz`; inputs are at `rate_hz · decimation` and
    /// are averaged in windows of `decimation`. `seed` and `sensor` select the noise streams;
    /// `components` (dict of booleans) turns error terms off.
    #[new]
    #[pyo3(signature = (preset="adis16485".to_string(), rate_hz=100.0, seed=None, sensor=None, spec=None, components=None, decimation=None),
        text_signature = "(preset='adis16485', rate_hz=100.0, seed=None, sensor=None, spec=None, components=None, decimation=None)")]
    fn new(
        #[pyo3(from_py_with = crate::args::named::preset)] preset: String,
        #[pyo3(from_py_with = crate::args::named::rate_hz)] rate_hz: f64,
        seed: Option<&Bound<'_, PyAny>>,
        sensor: Option<&Bound<'_, PyAny>>,
        spec: Option<&Bound<'_, PyAny>>,
        components: Option<&Bound<'_, PyAny>>,
        decimation: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let seed = crate::args::integer_or(seed, "seed", crate::args::MAX_SEED, 0)?;
        let sensor = crate::args::integer_or(sensor, "sensor", u64::from(u32::MAX), 0)? as u32;
        let decimation = crate::args::integer_or(decimation, "decimation", usize::MAX as u64, 1)? as usize;
        let custom = spec.is_some();
        let spec = match spec {
            Some(s) => parse_json(&json_text(s)?, "spec")?,
            None => ImuSpec::preset(&preset).map_err(py_err)?,
        };
        let components = match components {
            Some(c) => parse_json::<Components>(&json_text(c)?, "components")?,
            None => Components::ALL,
        };
        let options = ImuOptions { rate_hz, decimation, seed, sensor, components };
        let imu = Imu::from_spec(&spec, &options).map_err(|error| {
            // A field of the user's own spec is named under `spec.`; options keep their names.
            let at = (custom && !matches!(error.field(), "rate_hz" | "decimation"))
                .then(|| format!("spec.{}", error.field()));
            py_err(CoreError::Imu { error, at })
        })?;
        Ok(Self { spec, imu: Mutex::new(imu) })
    }

    /// Names of the shipped presets.
    #[staticmethod]
    fn presets() -> Vec<&'static str> {
        PRESET_NAMES.to_vec()
    }

    /// A preset's spec as JSON text (copy it, change it, pass it back as `spec=`).
    #[staticmethod]
    fn preset_json(name: &str) -> PyResult<String> {
        let spec = ImuSpec::preset(name).map_err(py_err)?;
        Ok(serde_json::to_string(&spec).expect("a spec always serialises"))
    }

    /// This sensor's spec as JSON text.
    fn spec_json(&self) -> String {
        serde_json::to_string(&self.spec).expect("a spec always serialises")
    }

    /// Output rate, Hz.
    #[getter]
    fn rate_hz(&self) -> f64 {
        self.imu.lock().expect("imu lock").options().rate_hz
    }

    /// Pickling (and `copy.deepcopy`): the spec, the options and where the sensor is in its run;
    /// the copy continues bit for bit like the original.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (String, String, u64, usize, [f64; 3], [f64; 3]))> {
        let this = slf.get();
        let imu = this.imu.lock().expect("imu lock");
        let p = imu.progress();
        let spec = serde_json::to_string(&this.spec).expect("a spec always serialises");
        let options = serde_json::to_string(imu.options()).expect("options always serialise");
        let state = (spec, options, p.readings, p.window, p.sum_rate.to_array(), p.sum_force.to_array());
        Ok((slf.get_type().getattr("_restore")?, state))
    }

    /// The sensor of `spec` and `options` (JSON text) put where `readings`, `window` and the window
    /// sums say (see `__reduce__`).
    #[staticmethod]
    fn _restore(
        py: Python<'_>,
        spec: &str,
        options: &str,
        readings: u64,
        window: usize,
        sum_rate: [f64; 3],
        sum_force: [f64; 3],
    ) -> PyResult<Self> {
        let spec: ImuSpec = parse_json(spec, "spec")?;
        let options: ImuOptions = parse_json(options, "options")?;
        let mut imu = Imu::from_spec(&spec, &options).map_err(py_err)?;
        let progress =
            Progress { readings, window, sum_rate: DVec3::from(sum_rate), sum_force: DVec3::from(sum_force) };
        detached(py, || imu.resume(&progress))?.map_err(py_err)?;
        Ok(Self { spec, imu: Mutex::new(imu) })
    }

    fn __repr__(&self) -> String {
        let imu = self.imu.lock().expect("imu lock");
        let o = imu.options();
        format!(
            "Imu(rate_hz={}, seed={}, sensor={}, decimation={}, readings={})",
            o.rate_hz,
            o.seed,
            o.sensor,
            o.decimation,
            imu.output_count()
        )
    }

    /// Back to t = 0 with the same draws: the next readings repeat the first ones.
    fn reset(&self) {
        self.imu.lock().expect("imu lock").reset();
    }

    /// Readings `(gyro, accel)` from ideal angular rates (rad/s) and specific forces (m/s²) in the
    /// sensor frame, both `(T, 3)`; the outputs are `(T // decimation, 3)` (a partial window is
    /// kept for the next call). Successive calls continue the same noise.
    fn measure<'py>(
        &self,
        py: Python<'py>,
        rate: &Bound<'py, PyAny>,
        specific_force: &Bound<'py, PyAny>,
    ) -> PyResult<Readings<'py>> {
        let (rate, specific_force) =
            (real_f64_array(py, rate, "rate")?, real_f64_array(py, specific_force, "specific_force")?);
        for (name, a) in [("rate", &rate), ("specific_force", &specific_force)] {
            if a.ndim() != 2 || a.shape()[1] != 3 {
                return Err(classes::ShapeError::new_err(format!(
                    "{name}: expected shape (T, 3), got {:?}",
                    a.shape()
                )));
            }
        }
        let (r, f) = (rate.as_slice()?, specific_force.as_slice()?);
        if let Some(i) = r.iter().chain(f).position(|v| !v.is_finite()) {
            return Err(classes::NonFiniteError::new_err(format!("rate/specific_force: value {i} is not finite")));
        }
        let mut imu = self.imu.lock().expect("imu lock");
        let rows = imu.outputs_for(r.len() / 3);
        let (mut gyro, mut accel) = (vec![0.0; 3 * rows], vec![0.0; 3 * rows]);
        let imu_ref: &mut Imu = &mut imu;
        let written = detached(py, || imu_ref.measure(r, f, &mut gyro, &mut accel))?.map_err(py_err)?;
        debug_assert_eq!(written, rows);
        Ok((output(py, gyro, None, &[rows, 3]), output(py, accel, None, &[rows, 3])))
    }
}
