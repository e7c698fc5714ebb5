//! `aaria.Robot`: a concrete robot and its dynamics, batched over a leading axis.

use crate::arrays::{Input, common_batch, output};
use crate::batched::{INLINE_VALUES, PyRobot, check_finite_result, inputs};
use crate::errors::{classes, py_err};
use crate::guard::{abandonable, interruptible_if};
use crate::kernels::{
    crba_kernel, energy_kernel, fd_derivatives_kernel, fd_kernel, fd_parameter_kernel, fk_kernel,
    forward_dynamics_lanes, hybrid_derivatives_kernel, hybrid_kernel, id_derivatives_kernel, id_kernel,
    id_parameter_kernel, regressor_kernel, tool_kernel,
};
use aaria_dynamics::{Data, Model};
use aaria_robot::{RobotDescription, sample_robot};
use aaria_robot::{default_mounts, ideal_readings};
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PySlice};

#[pymethods]
impl PyRobot {
    /// Builds a robot from JSON text (the Python `Robot.from_json` also takes dicts and paths).
    #[staticmethod]
    fn _from_json_text(text: &str) -> PyResult<Self> {
        let description = RobotDescription::from_json(text).map_err(py_err)?;
        Self::build(description)
    }

    /// Builds a robot from its JSON description: a JSON string, a dict, or a path to a file.
    #[staticmethod]
    fn from_json(source: &Bound<'_, PyAny>) -> PyResult<Self> {
        let text = crate::sources::json_text(source)?;
        Self::_from_json_text(&text)
    }

    /// Imports the serial chain of a URDF (XML text or a path) from link `base` (default: the
    /// root) to link `tip` (default: the end of the longest chain of movable joints), as MDH rows
    /// that reproduce it exactly (see `docs/urdf.md`).
    #[staticmethod]
    #[pyo3(signature = (source, base=None, tip=None))]
    fn from_urdf(
        py: Python<'_>,
        source: &Bound<'_, PyAny>,
        base: Option<&Bound<'_, PyAny>>,
        tip: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (base, tip) = (crate::args::link_name(base, "base")?, crate::args::link_name(tip, "tip")?);
        let text = crate::sources::urdf_source(source)?;
        // A large URDF takes seconds in the XML parser, which cannot look at a stop flag: Ctrl-C
        // returns at once and the parse ends by itself (its time bounded by the size limit).
        let description =
            abandonable(py, move || aaria_robot::from_urdf(&text, base.as_deref(), tip.as_deref()))?.map_err(py_err)?;
        Self::build(description)
    }

    /// A published arm (`Robot.presets()`: `panda`, `puma560`, `ur5`), its sources cited in
    /// `aaria.presets.preset(name)["description"]`.
    #[staticmethod]
    fn preset(#[pyo3(from_py_with = crate::args::named::name)] name: String) -> PyResult<Self> {
        Self::build(aaria_robot::preset_robot(&name).map_err(py_err)?)
    }

    /// Names of the presets.
    #[staticmethod]
    fn presets() -> Vec<&'static str> {
        aaria_robot::preset_names()
    }

    /// The preset file `name` as JSON text: `name`, `description` (where every number comes
    /// from) and the concrete `robot`.
    #[staticmethod]
    fn preset_text(#[pyo3(from_py_with = crate::args::named::name)] name: String) -> PyResult<&'static str> {
        aaria_robot::preset_text(&name).map_err(py_err)
    }

    /// Draws a robot from a randomised spec (a shipped spec name such as `"aaria-v0"`, JSON
    /// string, dict or path; see `docs/spec.md`) with `seed`.
    #[staticmethod]
    #[pyo3(signature = (spec, seed=None))]
    fn sample(spec: &Bound<'_, PyAny>, seed: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let seed = crate::args::integer_or(seed, "seed", crate::args::MAX_SEED, 0)?;
        let (text, folder) = crate::sources::spec_source(spec)?;
        let text = aaria_robot::resolve_spec(&text, folder.as_deref(), &Default::default()).map_err(py_err)?;
        let description = sample_robot(&text, seed).map_err(py_err)?;
        Self::build(description)
    }

    /// The robot as JSON text; `Robot.from_json(robot.to_json())` gives the same robot.
    fn to_json(&self) -> String {
        self.description.to_json()
    }

    /// The robot as an MJCF document for MuJoCo (bodies, inertias, joints, damping, friction,
    /// limits, torque motors, gravity; `timestep` in s, MuJoCo's RK4); see docs/dynamics.md.
    #[pyo3(signature = (timestep=1e-3))]
    fn to_mjcf(&self, #[pyo3(from_py_with = crate::args::named::timestep)] timestep: f64) -> PyResult<String> {
        if !(timestep > 0.0 && timestep.is_finite()) {
            return Err(classes::ArgumentError::new_err(format!("timestep: must be > 0 and finite, got {timestep}")));
        }
        Ok(aaria_robot::to_mjcf(&self.model, timestep))
    }

    /// The robot as a URDF document (gravity, which URDF cannot hold, in a comment).
    fn to_urdf(&self) -> String {
        aaria_robot::to_urdf(&self.model)
    }

    /// Number of degrees of freedom.
    #[getter]
    fn dof(&self) -> usize {
        self.model.nv()
    }

    /// Number of bodies (joints, fixed ones included).
    #[getter]
    fn n_bodies(&self) -> usize {
        self.model.n_bodies()
    }

    /// World poses of frames 1..n at `q`: shape `(n_bodies, 4, 4)` (or `(batch, n_bodies, 4, 4)`).
    fn forward_kinematics<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let q = Input::new(py, q, "q", self.model.nv())?;
        self.run(py, &[&q], &[self.model.n_bodies(), 4, 4], fk_kernel)
    }

    /// World pose of the tool frame at `q`: shape `(4, 4)` (or `(batch, 4, 4)`).
    fn tool_pose<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let q = Input::new(py, q, "q", self.model.nv())?;
        self.run(py, &[&q], &[4, 4], tool_kernel)
    }

    /// Joint accelerations under actuator efforts `tau`, with damping and friction acting:
    /// `qdd = M⁻¹·(tau − damping·qd − friction·sign(qd) − C·qd − g)`.
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.nv();
        let [q, qd, tau] = inputs(py, n, [(q, "q"), (qd, "qd"), (tau, "tau")])?;
        match common_batch(&[&q, &qd, &tau])? {
            Some(rows) if rows > 0 && n > 0 => {
                let (q, qd, tau) = (q.values(), qd.values(), tau.values());
                let long = q.len() >= INLINE_VALUES;
                let qdd = interruptible_if(py, long, |stop| forward_dynamics_lanes(&self.model, q, qd, tau, stop))?
                    .map_err(py_err)?;
                check_finite_result(&qdd)?;
                Ok(output(py, qdd, Some(rows), &[n]))
            }
            _ => self.run(py, &[&q, &qd, &tau], &[n], fd_kernel),
        }
    }

    /// Actuator efforts that produce `qdd`, damping and friction included (inverse of
    /// `forward_dynamics`).
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.nv();
        let [q, qd, qdd] = inputs(py, n, [(q, "q"), (qd, "qd"), (qdd, "qdd")])?;
        self.run(py, &[&q, &qd, &qdd], &[n], id_kernel)
    }

    /// The joint-torque regressor `Y(q, qd, qdd)`, shape `(..., dof, 10·n_bodies)`:
    /// `Y @ inertial_parameters() == inverse_dynamics(q, qd, qdd)` without damping and friction
    /// (rigid-body efforts, gravity included). Torque is linear in the parameters, which is what
    /// least-squares identification uses.
    fn regressor<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.nv();
        let [q, qd, qdd] = inputs(py, n, [(q, "q"), (qd, "qd"), (qdd, "qdd")])?;
        let width = aaria_dynamics::PARAMS_PER_BODY * self.model.n_bodies();
        self.run(py, &[&q, &qd, &qdd], &[n, width], regressor_kernel)
    }

    /// The analytic partial derivatives of `forward_dynamics` (damping included; Coulomb
    /// friction's taken as 0) at `(q, qd, tau)`: a dict of `dq` (∂q̈/∂q), `dqd` (∂q̈/∂q̇) and
    /// `dtau` (∂q̈/∂τ = M⁻¹), each `(..., n, n)` with the leading batch axis of the inputs; row
    /// `k` is acceleration `k`, column `j` the variable `j`. With `parameters`, also
    /// `dparameters` (∂q̈/∂π = −M⁻¹·Y, `(..., n, 10·n_bodies)`) and `ddamping` (`(..., n, n)`).
    #[pyo3(signature = (q, qd, tau, parameters=false))]
    fn forward_dynamics_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        parameters: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.model.nv();
        let [q, qd, tau] = inputs(py, n, [(q, "q"), (qd, "qd"), (tau, "tau")])?;
        let blocks: [(&str, &[usize]); 3] = [("dq", &[n, n]), ("dqd", &[n, n]), ("dtau", &[n, n])];
        let dict = self.run_blocks(py, &[&q, &qd, &tau], &blocks, fd_derivatives_kernel)?;
        self.with_parameters(py, dict, parameters, &[&q, &qd, &tau], fd_parameter_kernel)
    }

    /// The analytic partial derivatives of `inverse_dynamics` (damping included; Coulomb friction's
    /// taken as 0) at `(q, qd, qdd)`: a dict of `dq` (∂τ/∂q), `dqd` (∂τ/∂q̇) and `dqdd` (∂τ/∂q̈,
    /// the mass matrix), each `(..., n, n)` with the leading batch axis of the inputs; row `k`
    /// is effort `k`, column `j` the variable `j`. With `parameters`, also `dparameters`
    /// (∂τ/∂π, the regressor, `(..., n, 10·n_bodies)`) and `ddamping` (`diag(q̇)`, `(..., n, n)`).
    #[pyo3(signature = (q, qd, qdd, parameters=false))]
    fn inverse_dynamics_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        parameters: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.model.nv();
        let [q, qd, qdd] = inputs(py, n, [(q, "q"), (qd, "qd"), (qdd, "qdd")])?;
        let blocks: [(&str, &[usize]); 3] = [("dq", &[n, n]), ("dqd", &[n, n]), ("dqdd", &[n, n])];
        let dict = self.run_blocks(py, &[&q, &qd, &qdd], &blocks, id_derivatives_kernel)?;
        self.with_parameters(py, dict, parameters, &[&q, &qd, &qdd], id_parameter_kernel)
    }

    /// The standard inertial parameters, 10 per body `[m, m·cx, m·cy, m·cz, Ixx, Ixy, Ixz, Iyy,
    /// Iyz, Izz]` (kg, kg·m, kg·m²; COM and inertia about the body frame's origin in its axes;
    /// the payload is part of the tool's body).
    fn inertial_parameters<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        let params = aaria_dynamics::inertial_parameters(&self.model);
        let len = params.len();
        output(py, params, None, &[len])
    }

    /// Hybrid dynamics: `u` holds the actuator effort of torque-controlled joints and the
    /// prescribed acceleration of motion-controlled ones (`q`, `qd` their prescribed position and
    /// velocity). Returns `(qdd, tau)`: every joint's acceleration, and every joint's actuator
    /// effort (the given one, or the one the prescribed motion needs, damping included).
    fn hybrid_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let n = self.model.nv();
        let [q, qd, u] = inputs(py, n, [(q, "q"), (qd, "qd"), (u, "u")])?;
        let both = self.run(py, &[&q, &qd, &u], &[2, n], hybrid_kernel)?;
        let (all, both) = (PySlice::full(py), both.into_any());
        Ok((both.get_item((py.Ellipsis(), 0, &all))?, both.get_item((py.Ellipsis(), 1, &all))?))
    }

    /// The analytic partial derivatives of `hybrid_dynamics` at `(q, qd, u)` (damping included,
    /// Coulomb friction's taken as 0): a dict of `dqdd_dq`, `dqdd_dqd`, `dqdd_du`, `dtau_dq`,
    /// `dtau_dqd`, `dtau_du`, each `(..., n, n)` (row: a joint's acceleration or actuator effort,
    /// column: the variable; `u` the effort of torque-controlled joints and the acceleration of
    /// motion-controlled ones).
    fn hybrid_dynamics_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.model.nv();
        let [q, qd, u] = inputs(py, n, [(q, "q"), (qd, "qd"), (u, "u")])?;
        let names = ["dqdd_dq", "dqdd_dqd", "dqdd_du", "dtau_dq", "dtau_dqd", "dtau_du"];
        let shape = [n, n];
        let blocks: Vec<(&str, &[usize])> = names.iter().map(|&name| (name, &shape[..])).collect();
        self.run_blocks(py, &[&q, &qd, &u], &blocks, hybrid_derivatives_kernel)
    }

    /// Mechanical energy at `(q, qd)`: `(kinetic, potential)` in J, potential zero at the base
    /// origin (floats, or arrays of shape `(batch,)`).
    fn energy<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let n = self.model.nv();
        let (q, qd) = (Input::new(py, q, "q", n)?, Input::new(py, qd, "qd", n)?);
        let both = self.run(py, &[&q, &qd], &[2], energy_kernel)?.into_any();
        Ok((both.get_item((py.Ellipsis(), 0))?, both.get_item((py.Ellipsis(), 1))?))
    }

    /// Joint-space mass matrix at `q`: shape `(n, n)` (or `(batch, n, n)`).
    fn mass_matrix<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.nv();
        let q = Input::new(py, q, "q", n)?;
        self.run(py, &[&q], &[n, n], crba_kernel)
    }

    /// Simulates `steps` control steps from `(q0, qd0)` with the actuator efforts `tau` held
    /// (shape `(n,)`, or `(steps, n)` for one row per step). Returns a dict of arrays `t (steps+1,)`,
    /// `q`, `qd`, `qdd`, `tau` `(steps+1, n)`.
    #[pyo3(signature = (q0, qd0, tau, steps, dt=1e-3, substeps=None, integrator="rk4".to_string()),
        text_signature = "($self, q0, qd0, tau, steps, dt=1e-3, substeps=None, integrator='rk4')")]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        q0: &Bound<'py, PyAny>,
        qd0: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        steps: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = crate::args::named::dt)] dt: f64,
        substeps: Option<&Bound<'py, PyAny>>,
        #[pyo3(from_py_with = crate::args::named::integrator)] integrator: String,
    ) -> PyResult<Bound<'py, PyDict>> {
        let steps = crate::args::count(steps, "steps", usize::MAX)?;
        let opts = crate::stepping::step_options(dt, substeps, &integrator)?;
        crate::stepping::simulate(py, &self.model, (q0, qd0, tau), steps, opts)
    }

    /// `simulate` with the forward sensitivities of every recorded state, exact for the
    /// integrator's discrete map (`rk4` or `euler`): the dict of `simulate` and `dq0`, `dqd0`
    /// (`(steps+1, 2n, n)`: rows the positions then the velocities, columns the initial
    /// positions or velocities), `dparameters` (`(steps+1, 2n, 10·n_bodies)`, the standard
    /// inertial parameters of `inertial_parameters`), `ddamping` (`(steps+1, 2n, n)`) and
    /// `events` (`(steps+1,)` bool: a step in which friction or a position limit changed the
    /// state; its sensitivities are those of the smooth dynamics).
    #[pyo3(signature = (q0, qd0, tau, steps, dt=1e-3, substeps=None, integrator="rk4".to_string()),
        text_signature = "($self, q0, qd0, tau, steps, dt=1e-3, substeps=None, integrator='rk4')")]
    #[allow(clippy::too_many_arguments)]
    fn simulate_sensitivities<'py>(
        &self,
        py: Python<'py>,
        q0: &Bound<'py, PyAny>,
        qd0: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        steps: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = crate::args::named::dt)] dt: f64,
        substeps: Option<&Bound<'py, PyAny>>,
        #[pyo3(from_py_with = crate::args::named::integrator)] integrator: String,
    ) -> PyResult<Bound<'py, PyDict>> {
        let steps = crate::args::count(steps, "steps", usize::MAX)?;
        let opts = crate::stepping::step_options(dt, substeps, &integrator)?;
        crate::stepping::simulate_sensitivities(py, &self.model, (q0, qd0, tau), steps, opts)
    }

    /// One control step (`substeps` physics steps of `dt` under the efforts `tau` held) from
    /// `(q, qd)` and its Jacobian, exact for the integrator's discrete map (`rk4` or `euler`),
    /// batched over a leading axis: a dict of the state after the step `q`, `qd` (`(..., n)`),
    /// `dq`, `dqd`, `dtau` (`(..., 2n, n)`: rows the positions then the velocities after the
    /// step, columns the variable), `dparameters` (`(..., 2n, 10·n_bodies)`), `ddamping`
    /// (`(..., 2n, n)`) and `event` (bool, `(...,)`: friction or a limit acted).
    #[pyo3(signature = (q, qd, tau, dt=1e-3, substeps=None, integrator="rk4".to_string()),
        text_signature = "($self, q, qd, tau, dt=1e-3, substeps=None, integrator='rk4')")]
    fn step_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = crate::args::named::dt)] dt: f64,
        substeps: Option<&Bound<'py, PyAny>>,
        #[pyo3(from_py_with = crate::args::named::integrator)] integrator: String,
    ) -> PyResult<Bound<'py, PyDict>> {
        let opts = crate::stepping::step_options(dt, substeps, &integrator)?;
        let [q, qd, tau] = inputs(py, self.model.nv(), [(q, "q"), (qd, "qd"), (tau, "tau")])?;
        let named = crate::stepping::jacobian_blocks(&self.model);
        let blocks: Vec<(&str, &[usize])> = named.iter().map(|(name, shape)| (*name, &shape[..])).collect();
        let dict = self.run_blocks(py, &[&q, &qd, &tau], &blocks, crate::stepping::jacobian_kernel(opts))?;
        crate::stepping::jacobian_dict(py, &self.model, dict, q.batch)
    }

    /// Sensor mounts on every link with a rod: `placement="fractions"` puts them at `values` of the
    /// link length (default the thesis's 0.1, 0.4, 0.6, 0.9), `"distances"` at `values` metres from
    /// the joint; faces cycle top, side, bottom, side; each gets a seeded misalignment of 1σ
    /// `misalignment_sigma` rad. Returns `{"body": (M,), "position": (M, 3), "rotation": (M, 3, 3)}`
    /// (position in the body frame, rotation body_R_sensor).
    #[pyo3(signature = (placement="fractions".to_string(), values=None, misalignment_sigma=0.0, seed=None),
        text_signature = "($self, placement='fractions', values=None, misalignment_sigma=0.0, seed=None)")]
    fn imu_mounts<'py>(
        &self,
        py: Python<'py>,
        #[pyo3(from_py_with = crate::args::named::placement)] placement: String,
        #[pyo3(from_py_with = crate::args::named::values)] values: Option<Vec<f64>>,
        #[pyo3(from_py_with = crate::args::named::misalignment_sigma)] misalignment_sigma: f64,
        seed: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let seed = crate::args::integer_or(seed, "seed", crate::args::MAX_SEED, 0)?;
        let placement = crate::sensors::placement(&placement, values)?;
        let mounts = default_mounts(&self.description, &placement, misalignment_sigma, seed).map_err(py_err)?;
        crate::sensors::mounts_to_dict(py, &mounts)
    }

    /// Ideal IMU readings at `mounts` (as from `imu_mounts`) for the state `(q, qd, qdd)`:
    /// `(rate, specific_force)` in each sensor frame, shapes `(M, 3)` or `(batch, M, 3)`.
    fn ideal_imu<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        mounts: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let n = self.model.nv();
        let mounts = crate::sensors::mounts_from_dict(py, mounts, self.model.n_bodies())?;
        let [q, qd, qdd] = inputs(py, n, [(q, "q"), (qd, "qd"), (qdd, "qdd")])?;
        let m = mounts.len();
        let kernel = |model: &Model, data: &mut Data, args: &[&[f64]], out: &mut [f64]| {
            let (rate, force) = out.split_at_mut(3 * m);
            ideal_readings(model, data, [args[0], args[1], args[2]], &mounts, rate, force)
        };
        let both = self.run(py, &[&q, &qd, &qdd], &[2, m, 3], kernel)?.into_any();
        let all = PySlice::full(py);
        Ok((both.get_item((py.Ellipsis(), 0, &all, &all))?, both.get_item((py.Ellipsis(), 1, &all, &all))?))
    }

    /// `Robot(dof=3, joints="RRP", mass=4.20 kg, payload=0.50 kg)`: R revolute, P prismatic, F
    /// fixed (lower case for motion-controlled joints).
    fn __repr__(&self) -> String {
        let d = &self.description;
        let joints: String = d
            .joints
            .iter()
            .map(|j| {
                let c = match j.kind {
                    aaria_robot::JointType::Prismatic => 'P',
                    aaria_robot::JointType::Revolute => 'R',
                    aaria_robot::JointType::Fixed => 'F',
                };
                if j.control == aaria_robot::Control::Motion { c.to_ascii_lowercase() } else { c }
            })
            .collect();
        let mass: f64 = self.model.joints().iter().map(|j| j.body.mass).sum();
        let payload = d.payload.map_or(0.0, |p| p.mass);
        format!("Robot(dof={}, joints={joints:?}, mass={mass:.2} kg, payload={payload:.2} kg)", self.model.nv())
    }

    /// Pickling (and `copy.deepcopy`): the robot is its JSON description, read back exactly.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        Ok((slf.get_type().getattr("_from_json_text")?, (slf.get().description.to_json(),)))
    }
}
