"""Acceptance check: a model trained on Aaria's records scores on exactly integrated trajectories
of the same robots within 2x of its score on Aaria's own test set.

Generates training and test sets of the thesis spec with Aaria (seeds apart: no beam in both) and
integrates the test beams again without Aaria: I·q̈ = τ(t) − b·q̇ − m·g·(L/2)·sin q (checked against
Robot.forward_dynamics) by 3-stage Radau IIA (order 5, L-stable, so 1 ms steps are stable and
accurate with b/I up to 1.3e4 /s), vectorised over beams, the linear part solved per beam exactly,
gravity by fixed-point iteration; shows convergence (halving the step) and checks two beams
against scipy's Radau (tests/physics/test_trajectory_oracle.py). Then trains the CNN of experiment.py on
Aaria's records and scores it (and least squares) on Aaria's test records and the exact ones.

Run: OMP_NUM_THREADS=1 python examples/thesis_swing/exact_transfer.py [--train 10000] [--test 1000] [--docs]
Exits 1 when a check fails (closed form, convergence, scipy cross-check, or the 2x bound).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
import torch

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parents[1] / "tests" / "physics")]
import experiment as ex  # noqa: E402
from test_trajectory_oracle import radau, thesis_torque  # noqa: E402

import aaria  # noqa: E402
import aaria.learn  # noqa: E402

Array = npt.NDArray[np.float64]
KINDS = ("tau", "q", "qd", "qdd")
BOUND = 2.0  # the acceptance bound on MRE(exact records) / MRE(Aaria's records)
CONVERGED = 1e-5  # halving the step must change every channel by less than this of its range
_S6 = np.sqrt(6.0)
RADAU_A = np.array(
    [  # Radau IIA, 3 stages: c = row sums, b = last row (stiffly accurate)
        [(88 - 7 * _S6) / 360, (296 - 169 * _S6) / 1800, (-2 + 3 * _S6) / 225],
        [(296 + 169 * _S6) / 1800, (88 + 7 * _S6) / 360, (-2 - 3 * _S6) / 225],
        [(16 - _S6) / 36, (16 + _S6) / 36, 1 / 9],
    ]
)
RADAU_C = RADAU_A.sum(axis=1)
ITERATIONS = 2  # fixed-point sweeps of the gravity term a step (each shrinks the error ~1e-5×)


@dataclass
class Beams:
    """The physical beams, from their robot descriptions: inertia about the axis (kg·m²), gravity
    torque amplitude m·g·L/2 (N·m) and damping (N·m·s/rad), one entry per episode."""

    inertia: Array
    gravity: Array
    damping: Array

    @classmethod
    def from_robots(cls, robots: Sequence[str]) -> Beams:
        """From each episode's robot JSON: a rod of the link's section and the tool's length."""
        rows = []
        for text in robots:
            desc = json.loads(text)
            joint, length, link = desc["joints"][0], desc["tool"]["a"], desc["joints"][0]["link"]
            mass = link["density"] * length * link["width"] * link["height"]
            inertia = mass * length**2 / 3 + mass * link["width"] ** 2 / 12  # rod + section about the axis
            rows.append((inertia, mass * np.linalg.norm(desc["gravity"]) * length / 2, joint["damping"]))
        return cls(*np.array(rows).T)

    def acceleration(self, tau: npt.ArrayLike, q: Array, qd: Array) -> Array:
        """q̈ of beams along the first axis of `q`, `qd` (τ broadcast over the trailing axes)."""
        shape = (-1,) + (1,) * (q.ndim - 1)
        i, g, b = (x.reshape(shape) for x in (self.inertia, self.gravity, self.damping))
        return (np.asarray(tau) - b * qd - g * np.sin(q)) / i


def check_closed_form(beams: Beams, robots: Sequence[str], seed: int = 0) -> float:
    """Largest |closed form − Robot.forward_dynamics| / max |q̈| over random states of the
    lightest, the heaviest and the first beam."""
    rng = np.random.default_rng(seed)
    worst = 0.0
    for e in {int(beams.inertia.argmin()), int(beams.inertia.argmax()), 0}:
        robot = aaria.Robot.from_json(robots[e])
        q, qd, tau = rng.uniform(-4, 4, (32, 1)), rng.uniform(-5, 5, (32, 1)), rng.uniform(-50, 50, (32, 1))
        want = robot.forward_dynamics(q, qd, tau)[:, 0]
        sub = Beams(beams.inertia[[e]], beams.gravity[[e]], beams.damping[[e]])
        got = sub.acceleration(tau[:, 0], q.T, qd.T)[0]
        worst = max(worst, float(np.abs(got - want).max() / np.abs(want).max()))
    return worst


def radau_iia(beams: Beams, torques: list[Callable[[float], float]], samples: int, dt: float, substeps: int) -> tuple[Array, Array]:
    """q and q̇ ``(beams, samples, copies)`` from rest at t = 0, dt, …, by Radau IIA at
    `substeps` steps per sample. Per step the stage velocities solve (1 + h·λ·A)·V = v + h·A·F
    (λ = b/I, F the torque and gravity accelerations at the stages) and Q = q + h·A·V."""
    h = dt / substeps
    n, copies = len(beams.inertia), len(torques)
    solve = np.ascontiguousarray(np.linalg.inv(np.eye(3) + h * (beams.damping / beams.inertia)[:, None, None] * RADAU_A).transpose(1, 2, 0))
    inv_i, g_i = 1 / beams.inertia[:, None], (beams.gravity / beams.inertia)[:, None]
    q, v = np.zeros((n, copies)), np.zeros((n, copies))
    out_q, out_v = np.zeros((n, samples, copies)), np.zeros((n, samples, copies))
    for step in range((samples - 1) * substeps):
        t = step * h
        tau = np.array([[f(t + c * h) for f in torques] for c in RADAU_C])[:, None, :]  # (stages, 1, copies)
        stage_q = q + h * RADAU_C[:, None, None] * v  # (stages, beams, copies), predicted
        for _ in range(ITERATIONS):
            force = inv_i * tau - g_i * np.sin(stage_q)
            stage_v = np.einsum("ijn,jnc->inc", solve, v + h * np.tensordot(RADAU_A, force, 1))
            stage_q = q + h * np.tensordot(RADAU_A, stage_v, 1)
        q, v = stage_q[2], stage_v[2]
        if (step + 1) % substeps == 0:
            out_q[:, (step + 1) // substeps], out_v[:, (step + 1) // substeps] = q, v
    return out_q, out_v


def exact_records(ds: aaria.datasets.Dataset, beams: Beams, substeps: int) -> npt.NDArray[np.float64]:
    """``(episodes, T, channels)`` in the dataset's layout: τ, q, q̇ at the sample times and q̈
    of the recorded state under the torque of that instant."""
    copies, times = ds.manifest["copies"], ds.times
    torques = [thesis_torque(c) for c in copies]
    q, qd = radau_iia(beams, torques, len(times), float(times[1] - times[0]), substeps)
    tau = np.array([[f(t) for f in torques] for t in times])  # (T, copies)
    signals = {"tau": np.broadcast_to(tau, q.shape), "q": q, "qd": qd, "qdd": beams.acceleration(tau, q, qd)}
    out = np.zeros((len(beams.inertia), len(times), len(ds.channels)))
    for k, copy in enumerate(copies):
        for kind in KINDS:
            out[:, :, ds.channel(f"{copy}.{kind}0")] = signals[kind][:, :, k]
    return out


def worst_by_kind(got: npt.NDArray[np.floating], ref: npt.NDArray[np.floating], channels: list[str]) -> dict[str, tuple[float, str, int]]:
    """Per channel kind: the worst max |got − ref| over an episode as a fraction of that episode's
    range of `ref`, with the channel and the episode where it occurs."""
    err = np.abs(np.asarray(got, np.float64) - ref).max(axis=1) / np.maximum(np.ptp(ref, axis=1), 1e-12)
    out = {}
    for kind in KINDS:
        cols = [c for c, name in enumerate(channels) if name.endswith(f".{kind}0")]
        e, c = np.unravel_index(np.argmax(err[:, cols]), (len(err), len(cols)))
        out[kind] = (float(err[e, cols[c]]), channels[cols[c]], int(e))
    return out


def scipy_cross_check(ds: aaria.datasets.Dataset, records: npt.NDArray[np.float64], episodes: list[int]) -> float:
    """Worst error of the records' q, q̇, q̈ against scipy's Radau (rtol 1e-10), of the range."""
    worst, robots = 0.0, ds.robots()
    for e in episodes:
        robot = aaria.Robot.from_json(robots[e])
        for copy in ds.manifest["copies"]:
            f = thesis_torque(copy)
            ref = radau(robot, lambda t, f=f: np.array([f(t)]), ds.times, np.zeros(1), np.zeros(1))
            for kind in ("q", "qd", "qdd"):
                got, want = records[e, :, ds.channel(f"{copy}.{kind}0")], ref[kind][:, 0]
                worst = max(worst, float(np.abs(got - want).max() / np.ptp(want)))
    return worst


def report(title: str, errors: dict[str, tuple[float, str, int]], inertia: Array) -> None:
    """Prints the worst error of each channel kind, where it occurs and the beam's inertia."""
    cells = [f"{k} {v:.2e} ({name}, I = {inertia[e]:.4f} kg·m²)" for k, (v, name, e) in errors.items()]
    print(f"{title}: " + "; ".join(cells))


def dataset(out: Path, role: str, episodes: int, seed: int, threads: int) -> aaria.datasets.Dataset:
    """Generates (or reopens) a thesis-swing dataset under `out`."""
    path = out / f"{role}-{episodes}-seed{seed}"
    return aaria.datasets.load(aaria.datasets.generate("thesis-swing", episodes, path, seed=seed, progress=False, threads=threads))


def exact_test_records(test: aaria.datasets.Dataset, substeps: int, failures: list[str]) -> npt.NDArray[np.float64]:
    """The exact records of the test beams, with the checks on them printed (failures noted)."""
    beams = Beams.from_robots(test.robots())
    closed = check_closed_form(beams, test.robots())
    print(
        f"closed-form beam equation against Robot.forward_dynamics: {closed:.1e} of max |q̈|"
        f" (I {beams.inertia.min():.4f}–{beams.inertia.max():.3f} kg·m², b/I up to {(beams.damping / beams.inertia).max():.0f} /s)"
    )
    failures += ["closed form"] if closed > 1e-9 else []
    exact = exact_records(test, beams, substeps)
    change = worst_by_kind(exact_records(test, beams, substeps // 2), exact, test.channels)
    h = 1e3 * float(test.times[1] - test.times[0]) / substeps
    report(f"convergence, h = {h:g} ms against {2 * h:g} ms (of each channel's range)", change, beams.inertia)
    failures += ["convergence"] if max(v for v, *_ in change.values()) > CONVERGED else []
    scipy_err = scipy_cross_check(test, exact, [int(beams.inertia.argmin()), int(beams.inertia.argmax())])
    print(f"scipy Radau (rtol 1e-10) on the lightest and heaviest test beams: worst {scipy_err:.1e} of the range")
    failures += ["scipy cross-check"] if scipy_err > CONVERGED else []
    return exact


def learn(train: aaria.datasets.Dataset, test: aaria.datasets.Dataset, exact: npt.NDArray[np.float32], epochs: int) -> dict[str, Array]:
    """Least squares on the test records, the CNN trained on Aaria's training records: length and
    mass MRE (%) on Aaria's test records and on the exact ones."""
    truth = ex.targets(test)
    t = time.perf_counter()
    ls = {name: ex.relative_errors(ex.least_squares(test, data), truth).mean(0) for name, data in (("aaria", None), ("exact", exact))}
    print(
        f"least squares MRE length / mass: Aaria {ls['aaria'][0]:.2e} / {ls['aaria'][1]:.2e} %,"
        f" exact {ls['exact'][0]:.2e} / {ls['exact'][1]:.2e} % ({time.perf_counter() - t:.0f} s)"
    )
    t = time.perf_counter()
    est = aaria.learn.fit(train, list(ex.TARGETS), epochs=epochs, budget=None, progress=False)
    pred = {name: est.predict(test, data=data) for name, data in (("aaria", None), ("exact", exact))}
    errors = {name: ex.relative_errors(p, truth) for name, p in pred.items()}
    cnn = {name: err.mean(0) for name, err in errors.items()}
    print(
        f"CNN ({len(train)} episodes, {epochs} epochs, {time.perf_counter() - t:.0f} s) MRE length / mass:"
        f" Aaria's test set {cnn['aaria'][0]:.3f} / {cnn['aaria'][1]:.3f} %,"
        f" exact records {cnn['exact'][0]:.3f} / {cnn['exact'][1]:.3f} %"
    )
    for name, err in errors.items():
        table = ex.quartile_table(err, test.labels["axis_inertia"][:, 0])
        print(f"  on {name} records by inertia quartile (Q1 lightest), length / mass: " + ", ".join(f"{q} {a:.3f} / {b:.3f} %" for q, a, b in table))
    shift = (np.abs(pred["exact"] - pred["aaria"]) / truth).max(axis=0) * 100
    print(f"  largest change of one beam's estimate between the two: length {shift[0]:.2e} %, mass {shift[1]:.2e} % of the truth")
    return cnn


def docs_table(args: argparse.Namespace, gap: dict[str, tuple[float, str, int]], cnn: dict[str, Array], wall: float) -> str:
    """Header and row of a results table for docs/datasets.md."""
    ratio = cnn["exact"] / cnn["aaria"]
    cells = [
        f"`python examples/thesis_swing/exact_transfer.py --train {args.train} --test {args.test} --epochs {args.epochs}`",
        f"{args.train} (seed {args.seed}) / {args.test} (seed {args.test_seed})",
        ", ".join(f"{gap[k][0]:.1e}" for k in ("q", "qd", "qdd")),
        *(f"{cnn[s][0]:.3f} %, {cnn[s][1]:.3f} %" for s in ("aaria", "exact")),
        f"{ratio[0]:.2f}, {ratio[1]:.2f}",
        f"{wall:.0f} s",
    ]
    header = (
        "| command | train / test episodes | Aaria − exact, worst of range (q, q̇, q̈) | CNN MRE on Aaria's test set (L, m) "
        "| CNN MRE on exact records (L, m) | ratio (L, m; bound 2) | wall time |"
    )
    return "\n".join([header, "|---|---|---|---|---|---|---|", "| " + " | ".join(cells) + " |"])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--train", type=int, default=10_000)
    parser.add_argument("--test", type=int, default=1000)
    parser.add_argument("--epochs", type=int, default=40)
    parser.add_argument("--seed", type=int, default=0, help="training set seed (episode i is robot seed + i)")
    parser.add_argument("--test-seed", type=int, default=1_000_000)
    parser.add_argument("--substeps", type=int, default=10, help="Radau IIA steps per sample (checked against half)")
    parser.add_argument("--threads", type=int, default=1, help="generation threads")
    parser.add_argument("--out", type=Path, default=Path(tempfile.gettempdir()) / "aaria-exact-transfer")
    parser.add_argument("--docs", action="store_true", help="print a results-table row for docs/datasets.md")
    args = parser.parse_args()
    if args.test_seed < args.seed + args.train and args.seed < args.test_seed + args.test:
        parser.error("the training and test seeds overlap: the test beams would be training beams")
    if args.substeps % 2:
        parser.error("--substeps must be even (the convergence check halves it)")
    torch.set_num_threads(1)
    start = time.perf_counter()
    train = dataset(args.out, "train", args.train, args.seed, args.threads)
    test = dataset(args.out, "test", args.test, args.test_seed, args.threads)
    print(f"datasets: {args.train} train (seed {args.seed}), {args.test} test (seed {args.test_seed}) in {time.perf_counter() - start:.0f} s")
    failures: list[str] = []
    t = time.perf_counter()
    exact = exact_test_records(test, args.substeps, failures)
    print(f"exact records of {args.test} beams and their checks in {time.perf_counter() - t:.0f} s")
    gap = worst_by_kind(test.data, exact, test.channels)
    report("Aaria's test records against the exact ones (worst of range)", gap, Beams.from_robots(test.robots()).inertia)
    cnn = learn(train, test, exact.astype(np.float32), args.epochs)
    ratio = cnn["exact"] / cnn["aaria"]
    print(f"ratio exact / Aaria: length {ratio[0]:.3f}, mass {ratio[1]:.3f} ({'within' if ratio.max() <= BOUND else 'OVER'} the {BOUND:g}x bound)")
    failures += ["2x bound"] if ratio.max() > BOUND else []
    wall = time.perf_counter() - start
    print(f"wall time {wall:.0f} s; " + (f"FAILED: {', '.join(failures)}" if failures else "all checks passed"))
    if args.docs:
        print(docs_table(args, gap, cnn, wall))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
