"""Output-error identification with the step's analytic sensitivities, beside the same fit on
finite differences and least squares on differentiated signals, on random `aaria-v0` robots.

Each robot (kinematics and link sections known: the link densities, payload mass and joint
damping unknown, started at the middle of the spec's ranges) is driven for `--steps` control
steps of 10 ms by random efforts (uniform in ±3, a new one every 100 ms); its joint positions are read by 16-bit
encoders (2π/65 536 rad, 1/65 536 of the prismatic range) and, with `--torque-noise σ`, the
efforts by a torque sensor with white noise σ (the fits see the measured efforts; the robot
moved under the true ones). Methods, on the same record:

- least squares on the regressor (`aaria.identify.geometric_least_squares`) with velocities and
  accelerations by Savitzky–Golay differentiation of the positions (scipy, 7 samples, cubic)
  where the filter's window lies inside one hold of the efforts;
- output error (`aaria.identify.output_error_fit`, windows of `--window` steps) with the
  Jacobian from `Robot.simulate_sensitivities`, and with scipy's finite differences.

Prints one markdown row per method: mean relative error of the densities, payload error (kg),
mean damping error (N·m·s/rad or N·s/m), solver evaluations, wall time.

Run: python examples/output_error_id.py [--robots 3] [--steps 400] [--window 20] [--torque-noise 0.5]
"""

from __future__ import annotations

import argparse
import copy
import json
import time

import numpy as np

import aaria
import aaria.identify

DT, SUBSTEPS, HOLD = 1e-3, 10, 10


def record(seed: int, steps: int, torque_noise: float = 0.0) -> tuple[dict, np.ndarray, np.ndarray]:
    """A random aaria-v0 robot, its encoder positions ``(steps + 1, n)`` and the held efforts
    ``(steps, n)`` as a torque sensor with white noise of `torque_noise` (N·m or N) reads them."""
    robot = aaria.Robot.sample("aaria-v0", seed=seed)
    truth = json.loads(robot.to_json())
    # A new random effort every HOLD steps (100 ms): an excitation a differentiating filter can follow.
    tau = np.repeat(np.random.default_rng(seed).uniform(-3.0, 3.0, (-(-steps // HOLD), robot.dof)), HOLD, axis=0)[:steps]
    q = robot.simulate(np.zeros(robot.dof), np.zeros(robot.dof), tau, steps, dt=DT, substeps=SUBSTEPS)["q"]
    span = np.array([2 * np.pi if j["type"] == "revolute" else 0.6 for j in truth["joints"]])
    resolution = span / 65_536
    measured = tau + np.random.default_rng(10_000 + seed).normal(0.0, torque_noise, tau.shape)
    return truth, np.round(q / resolution) * resolution, measured


def start_of(truth: dict) -> dict:
    """The starting guess: the kinematics and sections of `truth`, the middle of the spec's ranges."""
    start = copy.deepcopy(truth)
    for joint in start["joints"]:
        joint["link"]["density"] = 4500.0
        joint["damping"] = 0.5 if joint["type"] == "revolute" else 5.0
    start["payload"]["mass"] = 1.0
    return start


def errors(fitted: dict, truth: dict) -> list[float]:
    density = np.array([j["link"]["density"] for j in fitted["joints"]])
    true_density = np.array([j["link"]["density"] for j in truth["joints"]])
    damping = np.array([j.get("damping", 0.0) for j in fitted["joints"]]) - [j.get("damping", 0.0) for j in truth["joints"]]
    return [float(np.mean(np.abs(density / true_density - 1))), abs(fitted["payload"]["mass"] - truth["payload"]["mass"]), float(np.mean(np.abs(damping)))]


def least_squares(start: dict, q: np.ndarray, tau: np.ndarray) -> dict:
    """Least squares on the regressor with Savitzky–Golay velocities and accelerations (7 samples,
    cubic), on the samples whose filter window lies inside one hold of the efforts (the
    acceleration jumps where the effort does, and a filter across a jump smears it)."""
    from scipy.signal import savgol_filter

    h, half = DT * SUBSTEPS, 3
    qd = savgol_filter(q, 2 * half + 1, 3, deriv=1, delta=h, axis=0)
    qdd = savgol_filter(q, 2 * half + 1, 3, deriv=2, delta=h, axis=0)
    k = np.arange(len(q) - 1)
    inside = (k % HOLD >= half) & (k % HOLD <= HOLD - half)  # q[k - half .. k + half] within one hold
    rows = aaria.identify.away_from_limits(aaria.Robot.from_json(start), q[:-1], window=2 * half + 1) & inside[:, None]
    fit = aaria.identify.geometric_least_squares(start, q[:-1], qd[:-1], qdd[:-1], tau, rows=rows)
    out = copy.deepcopy(start)
    for k, joint in enumerate(out["joints"]):
        joint["link"]["density"] = float(fit["density"][k])
        joint["damping"] = float(fit["damping"][k])
    out["payload"]["mass"] = fit["payload_mass"]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robots", type=int, default=3, help="robots (aaria-v0 seeds 0, 1, ...)")
    parser.add_argument("--steps", type=int, default=400, help="control steps of 10 ms per record")
    parser.add_argument("--window", type=int, default=20, help="steps per output-error window")
    parser.add_argument("--torque-noise", type=float, default=0.0, help="white noise of the measured efforts, N·m or N (1σ)")
    args = parser.parse_args()
    print("| robot | method | density error | payload error (kg) | damping error | evaluations (misfit / Jacobian) | time |")
    print("|---|---|---|---|---|---|---|")
    for seed in range(args.robots):
        truth, q, tau = record(seed, args.steps, args.torque_noise)
        start = start_of(truth)
        name = f"seed {seed} ({aaria.Robot.from_json(truth)!r})"
        t = time.perf_counter()
        e = errors(least_squares(start, q, tau), truth)
        cells = [f"{e[0]:.2%}", f"{e[1]:.3f}", f"{e[2]:.3f}", "1 / –", f"{time.perf_counter() - t:.2f} s"]
        print(f"| {name} | least squares, Savitzky–Golay | " + " | ".join(cells) + " |", flush=True)
        for jacobian in ("analytic", "finite-differences"):
            t = time.perf_counter()
            fit = aaria.identify.output_error_fit(start, q, tau, dt=DT, substeps=SUBSTEPS, window=args.window, jacobian=jacobian)
            e = errors(fit.description, truth)
            cells = [f"{e[0]:.2%}", f"{e[1]:.3f}", f"{e[2]:.3f}", f"{fit.evaluations} / {fit.jacobians or '–'}", f"{time.perf_counter() - t:.2f} s"]
            print(f"| {name} | output error, {jacobian} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
