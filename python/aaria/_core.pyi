"""Type stubs of the native module ``aaria._core``."""

from os import PathLike
from typing import Any, Literal, final

import numpy as np
import numpy.typing as npt

__all__ = ["Batch", "DatasetGenerator", "Imu", "Robot", "Step", "__version__", "_panic_for_tests", "check_spec", "json_dumps", "resolve_spec"]
__version__: str

_Array = npt.ArrayLike
_F64 = npt.NDArray[np.float64]
_Source = str | PathLike[str] | dict[str, Any]

def check_spec(spec: str) -> None:
    """Checks a whole spec (JSON text) as every consumer reads it; raises SpecError."""

def resolve_spec(text: str, folder: str | PathLike[str] | None = None, robot: Any = None, observation: Any = None) -> str:
    """The spec ``text`` (of a file in ``folder``) with its robot resolved (a ``preset`` or a
    ``urdf`` becomes the ``nominal`` robot) and the overrides applied (``robot`` a robot section
    or a preset's name, ``observation`` part names or a section), as JSON text; raises SpecError."""

def json_dumps(value: Any) -> str:
    """JSON text of a Python value (numpy numbers and arrays as numbers and lists); a value JSON
    cannot hold is a SpecError at its path."""

def _panic_for_tests(message: str, held_gil: bool) -> None:
    """Panics inside the boundary's net (with or without the GIL held): raises InternalError."""

@final
class Robot:
    """A robot built from a concrete MDH description (see docs/spec.md)."""

    @staticmethod
    def from_json(source: _Source) -> Robot:
        """Builds a robot from JSON text, a dict, or a path to a JSON file."""

    @staticmethod
    def from_urdf(source: str | PathLike[str], base: str | None = None, tip: str | None = None) -> Robot:
        """Imports the serial chain of a URDF (XML text or a path) from link ``base`` to link
        ``tip`` as exact MDH rows (docs/urdf.md); raises SpecError naming the element at fault."""

    @staticmethod
    def preset(name: str) -> Robot:
        """A published arm (``Robot.presets()``), sources in ``aaria.presets.preset(name)``."""

    @staticmethod
    def presets() -> list[str]:
        """Names of the presets: ``["panda", "puma560", "ur5"]``."""

    @staticmethod
    def preset_text(name: str) -> str:
        """The preset file ``name`` as JSON text: ``name``, ``description``, ``robot``."""

    @staticmethod
    def sample(spec: _Source, seed: int | None = None) -> Robot:
        """Draws a robot from a randomised spec's robot part with ``seed`` (an integer from 0 to
        2**63 - 1; default 0): a shipped spec name (``"aaria-v0"``), JSON text, a dict or a path."""

    @staticmethod
    def _from_json_text(text: str) -> Robot: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def to_json(self) -> str:
        """The robot as JSON text; ``Robot.from_json(r.to_json())`` is the same robot."""

    def to_mjcf(self, timestep: float = 1e-3) -> str:
        """The robot as an MJCF document for MuJoCo (same bodies, inertias, joints, damping, limits, gravity)."""
    def to_urdf(self) -> str:
        """The robot as a URDF document (gravity in a comment: URDF has no field for it)."""
    @property
    def dof(self) -> int:
        """Number of degrees of freedom ``n``."""

    @property
    def n_bodies(self) -> int:
        """Number of bodies (fixed joints included)."""

    def forward_kinematics(self, q: _Array) -> _F64:
        """World poses of frames 1..n: ``(n_bodies, 4, 4)``, or ``(batch, n_bodies, 4, 4)``."""

    def tool_pose(self, q: _Array) -> _F64:
        """World pose of the tool frame: ``(4, 4)`` or ``(batch, 4, 4)``."""

    def forward_dynamics(self, q: _Array, qd: _Array, tau: _Array) -> _F64:
        """Joint accelerations ``(n,)`` or ``(batch, n)`` under actuator efforts ``tau``, damping and friction acting."""

    def inverse_dynamics(self, q: _Array, qd: _Array, qdd: _Array) -> _F64:
        """Actuator efforts ``(n,)`` or ``(batch, n)`` that produce ``qdd``, damping and friction included."""

    def mass_matrix(self, q: _Array) -> _F64:
        """Joint-space mass matrix ``(n, n)`` or ``(batch, n, n)``."""

    def simulate(
        self,
        q0: _Array,
        qd0: _Array,
        tau: _Array,
        steps: int,
        dt: float = 1e-3,
        substeps: int | None = None,
        integrator: Literal["rk4", "euler", "exponential"] = "rk4",
    ) -> dict[str, _F64]:
        """Simulates ``steps`` control steps; returns ``t (steps+1,)`` and ``q, qd, qdd, tau (steps+1, n)``."""

    def imu_mounts(
        self,
        placement: Literal["fractions", "distances"] = "fractions",
        values: list[float] | None = None,
        misalignment_sigma: float = 0.0,
        seed: int | None = None,
    ) -> dict[str, npt.NDArray[Any]]:
        """Sensor mounts on every link: ``{"body": (M,), "position": (M, 3), "rotation": (M, 3, 3)}``."""

    def ideal_imu(self, q: _Array, qd: _Array, qdd: _Array, mounts: dict[str, Any]) -> tuple[_F64, _F64]:
        """Ideal ``(rate, specific_force)`` at the mounts: ``(M, 3)`` or ``(batch, M, 3)``, sensor frames."""

    def regressor(self, q: _Array, qd: _Array, qdd: _Array) -> _F64:
        """Joint-torque regressor ``(..., dof, 10·n_bodies)``: ``Y @ inertial_parameters()`` is the rigid-body torque."""
    def forward_dynamics_derivatives(self, q: _Array, qd: _Array, tau: _Array, parameters: bool = False) -> dict[str, npt.NDArray[np.float64]]:
        """∂q̈/∂q (``dq``), ∂q̈/∂q̇ (``dqd``, damping included) and ∂q̈/∂τ (``dtau`` = M⁻¹) of
        ``forward_dynamics``, each ``(..., n, n)``, row = acceleration; with `parameters` also
        ``dparameters`` (−M⁻¹·Y, ``(..., n, 10·n_bodies)``) and ``ddamping`` ``(..., n, n)``."""
    def inverse_dynamics_derivatives(self, q: _Array, qd: _Array, qdd: _Array, parameters: bool = False) -> dict[str, npt.NDArray[np.float64]]:
        """∂τ/∂q (``dq``), ∂τ/∂q̇ (``dqd``, damping included) and ∂τ/∂q̈ (``dqdd``, the mass
        matrix) of ``inverse_dynamics``, each ``(..., n, n)``, row = effort; with `parameters`
        also ``dparameters`` (the regressor) and ``ddamping`` (``diag(q̇)``)."""
    def inertial_parameters(self) -> _F64:
        """``[m, m·c, Ixx, Ixy, Ixz, Iyy, Iyz, Izz]`` per body (about the body frame's origin)."""
    def step_jacobian(
        self,
        q: _Array,
        qd: _Array,
        tau: _Array,
        dt: float = 1e-3,
        substeps: int | None = None,
        integrator: Literal["rk4", "euler"] = "rk4",
    ) -> dict[str, Any]:
        """One control step and its Jacobian: ``q``, ``qd`` after it, ``dq``, ``dqd``, ``dtau``
        ``(..., 2n, n)``, ``dparameters`` ``(..., 2n, 10·n_bodies)``, ``ddamping`` ``(..., 2n, n)``
        (rows: positions then velocities after the step) and ``event`` (friction or a limit acted)."""
    def simulate_sensitivities(
        self,
        q0: _Array,
        qd0: _Array,
        tau: _Array,
        steps: int,
        dt: float = 1e-3,
        substeps: int | None = None,
        integrator: Literal["rk4", "euler"] = "rk4",
    ) -> dict[str, npt.NDArray[Any]]:
        """``simulate``'s dict and the sensitivities of every row: ``dq0``, ``dqd0``, ``ddamping``
        ``(steps+1, 2n, n)``, ``dparameters`` ``(steps+1, 2n, 10·n_bodies)``, ``events`` ``(steps+1,)``."""
    def hybrid_dynamics(self, q: _Array, qd: _Array, u: _Array) -> tuple[_F64, _F64]:
        """``(qdd, tau)``: ``u`` is the effort of torque joints and the acceleration of motion joints."""
    def hybrid_dynamics_derivatives(self, q: _Array, qd: _Array, u: _Array) -> dict[str, npt.NDArray[np.float64]]:
        """``dqdd_dq``, ``dqdd_dqd``, ``dqdd_du``, ``dtau_dq``, ``dtau_dqd``, ``dtau_du`` of
        ``hybrid_dynamics``, each ``(..., n, n)``."""

    def energy(self, q: _Array, qd: _Array) -> tuple[Any, Any]:
        """``(kinetic, potential)`` in J: floats, or arrays ``(batch,)``."""

@final
class Imu:
    """A simulated 6-axis IMU: ideal sensor-frame rates and specific forces in, readings out."""

    def __new__(
        cls,
        preset: str = "adis16485",
        rate_hz: float = 100.0,
        seed: int | None = None,
        sensor: int | None = None,
        spec: _Source | None = None,
        components: _Source | None = None,
        decimation: int | None = None,
    ) -> Imu: ...
    @staticmethod
    def presets() -> list[str]:
        """Names of the shipped presets."""

    @staticmethod
    def preset_json(name: str) -> str:
        """A preset's spec as JSON text."""

    def spec_json(self) -> str:
        """This sensor's spec as JSON text."""

    @property
    def rate_hz(self) -> float:
        """Output rate, Hz."""

    def reset(self) -> None:
        """Back to t = 0 with the same draws."""

    def measure(self, rate: _Array, specific_force: _Array) -> tuple[_F64, _F64]:
        """``(gyro, accel)`` readings ``(T // decimation, 3)`` from ideal ``(T, 3)`` inputs."""

    def __reduce__(self) -> tuple[Any, tuple[str, str, int, int, list[float], list[float]]]: ...
    @staticmethod
    def _restore(spec: str, options: str, readings: int, window: int, sum_rate: list[float], sum_force: list[float]) -> Imu: ...

@final
class Step:
    """What one step of a batch of one gave (``Batch.step_one``), by the names ``Batch.step`` uses."""

    @property
    def obs(self) -> npt.NDArray[np.float32]: ...
    @property
    def reward(self) -> float: ...
    @property
    def terminated(self) -> bool: ...
    @property
    def truncated(self) -> bool: ...
    @property
    def diverged(self) -> bool: ...
    @property
    def reward_task(self) -> float: ...
    @property
    def reward_ctrl(self) -> float: ...
    @property
    def estimate_error(self) -> float: ...
    @property
    def labels(self) -> dict[str, Any] | None: ...

@final
class Batch:
    """``num_envs`` environments of one spec (JSON text), environment ``i`` seeded ``seed + i``."""

    max_dof: int
    obs_bound: float

    def __new__(cls, spec: str, num_envs: int, seed: int) -> Batch: ...
    @staticmethod
    def spec_episode_steps(spec: str) -> int: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def action_dim(self) -> int: ...
    @property
    def joint_slots(self) -> int: ...
    @property
    def episode_steps(self) -> int: ...
    @property
    def control_dt(self) -> float: ...
    def layout(self) -> dict[str, tuple[int, int]]: ...
    def observation_bounds(self) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]: ...
    @staticmethod
    def _restore(spec: str, states: list[str]) -> Batch: ...
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]: ...
    def reset(
        self, i: int, seed: int, robot: str | None = None, parameters: str | None = None, q: list[float] | None = None, qd: list[float] | None = None
    ) -> None: ...
    def reset_many(self, envs: list[int], seeds: list[int]) -> None: ...
    def step(self, actions: npt.NDArray[np.float32], active: list[bool] | None = None, labels_of: int | None = None) -> dict[str, Any]: ...
    def step_one(self, action: npt.NDArray[np.float32], labels: bool = False) -> Step: ...
    @property
    def reward_term_names(self) -> list[str]: ...
    @property
    def estimates(self) -> bool: ...
    def reward_terms(self) -> tuple[_F64, _F64]: ...
    def observations(self) -> npt.NDArray[np.float32]: ...
    def outcomes(self) -> tuple[_F64, npt.NDArray[np.bool_], npt.NDArray[np.bool_], npt.NDArray[np.bool_]]: ...
    def labels(self, i: int, robot: bool = True) -> dict[str, Any]: ...
    def estimate_errors(self) -> _F64: ...
    def estimator(self, i: int) -> dict[str, Any] | None: ...
    def render(
        self, i: int, width: int = 480, height: int = 480, camera: str | None = None, frames: bool = False, imus: bool = False
    ) -> npt.NDArray[np.uint8]: ...
    def default_camera(self, i: int) -> str: ...
    def tool_camera(self, i: int, fov_deg: float = 70.0) -> str: ...

@final
class DatasetGenerator:
    """The episodes of one spec (JSON text): exact records, labels and measurements."""

    def __new__(cls, spec: str) -> DatasetGenerator: ...
    @property
    def samples(self) -> int: ...
    @property
    def rate_hz(self) -> float: ...
    @property
    def has_noise(self) -> bool: ...
    @property
    def channels(self) -> list[tuple[str, str]]: ...
    @property
    def copies(self) -> list[str]: ...
    @property
    def labels(self) -> list[tuple[str, list[int], str, str, int]]: ...
    def generate(
        self, seed: int, first: int, count: int, threads: int | None = None
    ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.int64], _F64, list[str]]: ...
    def measure(self, clean: npt.NDArray[np.float32], ints: npt.NDArray[np.int64], sensing: str | None = None) -> npt.NDArray[np.float32]: ...
