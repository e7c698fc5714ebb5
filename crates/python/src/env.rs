//! `aaria._core.Batch`: the native batch of environments behind `AariaEnv` / `AariaVectorEnv`.

use crate::arrays::output;
use crate::errors::{classes, py_err};
use crate::guard::{detached, interruptible_if};
use crate::results::{PyStep, estimate_errors_of, obs_array, obs_array_parts, outcome_arrays, reward_term_arrays};
use aaria_env::InitialState;
use aaria_env::OBS_BOUND;
use aaria_env::{Batch, BatchError, EnvState};
use aaria_robot::MAX_DOF;
use numpy::ndarray::Array1;
use numpy::{IntoPyArray, PyArray1, PyArrayDyn, PyReadonlyArrayDyn};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::sync::{Mutex, PoisonError};

/// `num_envs` environments of one spec (JSON text), environment `i` seeded `seed + i`.
#[pyclass(name = "Batch", module = "aaria._core", frozen)]
pub(crate) struct PyBatch {
    batch: Mutex<Batch>,
}

impl PyBatch {
    fn with<T>(&self, f: impl FnOnce(&mut Batch) -> T) -> T {
        // A panic caught while the lock was held leaves it poisoned; the batch is still used
        // (the caller was told by an `InternalError` that it may be inconsistent).
        f(&mut self.batch.lock().unwrap_or_else(PoisonError::into_inner))
    }

    /// An `ArgumentError` unless `i` names an environment of the batch.
    fn check_index(&self, i: usize) -> PyResult<()> {
        let n = self.with(|b| b.num_envs());
        if i >= n {
            return Err(classes::ArgumentError::new_err(format!("env index {i} out of range (num_envs = {n})")));
        }
        Ok(())
    }
}

#[pymethods]
impl PyBatch {
    #[new]
    fn new(py: Python<'_>, spec: &str, num_envs: usize, seed: u64) -> PyResult<Self> {
        // Thousands of envs take a second or more to build: Ctrl-C stops it.
        let batch = interruptible_if(py, num_envs >= 1024, |stop| Batch::new_until(spec, num_envs, seed, stop))?
            .map_err(py_err)?;
        Ok(Self { batch: Mutex::new(batch) })
    }

    /// Rebuilds a batch from each environment's exact state (JSON text, as `__reduce__` gives
    /// it): the copy continues bit for bit. A bad state raises `SpecError` naming the field.
    #[staticmethod]
    fn _restore(py: Python<'_>, spec: &str, states: Vec<String>) -> PyResult<Self> {
        let batch = detached(py, || {
            let states = states
                .iter()
                .enumerate()
                .map(|(i, text)| EnvState::from_json(text).map_err(|e| e.within(&format!("states[{i}]")).into()));
            Batch::restore(spec, states.collect::<Result<Vec<_>, BatchError>>()?)
        })?
        .map_err(py_err)?;
        Ok(Self { batch: Mutex::new(batch) })
    }

    /// Pickling (and `copy.deepcopy`): the spec, and per environment its exact state (what it
    /// was reset with and where it is since, JSON text of a size that does not grow with the
    /// episode); unpickling rebuilds it bit for bit.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let (spec, states) = slf.get().with(|b| {
            let states: Vec<String> = b.states().iter().map(EnvState::to_json).collect();
            (b.spec().to_string(), states)
        });
        let args = PyTuple::new(py, [spec.into_pyobject(py)?.into_any(), states.into_pyobject(py)?])?;
        Ok((slf.get_type().getattr("_restore")?, args))
    }

    /// Control steps per episode of a spec (JSON text), without building any environment.
    #[staticmethod]
    fn spec_episode_steps(spec: &str) -> PyResult<usize> {
        let config = aaria_env::EnvConfig::from_spec(spec).map_err(py_err)?;
        Ok(config.episode_steps())
    }

    /// Most joint rows of a robot in an environment (the capacity of the engine's per-joint
    /// arrays); a spec's layouts have `joint_slots` of them.
    #[classattr]
    fn max_dof() -> usize {
        MAX_DOF
    }

    /// Joint slots the actions and the observation's joint parts are padded to: the spec's most
    /// joint rows, at least 6.
    #[getter]
    fn joint_slots(&self) -> usize {
        self.with(|b| b.layout().slots)
    }

    /// Bound of every observation entry.
    #[classattr]
    fn obs_bound() -> f32 {
        OBS_BOUND
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.with(|b| b.num_envs())
    }

    /// Length of one action row.
    #[getter]
    fn action_dim(&self) -> usize {
        self.with(|b| b.action_dim())
    }

    /// Control steps per episode.
    #[getter]
    fn episode_steps(&self) -> usize {
        self.with(|b| b.config().episode_steps())
    }

    /// Control step, s.
    #[getter]
    fn control_dt(&self) -> f64 {
        self.with(|b| b.config().control_dt())
    }

    /// `(low, high)` float32 bounds of the observation vector (masks 0..1, the rest ±obs_bound).
    fn observation_bounds<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>) {
        let (low, high) = self.with(|b| b.layout().bounds());
        (low.into_pyarray(py), high.into_pyarray(py))
    }

    /// `{name: (start, end)}` of the observation vector.
    fn layout<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (name, start, end) in self.with(|b| b.layout().named().collect::<Vec<_>>()) {
            dict.set_item(name, (start, end))?;
        }
        Ok(dict)
    }

    /// Resets environment `i` with `seed` (a new robot, state and target); the robot is drawn
    /// from `robot` (a robot spec as JSON text: concrete, or with distributions) instead of the
    /// batch's spec when given, or is the one `seed` draws with the fields of `parameters` set
    /// (JSON text of `[[path, value], ...]`, set in order: `joints[1].a`, `payload.mass`); the
    /// episode starts at `q`,
    /// `qd` when given (both or neither).
    #[pyo3(signature = (i, seed, robot=None, parameters=None, q=None, qd=None))]
    #[allow(clippy::too_many_arguments)]
    fn reset(
        &self,
        py: Python<'_>,
        i: usize,
        seed: u64,
        robot: Option<String>,
        parameters: Option<String>,
        q: Option<Vec<f64>>,
        qd: Option<Vec<f64>>,
    ) -> PyResult<()> {
        let initial = match (q, qd) {
            (None, None) => None,
            (Some(q), Some(qd)) => Some(InitialState { q, qd }),
            _ => return Err(classes::ArgumentError::new_err("q and qd: give both or neither")),
        };
        let parameters = parameters.map(|text| changed_fields(&text)).transpose()?;
        if parameters.is_some() && robot.is_some() {
            return Err(classes::ArgumentError::new_err("options: give 'robot' or 'parameters', not both"));
        }
        self.with(|b| {
            detached(py, || match &parameters {
                Some(fields) => b.reset_with_parameters(i, seed, fields, initial.as_ref()),
                None => b.reset_with(i, seed, robot.as_deref(), initial.as_ref()),
            })
        })?
        .map_err(py_err)
    }

    /// Resets the environments `envs` with `seeds` (one each: a new robot, state and target from
    /// the batch's spec) in one call, without the GIL: the autoreset of the envs that ended.
    fn reset_many(&self, py: Python<'_>, envs: Vec<usize>, seeds: Vec<u64>) -> PyResult<()> {
        if envs.len() != seeds.len() {
            let message = format!("seeds: expected {} seeds (one per env), got {}", envs.len(), seeds.len());
            return Err(classes::ArgumentError::new_err(message));
        }
        for &i in &envs {
            self.check_index(i)?;
        }
        self.with(|b| {
            detached(py, || envs.iter().zip(&seeds).try_for_each(|(&i, &seed)| b.reset_with(i, seed, None, None)))
        })?
        .map_err(py_err)
    }

    /// Steps the environments whose `active` entry is true (all if None) with `actions`
    /// `(num_envs, max_dof)` float32, in parallel without the GIL, and returns everything the
    /// step gave in one call, by name (EnvPool's `step`): `obs` `(num_envs, obs_size)` float32,
    /// `reward`, `terminated`, `truncated`, `diverged`, `reward_task`, `reward_ctrl`,
    /// `estimate_error`, each `(num_envs,)` (float64 or bool), and with `labels_of=i` `labels`,
    /// the labels of environment `i` after the step (as `labels(i)`).
    #[pyo3(signature = (actions, active=None, labels_of=None))]
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: PyReadonlyArrayDyn<'_, f32>,
        active: Option<Vec<bool>>,
        labels_of: Option<usize>,
    ) -> PyResult<Bound<'py, PyDict>> {
        if let Some(i) = labels_of {
            self.check_index(i)?;
        }
        let a =
            actions.as_slice().map_err(|_| classes::ShapeError::new_err("actions: must be C-contiguous float32"))?;
        // One lock for the step and everything it gave.
        let (obs, outcomes, errors) = self.with(|b| {
            detached(py, || b.step(a, active.as_deref()))?.map_err(py_err)?;
            Ok::<_, PyErr>((obs_array_parts(b), b.outcomes().to_vec(), estimate_errors_of(b)))
        })?;
        let (reward, terminated, truncated, diverged) = outcome_arrays(py, &outcomes);
        let (task, ctrl) = reward_term_arrays(py, &outcomes);
        let n = errors.len();
        let step = PyDict::new(py);
        step.set_item(intern!(py, "obs"), obs_array(py, obs))?;
        step.set_item(intern!(py, "reward"), reward)?;
        step.set_item(intern!(py, "terminated"), terminated)?;
        step.set_item(intern!(py, "truncated"), truncated)?;
        step.set_item(intern!(py, "diverged"), diverged)?;
        step.set_item(intern!(py, "reward_task"), task)?;
        step.set_item(intern!(py, "reward_ctrl"), ctrl)?;
        step.set_item(intern!(py, "estimate_error"), output(py, errors, None, &[n]))?;
        if let Some(i) = labels_of {
            step.set_item(intern!(py, "labels"), self.labels(py, i, true)?)?;
        }
        Ok(step)
    }

    /// Steps the one environment of a batch of one under `action` (its action row, float32), for
    /// the single env: a [`PyStep`] whose fields are the names of [`step`](Self::step), `obs`
    /// `(obs_size,)` float32 and the outcomes as Python scalars (one array per step where `step`
    /// makes eight), and with `labels=True` `labels`, its labels after the step but the robot,
    /// which a step does not change (as `labels(0, robot=False)`).
    #[pyo3(signature = (action, labels=false))]
    fn step_one(&self, py: Python<'_>, action: PyReadonlyArrayDyn<'_, f32>, labels: bool) -> PyResult<PyStep> {
        let a = action.as_slice().map_err(|_| classes::ShapeError::new_err("action: must be C-contiguous float32"))?;
        let (obs, o, estimate_error) = self.with(|b| {
            if b.num_envs() != 1 {
                let message = format!("step_one steps a batch of one env; this one has {}", b.num_envs());
                return Err(classes::ArgumentError::new_err(message));
            }
            detached(py, || b.step(a, None))?.map_err(py_err)?;
            Ok((b.observations().to_vec(), b.outcomes()[0], b.sim(0).estimate_error()))
        })?;
        let labels = if labels { Some(self.labels(py, 0, false)?.unbind()) } else { None };
        Ok(PyStep::new(py, obs, o, estimate_error, labels))
    }

    /// A fresh copy of the observations, `(num_envs, obs_size)` float32.
    fn observations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f32>> {
        obs_array(py, self.with(|b| obs_array_parts(b)))
    }

    /// `(reward float64, terminated bool, truncated bool, diverged bool)`, each `(num_envs,)`.
    #[allow(clippy::type_complexity)]
    fn outcomes<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>) {
        outcome_arrays(py, &self.with(|b| b.outcomes().to_vec()))
    }

    /// Names of the reward's two terms (`reward_dist` or `reward_estimate`, then `reward_ctrl`).
    #[getter]
    fn reward_term_names(&self) -> [&'static str; 2] {
        self.with(|b| b.config().task.reward_term_names())
    }

    /// Whether the environment keeps an estimate whose error `info["estimate_error"]` reports
    /// (identification and excitation; the active task's estimator runs outside it).
    #[getter]
    fn estimates(&self) -> bool {
        self.with(|b| b.config().task.keeps_estimate())
    }

    /// The last step's reward terms `(task, ctrl)`, each `(num_envs,)` float64; their sum is the
    /// reward.
    fn reward_terms<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<f64>>) {
        reward_term_arrays(py, &self.with(|b| b.outcomes().to_vec()))
    }

    /// The normalised estimate error of every environment, `(num_envs,)` float64: the last step's
    /// (identification) or the current least-squares estimate's (excitation); 0 for other tasks.
    fn estimate_errors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        let errors = self.with(|b| estimate_errors_of(b));
        let n = errors.len();
        output(py, errors, None, &[n])
    }

    /// The excitation task's least-squares estimate of environment `i`: `estimate`, `truth`,
    /// `prior_mean` (`(n,)`, n = 10·n_bodies + dof: inertial parameters per body, then damping),
    /// `information` (`(n, n)`, prior included), `validation_gram` (`(n, n)`), `n_bodies`, `dof`,
    /// `samples`, `error`. `None` for other tasks.
    fn estimator<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.check_index(i)?;
        let Some(parts) = self.with(|b| {
            let s = b.sim(i);
            s.estimator().map(|e| {
                let vectors = [e.estimate(), e.truth(), e.prior_mean()].map(<[f64]>::to_vec);
                let matrices = [e.information(), e.validation_gram()].map(<[f64]>::to_vec);
                (vectors, matrices, e.n_bodies(), s.dof(), e.samples(), e.error())
            })
        }) else {
            return Ok(None);
        };
        let (vectors, matrices, n_bodies, dof, samples, error) = parts;
        let n = vectors[0].len();
        let dict = PyDict::new(py);
        for (name, v) in ["estimate", "truth", "prior_mean"].into_iter().zip(vectors) {
            dict.set_item(name, output(py, v, None, &[n]))?;
        }
        for (name, m) in ["information", "validation_gram"].into_iter().zip(matrices) {
            dict.set_item(name, output(py, m, None, &[n, n]))?;
        }
        dict.set_item("n_bodies", n_bodies)?;
        dict.set_item("dof", dof)?;
        dict.set_item("samples", samples)?;
        dict.set_item("error", error)?;
        Ok(Some(dict))
    }

    /// Labels of environment `i`: its robot (JSON text; drawn again from the spec and seed, ~30
    /// µs, so `robot=False` leaves it out), degrees of freedom and target (m).
    #[pyo3(signature = (i, robot=true))]
    fn labels<'py>(&self, py: Python<'py>, i: usize, robot: bool) -> PyResult<Bound<'py, PyDict>> {
        self.check_index(i)?;
        let reports_error = self.estimates();
        let (robot, dof, target, truth, error, prior, sensors) = self.with(|b| -> PyResult<_> {
            let s = b.sim(i);
            let prior = b.prior().map(|p| (p.low().to_vec(), p.high().to_vec()));
            let sensors =
                s.sensors().map(|x| (x.mounts().to_vec(), x.slots().to_vec(), x.mask().len(), x.noise_seed()));
            let error = s.estimate_error();
            let (values, valid) = s.truth();
            let truth = (values.to_vec(), valid.to_vec());
            let robot = robot.then(|| s.robot_json()).transpose().map_err(py_err)?;
            Ok((robot, s.dof(), s.target().to_array(), truth, error, prior, sensors))
        })?;
        let dict = PyDict::new(py);
        if let Some((mounts, slots, n_slots, noise_seed)) = sensors {
            dict.set_item("imu_mounts", crate::sensors::padded_mounts_to_dict(py, &mounts, &slots, n_slots)?)?;
            dict.set_item("noise_seed", noise_seed)?;
        }
        if let Some(robot) = robot {
            dict.set_item("robot", robot)?;
        }
        dict.set_item("dof", dof)?;
        dict.set_item("target", output(py, target.to_vec(), None, &[3]))?;
        if let Some((lo, hi)) = prior {
            let n = truth.0.len();
            dict.set_item("parameters", output(py, truth.0, None, &[n]))?;
            dict.set_item("parameters_mask", Array1::from_iter(truth.1).into_pyarray(py))?;
            dict.set_item("prior_low", output(py, lo, None, &[n]))?;
            dict.set_item("prior_high", output(py, hi, None, &[n]))?;
        }
        if reports_error {
            dict.set_item("estimate_error", error)?;
        }
        Ok(dict)
    }

    /// A picture of environment `i` at its current state: `(height, width, 3)` uint8 sRGB, seen
    /// through `camera` (JSON text of a camera; default: framing the robot), with the MDH
    /// `frames` and the `imus` if asked. The reach target is drawn as a purple ball.
    #[pyo3(signature = (i, width=480, height=480, camera=None, frames=false, imus=false))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        i: usize,
        width: u32,
        height: u32,
        camera: Option<&str>,
        frames: bool,
        imus: bool,
    ) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
        self.check_index(i)?;
        let camera: Option<aaria_render::Camera> = camera
            .map(|text| {
                aaria_robot::from_json_text(text).map_err(|e| classes::ArgumentError::new_err(format!("camera: {e}")))
            })
            .transpose()?;
        let image = detached(py, || {
            self.with(|b| -> Result<_, String> {
                let shapes = scene_of(b, i, aaria_render::Extras { frames, imus }).map_err(|e| e.to_string())?;
                let camera = camera.unwrap_or_else(|| aaria_render::scene::framing(&shapes));
                aaria_render::draw(&shapes, &camera, width, height).map_err(|e| e.to_string())
            })
        })?;
        let image = image.map_err(classes::ArgumentError::new_err)?;
        let array = numpy::ndarray::Array3::from_shape_vec((height as usize, width as usize, 3), image.rgb)
            .expect("image size");
        Ok(array.into_pyarray(py))
    }

    /// The camera at environment `i`'s tool (looking along the tool's z axis), as JSON text.
    #[pyo3(signature = (i, fov_deg=70.0))]
    fn tool_camera(&self, i: usize, fov_deg: f64) -> PyResult<String> {
        self.check_index(i)?;
        let camera = self.with(|b| aaria_render::Camera::at_tool(&b.sim(i).tool_pose(), fov_deg));
        Ok(camera.to_json())
    }

    /// The camera that frames environment `i`'s robot at its current pose, as JSON text.
    fn default_camera(&self, i: usize) -> PyResult<String> {
        self.check_index(i)?;
        let shapes = self.with(|b| scene_of(b, i, aaria_render::Extras::default())).map_err(py_err)?;
        Ok(aaria_render::scene::framing(&shapes).to_json())
    }
}

/// The shapes of environment `i`: its robot, and the reach task's target.
fn scene_of(
    b: &Batch,
    i: usize,
    extras: aaria_render::Extras,
) -> Result<Vec<aaria_render::Shape>, aaria_robot::SpecError> {
    let sim = b.sim(i);
    let mounts = sim.sensors().map_or(&[][..], |s| s.mounts());
    let mut shapes = aaria_render::scene::robot_shapes(&sim.robot()?, sim.model(), &sim.posed(), mounts, extras);
    if matches!(b.config().task, aaria_env::TaskConfig::Reach { .. }) {
        shapes.push(aaria_render::scene::target_ball(sim.target()));
    }
    Ok(shapes)
}

/// The `(path, value)` pairs of changed fields, from JSON text of `[[path, value], ...]`.
fn changed_fields(text: &str) -> PyResult<Vec<(String, serde_json::Value)>> {
    serde_json::from_str(text).map_err(|e| {
        classes::ArgumentError::new_err(format!("options['parameters']: expected field path -> value pairs ({e})"))
    })
}
