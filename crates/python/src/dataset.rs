//! `aaria._core.DatasetGenerator`: the native dataset generator behind `aaria.datasets`.

use crate::errors::py_err;
use crate::guard::{detached, interruptible, interruptible_if};
use aaria_dataset::Generator;
use aaria_dataset::LabelKind;
use aaria_dataset::SensingConfig;
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyArray3, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;

type Shard<'py> = (Bound<'py, PyArray3<f32>>, Bound<'py, PyArray2<i64>>, Bound<'py, PyArray2<f64>>, Vec<String>);

/// The episodes of one spec (JSON text): exact records, labels, and measurements.
#[pyclass(name = "DatasetGenerator", module = "aaria._core", frozen)]
pub(crate) struct PyDatasetGenerator {
    generator: Generator,
}

#[pymethods]
impl PyDatasetGenerator {
    #[new]
    fn new(py: Python<'_>, spec: &str) -> PyResult<Self> {
        // A dataset spec is a whole spec file: its task section is checked as the envs read it
        // (the generator itself reads only the robot, simulation, action, IMU and dataset parts).
        let build = || {
            let file = aaria_robot::SpecFile::parse(spec)?;
            aaria_env::EnvConfig::from_file(&file)?;
            Generator::from_file(&file)
        };
        let generator = detached(py, build)?.map_err(py_err)?;
        Ok(Self { generator })
    }

    /// Output samples per episode.
    #[getter]
    fn samples(&self) -> usize {
        self.generator.samples()
    }

    /// Output rate, Hz.
    #[getter]
    fn rate_hz(&self) -> f64 {
        self.generator.rate_hz()
    }

    /// True when measuring changes the exact record.
    #[getter]
    fn has_noise(&self) -> bool {
        self.generator.has_noise()
    }

    /// `(name, unit)` of every channel, in order.
    #[getter]
    fn channels(&self) -> Vec<(String, String)> {
        self.generator.channels().channels.iter().map(|c| (c.name.clone(), c.unit.to_string())).collect()
    }

    /// Copy names.
    #[getter]
    fn copies(&self) -> Vec<String> {
        self.generator.channels().copies.clone()
    }

    /// `(name, shape, "int" | "float", unit, offset)` of every label.
    #[getter]
    fn labels(&self) -> Vec<(String, Vec<usize>, String, String, usize)> {
        let kind = |k: LabelKind| if k == LabelKind::Int { "int" } else { "float" }.to_string();
        let labels = &self.generator.labels().labels;
        labels
            .iter()
            .map(|l| (l.name.to_string(), l.shape.clone(), kind(l.kind), l.unit.to_string(), l.offset))
            .collect()
    }

    /// Episodes `first .. first + count` of a dataset seeded `seed`: `(clean, ints, floats,
    /// robots)` with `clean` of shape `(count, samples, channels)`; on `threads` threads (default:
    /// the global pool, all cores). The values do not depend on the thread count.
    #[pyo3(signature = (seed, first, count, threads=None))]
    fn generate<'py>(
        &self,
        py: Python<'py>,
        seed: u64,
        first: u64,
        count: usize,
        threads: Option<usize>,
    ) -> PyResult<Shard<'py>> {
        let g = &self.generator;
        let records = interruptible(py, |stop| g.generate_on(threads, seed, first, count, stop))?.map_err(py_err)?;
        let width = g.channels().channels.len();
        let clean = Array3::from_shape_vec((count, g.samples(), width), records.clean).expect("record size");
        let ints = Array2::from_shape_vec((count, g.labels().ints), records.ints).expect("label size");
        let floats = Array2::from_shape_vec((count, g.labels().floats), records.floats).expect("label size");
        Ok((clean.into_pyarray(py), ints.into_pyarray(py), floats.into_pyarray(py), records.robots))
    }

    /// Measurements of exact records `(n, samples, channels)` with the int labels `(n, ints)` of
    /// the same episodes, by the spec's sensing model or `sensing` (JSON text of a `sensing`
    /// section); noise seeds are read from the labels.
    #[pyo3(signature = (clean, ints, sensing=None))]
    fn measure<'py>(
        &self,
        py: Python<'py>,
        clean: PyReadonlyArray3<'py, f32>,
        ints: PyReadonlyArray2<'py, i64>,
        sensing: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let sensing: Option<SensingConfig> = sensing
            .map(|s| {
                let config: SensingConfig = aaria_robot::from_json_text(s).map_err(|e| py_err(e.within("sensing")))?;
                config.validate().map_err(py_err)?;
                Ok::<_, PyErr>(config)
            })
            .transpose()?;
        let shape = clean.shape().to_vec();
        let (clean, ints) = (clean.as_slice()?, ints.as_slice()?);
        let mut out = vec![0.0_f32; clean.len()];
        let g = &self.generator;
        let long = clean.len() >= 1 << 22; // about a tenth of a second of noise
        interruptible_if(py, long, |stop| g.measure(sensing.as_ref(), clean, ints, &mut out, stop))?.map_err(py_err)?;
        Ok(Array3::from_shape_vec((shape[0], shape[1], shape[2]), out).expect("same shape").into_pyarray(py))
    }
}
