"""The thesis experiment's pieces: the joint signals of a dataset, the least-squares baseline on
the dynamics regressor, and the error tables (the learned estimator is `aaria.learn`'s).

The beam is a rod of length L along x of the joint frame with a square section of side w, so
its first moment about the axis is h = m·L/2 and its inertia about the axis is
I = m·L²/3 + m·w²/12; least squares identifies (I, h) and these give back L and m.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

import aaria

QUANTITIES = ("tau", "q", "qd", "qdd")
TARGETS = ("length", "mass")
SECTION = 0.04  # m, the spec's beam width and height


def smoothed(x: npt.NDArray[Any], dt: float, window: int = 15, order: int = 3) -> npt.NDArray[np.float64]:
    """``(3, ...)``: value, velocity and acceleration of signals `x` (time on the last axis, `dt` s
    apart) by a Savitzky–Golay filter of `window` samples and polynomial `order`, the classical
    way to differentiate a measured angle (``scipy.signal.savgol_filter``; the edges from the
    polynomial fitted to the first and last windows)."""
    from scipy.signal import savgol_filter

    x = np.asarray(x, np.float64)
    return np.stack([savgol_filter(x, window, order, deriv=d, delta=dt, axis=-1) for d in range(3)])


def joint_signals(ds: aaria.datasets.Dataset, data: npt.NDArray[np.float32] | None, window: int | None) -> npt.NDArray[np.float64]:
    """``(episodes, copies, 4, T)``: tau, q, qd, qdd of joint 0 per copy; with `window`, q, qd
    and qdd come from the measured angle through a Savitzky–Golay filter of that many samples."""
    source = ds.data if data is None else data
    copies = ds.manifest["copies"]
    columns = [ds.channel(f"{c}.{q}0") for c in copies for q in QUANTITIES]
    x = np.asarray(source[:, :, columns], np.float64).reshape(len(source), -1, len(copies), 4).transpose(0, 2, 3, 1)
    if window:
        x[:, :, 1:] = smoothed(x[:, :, 1], 1.0 / float(ds.manifest["rate_hz"]), window).transpose(1, 2, 0, 3)
    return x


def copy_signals(ds: aaria.datasets.Dataset, record: npt.ArrayLike, copy: str, joints: int, window: int | None) -> tuple[npt.NDArray[np.float64], ...]:
    """tau, q, qd, qdd ``(T, joints)`` of `copy` in one episode's `record` (``(T, channels)``);
    with `window`, q, qd and qdd from the angle by a Savitzky–Golay filter of that many samples,
    the edges (half a window each) dropped."""
    record = np.asarray(record, np.float64)
    tau, q, qd, qdd = (record[:, [ds.channel(f"{copy}.{k}{j}") for j in range(joints)]] for k in QUANTITIES)
    if not window:
        return tau, q, qd, qdd
    q, qd, qdd = smoothed(q.T, 1.0 / float(ds.manifest["rate_hz"]), window).transpose(0, 2, 1)
    edge = slice(window // 2, len(tau) - window // 2)
    return tau[edge], q[edge], qd[edge], qdd[edge]


def targets(ds: aaria.datasets.Dataset) -> npt.NDArray[np.float64]:
    """``(episodes, 2)``: length (m) and mass (kg) of the beam."""
    return np.stack([ds.labels[t][:, 0] for t in TARGETS], axis=1)


def least_squares(
    ds: aaria.datasets.Dataset,
    data: npt.NDArray[np.float32] | None = None,
    episodes: slice = slice(None),
    window: int | None = None,
) -> npt.NDArray[np.float64]:
    """Per episode, least squares of every copy's torque on the regressor columns a swinging
    beam excites (Izz, m·cx, m·cy about the joint) plus viscous damping; returns (L, m) of the
    chosen episodes. The regressor needs only the joint's axis placement, not the beam."""
    source = ds.data if data is None else data
    robots = ds.robots()
    chosen = range(len(ds))[episodes]
    signals = joint_signals(ds, source[episodes], window)
    out = np.zeros((len(chosen), 2))
    cols = {"hx": 1, "hy": 2, "izz": 9}
    for row, i in enumerate(chosen):
        robot = aaria.Robot.from_json(robots[i])
        rows, rhs = [], []
        for tau, q, qd, qdd in signals[row][:, :, :, None]:
            y = robot.regressor(q, qd, qdd)[:, 0, :]
            rows.append(np.column_stack([y[:, cols["izz"]], y[:, cols["hx"]], y[:, cols["hy"]], qd[:, 0]]))
            rhs.append(tau[:, 0])
        theta, *_ = np.linalg.lstsq(np.concatenate(rows), np.concatenate(rhs), rcond=None)
        out[row] = beam_from_moments(theta[0], float(np.hypot(theta[1], theta[2])))
    return out


def beam_from_moments(izz: float, h: float) -> tuple[float, float]:
    """(L, m) of the rod with inertia `izz` about the axis and first moment `h` (see module doc)."""
    if not (h > 0 and izz > 0):
        return (float("nan"), float("nan"))
    r = izz / h  # = 2L/3 + w²/(6L)
    disc = max(r * r - 4 * (2 / 3) * SECTION**2 / 6, 0.0)
    length = (r + np.sqrt(disc)) / (4 / 3)
    return (float(length), float(2 * h / length))


def relative_errors(pred: npt.NDArray[np.float64], truth: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """|pred − truth| / truth per episode and target, in %; a failed estimate counts as 100 %."""
    err = np.abs(pred - truth) / truth * 100
    return np.where(np.isfinite(err), err, 100.0)


def quartile_table(err: npt.NDArray[np.float64], inertia: npt.NDArray[np.float64]) -> list[tuple[str, float, float]]:
    """Mean error of length and mass overall and by quartile of the beam's inertia about the axis
    (Q1 the lightest)."""
    edges = np.quantile(inertia, [0, 0.25, 0.5, 0.75, 1])
    which = np.clip(np.searchsorted(edges, inertia, side="right") - 1, 0, 3)
    rows = [("all", float(err[:, 0].mean()), float(err[:, 1].mean()))]
    rows += [(f"Q{k + 1}", float(err[which == k, 0].mean()), float(err[which == k, 1].mean())) for k in range(4)]
    return rows


def table_row(cells: list[str], table: list[tuple[str, float, float]], seconds: float) -> str:
    """A results-table row: the leading `cells`, length and mass error overall, on the lightest
    and on the heaviest quarter (from :func:`quartile_table`), and the time taken."""
    q = {name: (length, mass) for name, length, mass in table}
    errors = [f"{q[k][i]:.3g} %" for k in ("all", "Q1", "Q4") for i in (0, 1)]
    return "| " + " | ".join([*cells, *errors, f"{seconds:.0f} s"]) + " |"
