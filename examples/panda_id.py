"""Identification of a Franka Emika Panda under realistic sensing: least squares on the base
parameters of its regressor, and the learned estimator of the identification benchmark.

The robots are the Panda preset (Franka's MDH table, the dynamic parameters identified by Gaz et
al., RA-L 2019) randomised as a sim-to-real study would: every link's mass ±10 % (its inertia
with it), inertia a further ±10 %, COM ±1 cm, and a payload of 0–3 kg at 2–12 cm along the
flange's axis. Each joint's zero is the middle of its range, and every joint tracks a Fourier
excitation trajectory (Swevers et al. 1997: 5 harmonics of 0.1 Hz, ±0.8 rad; the joint's
effort is what `tau` records) — once for fitting (copy `fit`), once more for validation (copy
`check`, other coefficients), 10 s each at 100 Hz. Sensing is the thesis rig's realistic one:
16-bit encoders with 5e-5 rad noise, velocities and accelerations by central differences at
100 Hz, 0.5 N·m torque noise, and two ADIS16485 IMUs on each link that has a rod.

- Least squares: the Panda has 43 base parameters (of 70 standard ones; `aaria.identify`). The
  measured angle is smoothed and differentiated by a Savitzky–Golay filter; the torque of the
  `fit` copy is regressed on the base regressor. Errors against the drawn robot's true base
  parameters, in units of each parameter's spread over the randomised robots, and the torque
  each estimate predicts along the `check` trajectory.
- The learned estimator: the thesis experiment's 1-D CNN on the measured torque, angle and IMU
  channels of both copies, trained on the training robots, predicting the payload mass (which
  least squares cannot: a mass alone is not a base parameter).

Run: python examples/panda_id.py [--train 3000] [--test 300] [--epochs 30] [--docs]
"""

from __future__ import annotations

import argparse
import copy
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent / "thesis_swing"))
import experiment as ex  # noqa: E402

import aaria  # noqa: E402
import aaria.learn  # noqa: E402
from aaria import identify  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
REALISTIC = {"encoder_resolution": 2 * np.pi / 2**16, "encoder_noise": 5e-5, "derivatives": "differentiated", "effort_noise": 0.5}
SG_WINDOW = 31  # samples (0.31 s at 100 Hz): the excitation's highest harmonic is 0.5 Hz
RANDOMISE = {
    "mass": 0.1,
    "inertia": 0.1,
    "com": 0.01,
    "payload": {"mass": {"uniform": [0.0, 3.0]}, "com": [0.0, 0.0, {"uniform": [0.02, 0.12]}]},
}
FOURIER = {"kind": "fourier", "peak": 0.8, "harmonics": 5, "base_frequency": 2 * np.pi / 10}


def centred_panda() -> dict[str, Any]:
    """The Panda preset with each joint's zero at the middle of its range (theta shifted by the
    middle, the limits by minus it: the same arm), every joint motion-controlled."""
    robot = copy.deepcopy(aaria.presets.preset("panda")["robot"])
    for joint in robot["joints"]:
        lo, hi = joint["limits"]
        middle = 0.5 * (lo + hi)
        joint["theta"] = joint.get("theta", 0.0) + middle
        joint["limits"] = [lo - middle, hi - middle]
        joint["control"] = "motion"
    return robot


def panda_spec() -> dict[str, Any]:
    spec = aaria.load_spec("aaria-v0")
    spec.pop("task", None)
    spec["simulation"] = {**spec["simulation"], "duration": 10.0}
    spec["excitation"] = {"copies": [{"name": "fit", "joints": FOURIER}, {"name": "check", "joints": FOURIER}]}
    spec["sensing"] = REALISTIC
    return spec


def signals(ds: aaria.datasets.Dataset, source: Any, episode: int, copy_name: str, window: int | None) -> tuple[np.ndarray, ...]:
    """tau, q, qd, qdd ``(T, 7)`` of one copy (see ``experiment.copy_signals``)."""
    return ex.copy_signals(ds, source[episode], copy_name, 7, window)


def estimate(nominal: aaria.Robot, base: identify.BaseParameters, fit: tuple[np.ndarray, ...]) -> np.ndarray:
    tau, q, qd, qdd = fit
    return identify.least_squares(nominal, base, q, qd, qdd, tau)


def least_squares_rows(ds: aaria.datasets.Dataset, train: range, test: range) -> tuple[list[str], int, np.ndarray]:
    """The least-squares table: per estimate, the mean over the test robots of the base-parameter
    error (|error| over the parameter's spread across the training robots, averaged over the
    parameters) and of the relative RMS torque error it predicts along the check trajectory; the
    number of base parameters; and the Bayesian estimate of each test robot's payload mass."""
    nominal = aaria.Robot.from_json(centred_panda())
    base = identify.base_parameters(nominal)
    standard = np.array([aaria.Robot.from_json(r).inertial_parameters() for r in ds.robots()])
    truth = base.of(standard)
    spread, prior_mean = truth[list(train)].std(0), truth[list(train)].mean(0)
    prior = identify.GaussianPrior.from_draws(standard[list(train)], ds.labels["payload_mass"][list(train)])
    names = ("least squares, exact signals", "least squares, realistic sensing", "Bayesian least squares, realistic sensing", "prior mean (no identification)")
    errors = np.zeros((len(names), len(test), 2))
    payload = np.zeros(len(test))
    for row, i in enumerate(test):
        tau_c, q_c, qd_c, qdd_c = signals(ds, ds.clean, i, "check", None)
        exact = estimate(nominal, base, signals(ds, ds.clean, i, "fit", None))
        fit = signals(ds, ds.data, i, "fit", SG_WINDOW)
        measured = estimate(nominal, base, fit)
        pi_hat, extra = identify.posterior_mean(nominal, prior, fit[1], fit[2], fit[3], fit[0])
        payload[row] = extra[0]
        for k, beta in enumerate((exact, measured, base.of(pi_hat), prior_mean)):
            predicted = identify.predicted_torque(nominal, base, beta, q_c, qd_c, qdd_c)
            errors[k, row] = (np.abs(beta - truth[i]) / spread).mean(), np.sqrt(((predicted - tau_c) ** 2).mean() / (tau_c**2).mean())
    lines = ["| estimate | base-parameter error (prior spreads) | torque error, check trajectory |", "|---|---|---|"]
    for name, e in zip(names, errors):
        lines.append(f"| {name} | {e[:, 0].mean():.4f} (median {np.median(e[:, 0]):.4f}) | {100 * e[:, 1].mean():.2f} % |")
    return lines, len(base), payload


def payload_rows(ds: aaria.datasets.Dataset, train: range, test: range, epochs: int, seeds: int, bayesian: np.ndarray) -> list[str]:
    """Payload mass by the thesis experiment's CNN on the measured torque, angle and IMU channels
    (every 4th sample), by Bayesian least squares (`bayesian`, per test robot), and by stating
    the training robots' mean payload."""
    names = [n for n in ds.channels if any(f".{k}" in n for k in ("tau", "imu")) or ".q" in n and ".qd" not in n]
    y = ds.labels["payload_mass"][:, None]
    tr, te = slice(train.start, train.stop), slice(test.start, test.stop)
    truth = y[te, 0]
    heavy = truth >= 1.0
    lines = ["| payload mass | mean abs error | rel. error, payload ≥ 1 kg |", "|---|---|---|"]
    predictions = [
        (
            f"CNN (torque, angle, IMU), training seed {seed}",
            aaria.learn.fit(ds, ["payload_mass"], channels=names, episodes=tr, seed=seed, epochs=epochs, budget=None, progress=False).predict(ds, te)[:, 0],
        )
        for seed in range(seeds)
    ]
    predictions += [("Bayesian least squares (prior: the training robots)", bayesian), ("prior mean", np.full_like(truth, y[tr].mean()))]
    for name, pred in predictions:
        err = np.abs(pred - truth)
        lines.append(f"| {name} | {err.mean():.3f} kg | {100 * (err[heavy] / truth[heavy]).mean():.1f} % |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--train", type=int, default=3000)
    parser.add_argument("--test", type=int, default=300)
    parser.add_argument("--epochs", type=int, default=30)
    parser.add_argument("--seeds", type=int, default=2, help="CNN training seeds")
    parser.add_argument("--out", default="data/panda-id")
    parser.add_argument("--docs", action="store_true", help="write docs/panda-results.md")
    args = parser.parse_args()
    n = args.train + args.test
    start = time.perf_counter()
    robot = {"nominal": centred_panda(), "randomise": RANDOMISE}
    ds = aaria.datasets.load(aaria.datasets.generate(panda_spec(), n, args.out, seed=0, robot=robot))
    generation = time.perf_counter() - start
    print(f"dataset: {n} Panda episodes in {generation:.0f} s (or loaded)", flush=True)
    train, test = range(args.train), range(args.train, n)
    start = time.perf_counter()
    ls_lines, n_base, bayesian = least_squares_rows(ds, train, test)
    ls_time = time.perf_counter() - start
    print("\n".join(ls_lines), f"\n{n_base} base parameters; least squares on {len(test)} test robots in {ls_time:.0f} s", flush=True)
    start = time.perf_counter()
    cnn_lines = payload_rows(ds, train, test, args.epochs, args.seeds, bayesian)
    cnn_time = time.perf_counter() - start
    print("\n".join(cnn_lines), f"\nCNN: {args.seeds} seeds in {cnn_time:.0f} s", flush=True)
    if args.docs:
        command = f"python examples/panda_id.py --train {args.train} --test {args.test} --epochs {args.epochs} --seeds {args.seeds} --docs"
        text = [
            f"<!-- written by {command} -->",
            f"{n} randomised Pandas (dataset seed 0; training robots 0–{args.train - 1}, test robots {args.train}–{n - 1}),"
            f" generated in {generation:.0f} s; {n_base} base parameters.",
            "",
            *ls_lines,
            "",
            f"Least squares: {ls_time:.0f} s for the {len(test)} test robots. CNN: {args.epochs} epochs, {cnn_time:.0f} s for {args.seeds} seeds.",
            "",
            *cnn_lines,
        ]
        (ROOT / "docs" / "panda-results.md").write_text("\n".join(text) + "\n")


if __name__ == "__main__":
    main()
