"""Least-squares identification on the dynamics regressor: the base parameters of a robot (the
combinations of its standard inertial parameters that joint torques can reveal) and their
estimate from measured motion and torque.

The rigid-body torque is linear in the standard parameters, ``tau = Y(q, qd, qdd) @ pi`` with
``pi`` the ten ``[m, m·c (3), I about the joint frame's origin (xx, xy, xz, yy, yz, zz)]`` of each
body (``aaria.Robot.regressor``, ``aaria.Robot.inertial_parameters``). Some columns of ``Y`` are
zero or combinations of others for every motion (Gautier & Khalil 1990), so only the base
parameters ``beta = pi[independent] + K @ pi[dependent]`` are identifiable; they are found here
numerically, by QR with column pivoting of the regressor stacked over random states (Gautier
1991). Needs scipy (the ``identify`` extra).
"""

from __future__ import annotations

import copy
import json
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from aaria import _core
from aaria.errors import ArgumentError, SimulationDiverged, SingularError

F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class BaseParameters:
    """The base parameters of a robot's structure (the same for every robot of that kinematics).

    ``independent`` and ``dependent`` index the standard parameters (``10·n_bodies``); ``K`` is
    ``(len(independent), len(dependent))`` with ``Y[:, dependent] = Y[:, independent] @ K``."""

    independent: npt.NDArray[np.int64]
    dependent: npt.NDArray[np.int64]
    K: F64

    def __len__(self) -> int:
        return len(self.independent)

    def of(self, standard: npt.ArrayLike) -> F64:
        """The base parameters of standard parameters ``(..., 10·n_bodies)``."""
        pi = np.asarray(standard, np.float64)
        return pi[..., self.independent] + pi[..., self.dependent] @ self.K.T

    def columns(self, regressor: npt.ArrayLike) -> F64:
        """The base regressor: the independent columns of a regressor ``(..., 10·n_bodies)``."""
        return np.asarray(regressor, np.float64)[..., self.independent]


def base_parameters(robot: _core.Robot, states: int = 400, seed: int = 0, tolerance: float = 1e-8) -> BaseParameters:
    """The base parameters of `robot`'s kinematics, from its regressor at `states` random states
    (q, qd, qdd standard normal, seeded): columns whose pivot in QR with column pivoting is below
    `tolerance` times the largest are dependent."""
    from scipy import linalg

    if states * robot.dof < 10 * robot.n_bodies:
        raise ArgumentError(f"states: {states} states give fewer rows than the {10 * robot.n_bodies} parameters")
    rng = np.random.default_rng(seed)
    q, qd, qdd = rng.standard_normal((3, states, robot.dof))
    w = np.asarray(robot.regressor(q, qd, qdd)).reshape(-1, 10 * robot.n_bodies)
    _, r, pivots = linalg.qr(w, mode="economic", pivoting=True)
    diagonal = np.abs(np.diag(r))
    rank = int((diagonal > tolerance * diagonal[0]).sum())
    k = linalg.solve_triangular(r[:rank, :rank], r[:rank, rank:])
    return BaseParameters(np.asarray(pivots[:rank], np.int64), np.asarray(pivots[rank:], np.int64), k)


def least_squares(robot: _core.Robot, base: BaseParameters, q: npt.ArrayLike, qd: npt.ArrayLike, qdd: npt.ArrayLike, tau: npt.ArrayLike) -> F64:
    """The base parameters that best explain joint torques `tau` along the motion ``(q, qd,
    qdd)`` (each ``(T, dof)``), in the least-squares sense; the kinematics are `robot`'s (its
    inertial parameters are not used)."""
    w = base.columns(robot.regressor(q, qd, qdd)).reshape(-1, len(base))
    beta, *_ = np.linalg.lstsq(w, np.asarray(tau, np.float64).reshape(-1), rcond=None)
    return np.asarray(beta, np.float64)


def predicted_torque(robot: _core.Robot, base: BaseParameters, beta: npt.ArrayLike, q: npt.ArrayLike, qd: npt.ArrayLike, qdd: npt.ArrayLike) -> F64:
    """Joint torques ``(T, dof)`` of base parameters `beta` along the motion ``(q, qd, qdd)``."""
    return base.columns(robot.regressor(q, qd, qdd)) @ np.asarray(beta, np.float64)


@dataclass(frozen=True)
class Fit:
    """What :func:`fit` finds in a record: the base parameters `beta` of `robot`'s kinematics,
    each joint's viscous `damping` (N·m·s/rad or N·s/m) and Coulomb `friction` (N·m or N; zeros
    for a term not fitted)."""

    robot: _core.Robot
    base: BaseParameters
    beta: F64
    damping: F64
    friction: F64

    def predict(self, q: npt.ArrayLike, qd: npt.ArrayLike, qdd: npt.ArrayLike) -> F64:
        """Joint torques ``(T, dof)`` along ``(q, qd, qdd)``: rigid body, damping and friction."""
        qd_ = np.asarray(qd, np.float64)
        return predicted_torque(self.robot, self.base, self.beta, q, qd, qdd) + self.damping * qd_ + self.friction * np.sign(qd_)

    def relative_error(self, q: npt.ArrayLike, qd: npt.ArrayLike, qdd: npt.ArrayLike, tau: npt.ArrayLike, rows: npt.ArrayLike | None = None) -> float:
        """RMS of the torque the fit mispredicts over the RMS of `tau` ``(T, dof)``, over the
        equations `rows` (boolean ``(T, dof)``; default all)."""
        tau_ = np.asarray(tau, np.float64)
        used = np.ones(tau_.shape, bool) if rows is None else np.asarray(rows, bool)
        if used.shape != tau_.shape or not used.any():
            raise ArgumentError(f"rows: must be a boolean array of the torques' shape {tau_.shape} with at least one row")
        miss = (self.predict(q, qd, qdd) - tau_)[used]
        return float(np.sqrt(np.mean(miss**2) / np.mean(tau_[used] ** 2)))


def joint_columns(per_joint: list[F64]) -> F64:
    """Regressor columns of per-joint terms: each ``(T, dof)`` array of `per_joint` (``qd`` for
    viscous damping, ``sign(qd)`` for Coulomb friction) as `dof` columns, joint k's value in joint
    k's equation only: ``(T, dof, dof · len(per_joint))`` (`per_joint` not empty)."""
    t, dof = per_joint[0].shape
    out = np.zeros((t, dof, dof * len(per_joint)))
    for i, values in enumerate(per_joint):
        out[:, np.arange(dof), i * dof + np.arange(dof)] = values
    return out


def equations(rows: npt.ArrayLike | None, shape: tuple[int, ...]) -> npt.NDArray[np.bool_]:
    """The boolean mask of torque equations `rows` (all when ``None``), checked against the
    torques' `shape` ``(T, dof)``."""
    used = np.ones(shape, bool) if rows is None else np.asarray(rows, bool)
    if used.shape != tuple(shape):
        raise ArgumentError(f"rows: must be a boolean array of the torques' shape {tuple(shape)}")
    return used


def away_from_limits(robot: _core.Robot, q: npt.ArrayLike, margin: float = 1e-6, window: int = 0) -> npt.NDArray[np.bool_]:
    """Boolean ``(T, dof)``: the equations of joint k at the samples where it is more than
    `margin` (rad or m) inside its position limits, as are the samples before and after (a
    joint on its limit feels a force no regressor column holds). With `window` (samples: the
    length of a smoothing filter the signals went through), every joint's equations within
    `window` samples of a joint's arrival at or departure from a limit are left out too: the
    filter smears the impact over them, in every joint it couples to. All true without limits."""
    q_ = np.atleast_2d(np.asarray(q, np.float64))
    limits = [j.get("limits") for j in json.loads(robot.to_json())["joints"] if j.get("type", "revolute") != "fixed"]
    inside = np.ones(q_.shape, bool)
    for k, bounds in enumerate(limits[: q_.shape[1]]):
        if bounds is not None:
            inside[:, k] = (q_[:, k] > bounds[0] + margin) & (q_[:, k] < bounds[1] - margin)
    neighbours = inside.copy()
    neighbours[1:] &= inside[:-1]
    neighbours[:-1] &= inside[1:]
    if window > 0:
        changes = np.flatnonzero((inside[1:] != inside[:-1]).any(axis=1)) + 1
        near = np.zeros(len(q_), bool)
        for t in changes:
            near[max(t - window, 0) : t + window] = True
        neighbours &= ~near[:, None]
    return neighbours


def fit(
    robot: _core.Robot,
    q: npt.ArrayLike,
    qd: npt.ArrayLike,
    qdd: npt.ArrayLike,
    tau: npt.ArrayLike,
    *,
    damping: bool = True,
    friction: bool = True,
    rows: npt.ArrayLike | None = None,
    base: BaseParameters | None = None,
) -> Fit:
    """Least squares on a record of a robot whose kinematics are `robot`'s (its inertial values,
    damping and friction are not read): the base parameters and, per joint, viscous damping and
    Coulomb friction (each a column of the regressor: ``qd_k`` and ``sign(qd_k)`` in joint k's
    equation), which every shipped robot can have. `rows`, a boolean ``(T, dof)``, are the
    equations to use (default :func:`away_from_limits`: not those of a joint resting on a limit,
    which feels a force no column holds); with `friction`, the equations of a joint at rest are
    left out too (its friction is anywhere within the bound)."""
    base = base_parameters(robot) if base is None else base
    qd_ = np.asarray(qd, np.float64)
    t, dof = qd_.shape
    used = away_from_limits(robot, q) if rows is None else equations(rows, (t, dof))
    if friction:
        used = used & (np.abs(qd_) > 1e-9)
    joint = [qd_] * damping + [np.sign(qd_)] * friction
    extra = joint_columns(joint) if joint else np.zeros((t, dof, 0))
    columns = np.concatenate([base.columns(robot.regressor(q, qd, qdd)), extra], axis=-1)[used]
    x, *_ = np.linalg.lstsq(columns, np.asarray(tau, np.float64)[used], rcond=None)
    terms = np.split(x[len(base) :], len(joint)) if joint else []
    zeros = np.zeros(dof)
    return Fit(robot, base, x[: len(base)], terms[0] if damping else zeros, terms[-1] if friction else zeros)


@dataclass(frozen=True)
class GaussianPrior:
    """A Gaussian prior over the standard parameters ``(p,)`` (and, optionally, `extra`
    quantities that depend on them, such as a payload mass), fitted to draws — for example the
    robots a randomised spec draws. The parameters vary in a subspace (``basis``, ``(p, r)``
    orthonormal, with ``variances`` ``(r,)``); directions the draws never move are held at the
    mean."""

    mean: F64
    basis: F64
    variances: F64
    extra_mean: F64
    extra_cross: F64  # (k, r): covariance of the extra quantities with the subspace coordinates

    @classmethod
    def from_draws(cls, standard: npt.ArrayLike, extra: npt.ArrayLike | None = None, tolerance: float = 1e-10) -> GaussianPrior:
        """The prior of draws ``standard`` ``(n, p)`` and their ``extra`` quantities ``(n, k)``."""
        pi = np.asarray(standard, np.float64)
        more = np.zeros((len(pi), 0)) if extra is None else np.asarray(extra, np.float64).reshape(len(pi), -1)
        mean = pi.mean(0)
        values, vectors = np.linalg.eigh(np.cov(pi, rowvar=False))
        keep = values > tolerance * values.max()
        basis, variances = vectors[:, keep], values[keep]
        z = (pi - mean) @ basis
        cross = (more - more.mean(0)).T @ z / (len(pi) - 1)
        return cls(mean, basis, variances, more.mean(0), cross)


def posterior_mean(
    robot: _core.Robot,
    prior: GaussianPrior,
    q: npt.ArrayLike,
    qd: npt.ArrayLike,
    qdd: npt.ArrayLike,
    tau: npt.ArrayLike,
    noise_std: float | None = None,
) -> tuple[F64, F64]:
    """Bayesian least squares: the posterior mean of the standard parameters given torques `tau`
    along the motion ``(q, qd, qdd)`` (each ``(T, dof)``) under `prior`, with white torque noise
    of `noise_std` (default: the RMS residual of the ordinary least-squares fit in the prior's
    subspace); and the posterior mean of the prior's extra quantities. The data decide the
    combinations they excite, the prior the rest (a mass that is not a base parameter, too)."""
    w = np.asarray(robot.regressor(q, qd, qdd), np.float64).reshape(-1, len(prior.mean))
    residual = np.asarray(tau, np.float64).reshape(-1) - w @ prior.mean
    a = w @ prior.basis
    if noise_std is None:
        fit, *_ = np.linalg.lstsq(a, residual, rcond=None)
        noise_std = float(np.sqrt(((residual - a @ fit) ** 2).sum() / max(len(residual) - a.shape[1], 1)))
    precision = a.T @ a / noise_std**2 + np.diag(1.0 / prior.variances)
    z = np.linalg.solve(precision, a.T @ residual / noise_std**2)
    return prior.mean + prior.basis @ z, prior.extra_mean + prior.extra_cross @ (z / prior.variances)


def _with(description: dict[str, Any], density: float, payload_mass: float) -> _core.Robot:
    """The robot of `description` with every link at `density` and a point payload of
    `payload_mass` at the description's payload COM (the tool frame's origin if none)."""
    robot = copy.deepcopy(description)
    for joint in robot["joints"]:
        joint["link"]["density"] = density
    com = (description.get("payload") or {}).get("com", [0.0, 0.0, 0.0])
    robot["payload"] = {"mass": payload_mass, "com": com}
    return _core.Robot.from_json(robot)


def geometric_columns(description: dict[str, Any]) -> tuple[F64, F64]:
    """For a robot whose links are given by geometry (``link``: density, sections; the MDH table
    and the sections known, the densities not): the standard parameters ``(n_bodies, 10·n_bodies)``
    of each body at unit density (row i: body i's link at 1 kg/m³, the others 0), and those of a
    point payload of 1 kg at the payload's COM ``(10·n_bodies,)`` (the tool frame's origin if
    the description has none; a payload's own inertia is not modelled). The rigid-body torque is then linear
    in the densities and the payload mass: ``Y @ (densities @ unit + payload_mass · payload)``."""
    if not all("link" in j for j in description["joints"]):
        raise ArgumentError("description: every joint needs link geometry (link: density, width, height, radius)")
    empty = _with(description, 1.0, 0.0).inertial_parameters()
    unit = np.zeros((len(description["joints"]), len(empty)))
    for i in range(len(description["joints"])):
        unit[i, 10 * i : 10 * i + 10] = empty[10 * i : 10 * i + 10]
    payload = _with(description, 1.0, 1.0).inertial_parameters() - empty
    return unit, payload


def geometric_least_squares(
    description: dict[str, Any],
    q: npt.ArrayLike,
    qd: npt.ArrayLike,
    qdd: npt.ArrayLike,
    tau: npt.ArrayLike,
    rows: npt.ArrayLike | None = None,
) -> dict[str, Any]:
    """Least squares for a robot of known kinematics and link sections (`description`, the robot
    JSON; its densities, damping and payload mass are not read): the link densities (kg/m³), the
    payload mass (kg, at the description's payload COM) and the joints' viscous damping that best
    explain joint torques `tau` along ``(q, qd, qdd)`` (each ``(T, dof)``). With the geometry known
    these are few unknowns in a model that is exactly linear in them. `rows`, a boolean ``(T, dof)``,
    leaves out the equations of joints at samples where an unmodelled force acts on them (a joint
    resting on its limit: the other joints' equations still hold). ``residual`` is the torque the
    fit leaves unexplained, ``(T, dof)`` (N·m or N; 0 in the rows left out)."""
    robot = _with(description, 1.0, 0.0)
    unit, payload = geometric_columns(description)
    qd_ = np.asarray(qd, np.float64)
    y = np.asarray(robot.regressor(q, qd, qdd), np.float64)  # (T, dof, p)
    dof = qd_.shape[1]
    damping = joint_columns([qd_])
    columns = np.concatenate([y @ unit.T, (y @ payload)[..., None], damping], axis=-1).reshape(-1, len(unit) + 1 + dof)
    measured = np.asarray(tau, np.float64).reshape(-1)
    used = equations(rows, qd_.shape).reshape(-1)
    x, *_ = np.linalg.lstsq(columns[used], measured[used], rcond=None)
    residual = np.where(used, measured - columns @ x, 0.0).reshape(qd_.shape)
    return {"density": x[: len(unit)], "payload_mass": float(x[len(unit)]), "damping": x[len(unit) + 1 :], "residual": residual}


@dataclass(frozen=True)
class OutputErrorFit:
    """What :func:`output_error_fit` finds: `description` (the robot JSON with the fitted link
    densities, payload mass and joint damping), the RMS position misfit `residual` (rad or m,
    over the equations used), the solver's evaluations of the misfit (`evaluations`) and of its
    Jacobian (`jacobians`)."""

    description: dict[str, Any]
    residual: float
    evaluations: int
    jacobians: int


def _geometric_robot(description: dict[str, Any], theta: F64) -> _core.Robot:
    """The robot of `description` with link densities, payload mass and damping `theta`."""
    robot = copy.deepcopy(description)
    n = len(robot["joints"])
    for k, joint in enumerate(robot["joints"]):
        joint["link"]["density"] = float(theta[k])
        joint["damping"] = float(theta[n + 1 + k])
    robot["payload"] = {**(robot.get("payload") or {}), "mass": float(theta[n])}
    return _core.Robot.from_json(robot)


def output_error_fit(
    description: dict[str, Any],
    q: npt.ArrayLike,
    tau: npt.ArrayLike,
    *,
    dt: float,
    substeps: int = 1,
    integrator: str = "rk4",
    window: int = 50,
    jacobian: str = "analytic",
) -> OutputErrorFit:
    """Output-error identification of a robot of known kinematics and link sections
    (`description`, the robot JSON; its link densities, payload mass and damping are the
    starting point): the values that make its *simulated* joint positions follow the measured
    ones `q` ``(T + 1, n)`` (rad or m, one row per control step of ``dt·substeps`` s) under the
    efforts `tau` ``(T, n)`` held over each step — no differentiated signal is used, so noise
    and quantisation of the positions do not bias the fit as they bias least squares on
    differentiated accelerations. Multiple shooting: the record is cut into windows of `window`
    steps, each simulated from its measured first position with its initial velocity an unknown
    too (started from central differences); Levenberg–Marquardt-type trust-region least squares
    (scipy) on the positions' misfit, with the Jacobian from :meth:`aaria.Robot.simulate_sensitivities`
    (``jacobian="analytic"``) or scipy's finite differences (``"finite-differences"``). Steps in
    which a position limit acted, at the starting values, are left out of the misfit."""
    from scipy.optimize import least_squares

    if jacobian not in ("analytic", "finite-differences"):
        raise ArgumentError(f"jacobian: expected 'analytic' or 'finite-differences', got {jacobian!r}")
    problem = _Shooting(description, np.asarray(q, np.float64), np.asarray(tau, np.float64), window, (dt, substeps, integrator))
    x0, n = problem.start(), problem.n
    # Densities above a hundredth of their start (a massless link is singular), the rest free of sign limits.
    low = np.concatenate([0.01 * x0[:n], np.zeros(n + 1), np.full(len(x0) - 2 * n - 1, -np.inf)])
    fit = least_squares(problem.misfit, x0, jac=problem.jacobian if jacobian == "analytic" else "2-point", bounds=(low, np.inf), x_scale="jac", method="trf")
    fitted = json.loads(_geometric_robot(description, fit.x[: 2 * n + 1]).to_json())
    residual = float(np.sqrt(np.mean(fit.fun[problem.used] ** 2)))
    return OutputErrorFit(fitted, residual, int(fit.nfev), int(fit.njev or 0))


class _Shooting:
    """The multiple-shooting problem of :func:`output_error_fit`: unknowns ``x`` = the link
    densities, the payload mass, the damping (``2n + 1``) and each window's initial velocity."""

    def __init__(self, description: dict[str, Any], q: F64, tau: F64, window: int, stepping: tuple[float, int, str]) -> None:
        if q.ndim != 2 or tau.shape != (len(q) - 1, q.shape[1]) or window < 1:
            raise ArgumentError(f"q (T + 1, n) and tau (T, n) with window >= 1; got {q.shape}, {tau.shape}, {window}")
        self.description, self.q, self.tau, self.window, self.stepping = description, q, tau, window, stepping
        self.n = q.shape[1]
        self.starts = list(range(0, len(tau) - window + 1, window))
        if not self.starts:
            raise ArgumentError(f"window: {window} steps is longer than the record ({len(tau)})")
        unit, payload = geometric_columns(description)
        self.dpi = np.concatenate([unit.T, payload[:, None]], axis=1)  # (p, n + 1): per density, per kg of payload
        # The equations used: those before a limit acted in their window, at the start values.
        first = self.simulate(self.start(), True)
        self.used = np.concatenate([~np.logical_or.accumulate(out["events"][1:])[:, None].repeat(self.n, 1) for out in first]).ravel()

    def start(self) -> F64:
        """The description's values and each window's velocity by central differences."""
        joints, (dt, substeps, _) = self.description["joints"], self.stepping
        last = len(self.q) - 1
        velocities = [(self.q[min(s + 1, last)] - self.q[max(s - 1, 0)]) / (dt * substeps * (min(s + 1, last) - max(s - 1, 0))) for s in self.starts]
        theta = [j["link"]["density"] for j in joints] + [self.description.get("payload", {}).get("mass", 0.0)] + [j.get("damping", 0.0) for j in joints]
        return np.concatenate([theta, np.ravel(velocities)])

    def simulate(self, x: F64, sensitivities: bool) -> list[dict[str, Any]]:
        """Each window simulated from its measured first position at the values `x`."""
        robot = _geometric_robot(self.description, x[: 2 * self.n + 1])
        run = robot.simulate_sensitivities if sensitivities else robot.simulate
        v0 = x[2 * self.n + 1 :].reshape(len(self.starts), self.n)
        dt, substeps, integrator = self.stepping
        return [
            run(self.q[s], v0[w], self.tau[s : s + self.window], self.window, dt=dt, substeps=substeps, integrator=integrator)
            for w, s in enumerate(self.starts)
        ]

    def misfit(self, x: F64) -> F64:
        """Simulated minus measured positions over the windows, 0 in the equations left out."""
        try:
            rows = [out["q"][1:] - self.q[s + 1 : s + self.window + 1] for out, s in zip(self.simulate(x, False), self.starts)]
        except (SimulationDiverged, SingularError):
            # A trial point whose robot cannot be simulated: a misfit the solver rejects, so it
            # shrinks its step (1 rad or m in every equation, far above any fitted misfit).
            return np.where(self.used, 1.0, 0.0)
        return np.where(self.used, np.concatenate(rows).ravel(), 0.0)

    def jacobian(self, x: F64) -> F64:
        """The misfit's Jacobian from the windows' sensitivities (densities and payload through
        the standard parameters they set, damping, each window's initial velocity)."""
        n, w_rows = self.n, self.window * self.n
        jac = np.zeros((len(self.starts) * w_rows, len(x)))
        for w, out in enumerate(self.simulate(x, True)):
            rows = slice(w * w_rows, (w + 1) * w_rows)
            jac[rows, : n + 1] = (out["dparameters"][1:, :n] @ self.dpi).reshape(-1, n + 1)
            jac[rows, n + 1 : 2 * n + 1] = out["ddamping"][1:, :n].reshape(-1, n)
            jac[rows, 2 * n + 1 + w * n : 2 * n + 1 + (w + 1) * n] = out["dqd0"][1:, :n].reshape(-1, n)
        return jac * self.used[:, None]
