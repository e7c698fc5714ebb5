"""Kinematic calibration: the modified Denavit–Hartenberg table of a serial robot from its joint
positions and the measured position of its tool, by nonlinear least squares with restarts.

The tool's origin in the world frame is ``p(q) = (Π_i RotX(α_i) TransX(a_i) RotZ(θ_i) TransZ(d_i))
· RotX(α_t) TransX(a_t) RotZ(θ_t) TransZ(d_t) · 0`` with ``q_i`` added to ``θ_i`` (revolute) or
``d_i`` (prismatic): :func:`tool_positions`. :func:`calibrate` finds the parameters named free that
best explain measured ``(q, p)`` pairs (m), from random starts inside given bounds; twists that the
robot's family draws from a few values (``alpha_choices``) are snapped to the nearest and the rest
refitted. Parameters the tool position cannot tell apart (two offsets along parallel axes, say)
come back as one of the equivalent solutions. Needs scipy (the ``identify`` extra).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from aaria.errors import ArgumentError

F64 = npt.NDArray[np.float64]
JOINT_PARAMETERS = ("alpha", "a", "theta", "d")
DEFAULT_BOUNDS = {"alpha": (-np.pi, np.pi), "a": (-1.0, 1.0), "theta": (-np.pi, np.pi), "d": (-1.0, 1.0)}


def _mdh(alpha: F64, a: F64, theta: F64, d: F64) -> F64:
    """Homogeneous transforms ``(T, 4, 4)`` of MDH rows; every argument broadcasts to ``(T,)``."""
    alpha, a, theta, d = np.broadcast_arrays(alpha, a, theta, d)
    ca, sa, ct, st = np.cos(alpha), np.sin(alpha), np.cos(theta), np.sin(theta)
    m = np.zeros(alpha.shape + (4, 4))
    m[..., 0, :] = np.stack([ct, -st, np.zeros_like(ct), a], -1)
    m[..., 1, :] = np.stack([st * ca, ct * ca, -sa, -sa * d], -1)
    m[..., 2, :] = np.stack([st * sa, ct * sa, ca, ca * d], -1)
    m[..., 3, 3] = 1.0
    return m


def _rows(description: dict[str, Any]) -> tuple[list[dict[str, Any]], dict[str, float]]:
    joints = description.get("joints")
    if not isinstance(joints, list) or not joints:
        raise ArgumentError("description.joints: must be a non-empty list of joint rows")
    for i, j in enumerate(joints):
        if j.get("type", "revolute") not in ("revolute", "prismatic"):
            raise ArgumentError(f"description.joints[{i}].type: calibration handles revolute and prismatic joints, got {j.get('type')!r}")
    tool = {k: float((description.get("tool") or {}).get(k, 0.0)) for k in JOINT_PARAMETERS}
    return joints, tool


def tool_positions(description: dict[str, Any], q: npt.ArrayLike) -> F64:
    """The tool's origin in the world frame, m, ``(T, 3)``, of the robot JSON `description`
    (serial, revolute and prismatic joints; numeric MDH values) at joint positions `q` ``(T, dof)``
    (rad or m)."""
    joints, tool = _rows(description)
    q = np.atleast_2d(np.asarray(q, np.float64))
    if q.shape[1] != len(joints):
        raise ArgumentError(f"q: must have {len(joints)} columns (one per joint), got shape {q.shape}")
    pose = np.broadcast_to(np.eye(4), (len(q), 4, 4))
    for k, j in enumerate(joints):
        row = {p: float(j.get(p, 0.0)) for p in JOINT_PARAMETERS}
        moved = "d" if j.get("type", "revolute") == "prismatic" else "theta"
        row[moved] = row[moved] + q[:, k]
        pose = pose @ _mdh(row["alpha"], row["a"], row["theta"], row["d"])
    return (pose @ _mdh(tool["alpha"], tool["a"], tool["theta"], tool["d"]))[:, :3, 3]


@dataclass(frozen=True)
class Calibration:
    """The result of :func:`calibrate`: `description` (the input with the fitted values), the
    root mean square of the position residual (m) and the restarts run."""

    description: dict[str, Any]
    rms: float
    restarts: int


class _Layout:
    """Where each free parameter lives: ``(joint index or None for the tool, name)``."""

    def __init__(self, free: list[tuple[str, ...]], tool_free: tuple[str, ...], bounds: dict[str, tuple[float, float]]):
        for name in (*[p for row in free for p in row], *tool_free):
            if name not in JOINT_PARAMETERS:
                raise ArgumentError(f"free: {name!r} is not an MDH parameter (one of {', '.join(JOINT_PARAMETERS)})")
        self.slots: list[tuple[int | None, str]] = [(k, p) for k, row in enumerate(free) for p in row] + [(None, p) for p in tool_free]
        merged = {**DEFAULT_BOUNDS, **bounds}
        self.low = np.array([merged[p][0] for _, p in self.slots])
        self.high = np.array([merged[p][1] for _, p in self.slots])
        if not np.all(self.low < self.high):
            raise ArgumentError("bounds: every (low, high) must have low < high")

    def apply(self, description: dict[str, Any], x: F64) -> dict[str, Any]:
        out = copy.deepcopy(description)
        out.setdefault("tool", {})
        for (k, p), v in zip(self.slots, x):
            (out["joints"][k] if k is not None else out["tool"])[p] = float(v)
        return out


def calibrate(
    description: dict[str, Any],
    q: npt.ArrayLike,
    tool: npt.ArrayLike,
    *,
    free: tuple[str, ...] | list[tuple[str, ...]] = ("alpha", "a", "d"),
    tool_free: tuple[str, ...] = ("a",),
    bounds: dict[str, tuple[float, float]] | None = None,
    alpha_choices: tuple[float, ...] | None = (0.0, np.pi / 2, -np.pi / 2),
    restarts: int = 12,
    tolerance: float = 1e-5,
    seed: int = 0,
) -> Calibration:
    """Fits the MDH parameters named in `free` (one tuple for every joint, or a list of tuples,
    one per joint) and `tool_free` (of the tool row) of `description` (the robot JSON; its joint
    types and the other parameters are kept) to the measured tool positions `tool` ``(T, 3)``
    (m, world frame) at joint positions `q` ``(T, dof)`` (rad or m).

    Starts are drawn uniformly inside `bounds` (per parameter name, m or rad; defaults ±1 m and
    ±π), twists from `alpha_choices` when given (``None``: continuous twists, not snapped). Up to
    `restarts` starts are tried, stopping at the first whose RMS residual is below `tolerance`
    (m); the best is returned."""
    from scipy.optimize import least_squares

    joints, _ = _rows(description)
    q = np.asarray(q, np.float64)
    target = np.asarray(tool, np.float64)
    if target.shape != (len(q), 3) or not (np.all(np.isfinite(q)) and np.all(np.isfinite(target))):
        raise ArgumentError(f"tool: must be finite, (T, 3) beside q {q.shape}; got shape {target.shape}")
    if not isinstance(restarts, int) or restarts < 1:
        raise ArgumentError(f"restarts: must be an integer >= 1, got {restarts!r}")
    per_joint = list(free) if isinstance(free, list) else [tuple(free)] * len(joints)
    if len(per_joint) != len(joints):
        raise ArgumentError(f"free: a list needs one tuple per joint ({len(joints)}), got {len(per_joint)}")
    layout = _Layout([tuple(row) for row in per_joint], tuple(tool_free), bounds or {})
    rng = np.random.default_rng(seed)

    def residual(x: F64, fixed: dict[str, Any]) -> F64:
        return (tool_positions(layout.apply(fixed, x), q) - target).ravel()

    twists = np.array([p == "alpha" for _, p in layout.slots])
    best: tuple[float, F64] | None = None
    for attempt in range(restarts):  # noqa: B007  (the count is returned)
        x0 = rng.uniform(layout.low, layout.high)
        if alpha_choices is not None and twists.any():
            x0[twists] = rng.choice(np.asarray(alpha_choices, np.float64), twists.sum())
        x = least_squares(residual, x0, bounds=(layout.low, layout.high), args=(description,), x_scale="jac").x
        if alpha_choices is not None and twists.any():
            x = _snapped_refit(x, twists, np.asarray(alpha_choices, np.float64), layout, residual, description, least_squares)
        rms = float(np.sqrt(np.mean(residual(x, description) ** 2)))
        if best is None or rms < best[0]:
            best = (rms, x)
        if best[0] < tolerance:
            break
    assert best is not None
    return Calibration(layout.apply(description, best[1]), best[0], attempt + 1)


def _snapped_refit(x: F64, twists: npt.NDArray[np.bool_], choices: F64, layout: _Layout, residual: Any, description: dict[str, Any], least_squares: Any) -> F64:
    """`x` with its twists at the nearest of `choices` (on the circle) and the other parameters
    refitted with the twists held."""
    gap = np.angle(np.exp(1j * (x[twists, None] - choices[None, :])))
    x = x.copy()
    x[twists] = choices[np.abs(gap).argmin(axis=1)]
    rest = ~twists
    if not rest.any():
        return x

    def with_rest(y: F64) -> F64:
        full = x.copy()
        full[rest] = y
        return full

    low, high = layout.low[rest], layout.high[rest]
    fit = least_squares(lambda y: residual(with_rest(y), description), np.clip(x[rest], low, high), bounds=(low, high), x_scale="jac")
    return with_rest(fit.x)


@dataclass(frozen=True)
class GeometricFit:
    """The result of :func:`geometric_fit`: `description` (the robot JSON with the fitted MDH
    values, link densities (kg/m³), joint damping and payload mass (kg)), the RMS tool-position
    residual (m) and the RMS torque residual relative to the RMS torque."""

    description: dict[str, Any]
    position_rms: float
    torque_rms: float


def geometric_fit(
    description: dict[str, Any],
    q: npt.ArrayLike,
    qd: npt.ArrayLike,
    qdd: npt.ArrayLike,
    tau: npt.ArrayLike,
    tool: npt.ArrayLike,
    *,
    rows: npt.ArrayLike | None = None,
    position_scale: float = 1e-4,
    samples: int = 150,
    refinements: int = 4,
    tolerance: float = 1e-4,
    **calibration: Any,
) -> GeometricFit:
    """Kinematics and dynamics of a robot whose links are given by geometry (link sections
    known, densities not), from one record: :func:`calibrate` on the tool positions, then the MDH
    values refined so that they also explain the torques, the densities, payload mass and
    damping solved in closed form at each trial geometry (variable projection on
    :func:`aaria.identify.geometric_least_squares`). This settles what the tool position alone
    cannot (where along parallel axes the offsets lie), because the links' masses follow their
    lengths. Position residuals count in units of `position_scale` (m), torque residuals relative
    to the RMS torque; `samples` evenly spaced samples are used in the calibration and the
    refinement, every sample in the final solve; `rows` (boolean ``(T, dof)``) are the torque
    equations to use (:func:`aaria.identify.geometric_least_squares`; the torque residual is the
    RMS over them). The parameters the tool position leaves free are settled from up to `refinements` calibrations (seeds ``seed``, ``seed + 1``, ...: other
    points of the set the positions allow), stopping at the first whose relative torque residual
    is below `tolerance`; the best fit is returned. `calibration` passes on to :func:`calibrate`
    (``free``, ``tool_free``, ``bounds``, ``seed``, ...)."""
    joints, _ = _rows(description)
    free = calibration.pop("free", ("alpha", "a", "d"))
    tool_free = calibration.pop("tool_free", ("a",))
    seed = calibration.pop("seed", 0)
    per_joint = list(free) if isinstance(free, list) else [tuple(free)] * len(joints)
    shape = [tuple(p for p in row if p != "alpha") for row in per_joint]  # the twists stay as calibrated
    layout = _Layout(shape, tuple(p for p in tool_free if p != "alpha"), calibration.get("bounds") or {})
    problem = _GeometricProblem(layout, (q, qd, qdd, tau, tool), rows, samples, position_scale)
    best: GeometricFit | None = None
    for attempt in range(refinements):
        at = problem.pick
        start = calibrate(description, problem.q[at], problem.target[at], free=free, tool_free=tool_free, seed=seed + attempt, **calibration)
        candidate = problem.refine(start.description)
        if best is None or problem.cost(candidate) < problem.cost(best):
            best = candidate
        if best.torque_rms < tolerance:
            break
    assert best is not None
    return best


class _GeometricProblem:
    """One record and the free geometry of :func:`geometric_fit`: the residuals at a trial
    geometry (the inertial unknowns solved in closed form) and the refinement from a start."""

    def __init__(self, layout: _Layout, record: tuple[npt.ArrayLike, ...], rows: npt.ArrayLike | None, samples: int, position_scale: float):
        self.layout = layout
        self.q, self.qd, self.qdd, self.tau, self.target = (np.asarray(v, np.float64) for v in record)
        from aaria.identify import equations

        self.used = equations(rows, self.tau.shape)
        self.pick = np.linspace(0, len(self.q) - 1, min(samples, len(self.q))).round().astype(int)
        self.scale = float(np.sqrt(np.mean(self.tau[self.used] ** 2))) if self.used.any() else 1.0
        self.position_scale = position_scale

    def solve(self, start: dict[str, Any], x: F64, at: npt.NDArray[np.intp]) -> tuple[dict[str, Any], F64, F64]:
        """The robot at geometry `x` with its best inertial values, and the position (m) and
        relative torque residuals at samples `at`."""
        from aaria.identify import geometric_least_squares

        trial = self.layout.apply(start, x)
        fit = geometric_least_squares(trial, self.q[at], self.qd[at], self.qdd[at], self.tau[at], self.used[at])
        return _with_fit(trial, fit), tool_positions(trial, self.q[at]) - self.target[at], fit["residual"] / self.scale

    def refine(self, start: dict[str, Any]) -> GeometricFit:
        """The geometry from `start` (a calibrated robot) that explains positions and torques."""
        from scipy.optimize import least_squares

        low, high = self.layout.low, self.layout.high
        x0 = np.array([(start["joints"][k] if k is not None else start["tool"])[p] for k, p in self.layout.slots])

        def residual(x: F64) -> F64:
            _, position, torque = self.solve(start, x, self.pick)
            return np.concatenate([position.ravel() / self.position_scale, torque.ravel()])

        x = least_squares(residual, np.clip(x0, low, high), bounds=(low, high), x_scale="jac").x
        fitted, position, torque = self.solve(start, x, np.arange(len(self.q)))
        torque_rms = float(np.sqrt(np.sum(torque**2) / max(int(self.used.sum()), 1)))
        return GeometricFit(fitted, float(np.sqrt(np.mean(position**2))), torque_rms)

    def cost(self, fit: GeometricFit) -> float:
        return (fit.position_rms / self.position_scale) ** 2 + fit.torque_rms**2


def _with_fit(description: dict[str, Any], fit: dict[str, Any]) -> dict[str, Any]:
    """`description` with the densities, damping and payload mass of a geometric least-squares fit,
    each at least 0 (a valid robot)."""
    out = copy.deepcopy(description)
    for joint, density, damping in zip(out["joints"], fit["density"], fit["damping"]):
        joint["link"]["density"] = max(float(density), 0.0)
        joint["damping"] = max(float(damping), 0.0)
    out["payload"] = {**(out.get("payload") or {}), "mass": max(float(fit["payload_mass"]), 0.0)}
    return out
