"""Payload mass of random 2–6-joint robots: by least squares knowing the kinematics and the link
sections (the DH table is a label), and by the thesis experiment's 1-D CNN.

The robots are those of `Aaria-v0` (envs/aaria-v0.json: random MDH tables, link densities
1000–8000 kg/m³, damping, a payload of 0–2 kg at the tool, two ADIS16485 IMUs per link at 5 and
10 cm from the joint) with the second joint always present. The experiment is identification
practice: every joint tracks a Fourier excitation trajectory (Swevers et al. 1997: 5 harmonics of
0.1 Hz, ±0.5 rad or ±0.1 m about the start; the effort it needs is what `tau` records) for 10 s,
recorded at 100 Hz, under the thesis rig's realistic sensing (16-bit encoders with 5e-5 rad
noise, derivatives by central differences, 0.5 N·m torque noise).

- Least squares (`aaria.identify.geometric_least_squares`) reads the robot's DH table and link
  sections — not its densities, damping or payload — and regresses every joint's torque on the
  columns of each link's density, the payload mass and each joint's damping: the model is
  exactly linear in them. From the measured angle it takes velocity and acceleration by a cubic
  Savitzky–Golay filter whose window is chosen on the first `--tune` training robots (never on
  the test robots); on exact signals it reads the exact channels.
- The CNN (examples/thesis_swing/experiment.py) reads the measured torque, angle and IMU
  channels (every 4th sample) and is trained on the training robots, once per seed.

Test robots never seen in training; the prior mean is the training robots' mean payload.

Run: python examples/payload_id.py [--train 6000] [--test 2000] [--epochs 30] [--seeds 2] [--docs]
"""

from __future__ import annotations

import argparse
import copy
import json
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
WINDOWS = (9, 11, 13, 15, 19, 23, 31)  # Savitzky–Golay windows tried on the tuning robots


def tracking(joint: dict[str, Any]) -> None:
    """Makes a joint spec (or every alternative of a `choice` of joints) motion-controlled."""
    if "choice" in joint:
        for alternative in joint["choice"]:
            tracking(alternative)
    else:
        joint["control"] = "motion"


def payload_spec() -> dict[str, Any]:
    spec = aaria.load_spec("aaria-v0")
    spec.pop("task", None)
    joints = spec["robot"]["joints"]
    joints[1] = copy.deepcopy(joints[0])  # 2 to 6 joints
    for joint in joints:
        tracking(joint)
    spec["simulation"] = {**spec["simulation"], "duration": 10.0}
    spec["excitation"] = {"copies": [{"name": "fourier", "joints": {"kind": "fourier", "harmonics": 5}}]}
    spec["sensing"] = REALISTIC
    return spec


def least_squares_payloads(ds: aaria.datasets.Dataset, episodes: range, window: int | None) -> np.ndarray:
    """The least-squares payload mass (kg) of each episode: from the exact channels (`window`
    None) or from the measured ones with a Savitzky–Golay `window`. A diverged episode is NaN."""
    source = ds.clean if window is None else ds.data
    robots = ds.robots()
    out = np.full(len(episodes), np.nan)
    for row, i in enumerate(episodes):
        description = json.loads(robots[i])
        dof = sum(j["type"] != "fixed" for j in description["joints"])
        tau, q, qd, qdd = ex.copy_signals(ds, source[i], ds.manifest["copies"][0], dof, window)
        if np.isfinite(np.concatenate([tau, q, qd, qdd], axis=1)).all():
            out[row] = identify.geometric_least_squares(description, q, qd, qdd, tau)["payload_mass"]
    return out


def best_window(ds: aaria.datasets.Dataset, tuning: range) -> int:
    truth = ds.labels["payload_mass"][tuning.start : tuning.stop]
    errors = [np.nanmean(np.abs(least_squares_payloads(ds, tuning, w) - truth)) for w in WINDOWS]
    return WINDOWS[int(np.argmin(errors))]


def table(predictions: list[tuple[str, np.ndarray]], truth: np.ndarray, dof: np.ndarray) -> list[str]:
    """Mean absolute error overall, relative error of the payloads ≥ 0.5 kg, MAE of the lightest
    and the heaviest quarter of the payloads, and MAE by joint count."""
    heavy = truth >= 0.5
    light_q, heavy_q = truth <= np.quantile(truth, 0.25), truth >= np.quantile(truth, 0.75)
    lines = [
        "| predictor | mean abs error | rel. error, payload ≥ 0.5 kg | MAE lightest quarter | MAE heaviest quarter | MAE 2–3 joints | MAE 5–6 joints |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, p in predictions:
        err = np.abs(p - truth)
        ok = np.isfinite(err)
        cells = [f"{np.mean(err[ok & m]):.3f} kg" for m in (np.ones_like(ok), light_q, heavy_q, dof <= 3, dof >= 5)]
        rel = f"{100 * np.mean(err[ok & heavy] / truth[ok & heavy]):.1f} %"
        lines.append(f"| {name} | {cells[0]} | {rel} | {' | '.join(cells[1:])} |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--train", type=int, default=6_000)
    parser.add_argument("--test", type=int, default=2_000)
    parser.add_argument("--tune", type=int, default=300, help="training robots the filter window is chosen on")
    parser.add_argument("--epochs", type=int, default=30)
    parser.add_argument("--seeds", type=int, default=2, help="CNN training seeds")
    parser.add_argument("--out", default="data/payload-id")
    parser.add_argument("--docs", action="store_true", help="write docs/payload-results.md")
    args = parser.parse_args()
    n = args.train + args.test
    start = time.perf_counter()
    ds = aaria.datasets.load(aaria.datasets.generate(payload_spec(), n, args.out, seed=0))
    generation = time.perf_counter() - start
    print(f"dataset: {n} episodes in {generation:.0f} s (or loaded)", flush=True)
    y = ds.labels["payload_mass"]
    train, test = range(args.train), range(args.train, n)
    truth, dof = y[args.train :], ds.labels["dof"][args.train :]
    start = time.perf_counter()
    window = best_window(ds, range(min(args.tune, args.train)))
    predictions = [
        ("least squares, kinematics known, exact signals", least_squares_payloads(ds, test, None)),
        (f"least squares, kinematics known, realistic sensing (window {window})", least_squares_payloads(ds, test, window)),
    ]
    ls_time = time.perf_counter() - start
    print("\n".join(table(predictions, truth, dof)), f"\nleast squares: {ls_time:.0f} s", flush=True)
    names = [c for c in ds.channels if any(f".{k}" in c for k in ("tau", "imu")) or (".q" in c and ".qd" not in c)]
    start = time.perf_counter()
    for seed in range(args.seeds):
        est = aaria.learn.fit(ds, ["payload_mass"], channels=names, episodes=train, seed=seed, epochs=args.epochs, budget=None, progress=sys.stderr.isatty())
        predictions.append((f"CNN (torque, angle, IMU), training seed {seed}", est.predict(ds, test)[:, 0]))
    cnn_time = time.perf_counter() - start
    predictions.append(("prior mean", np.full_like(truth, y[train].mean())))
    lines = table(predictions, truth, dof)
    timing = f"least squares {ls_time:.0f} s (window choice and both sensings), CNN {cnn_time:.0f} s for {args.seeds} seeds of {args.epochs} epochs"
    print("\n".join(lines), f"\n{timing}")
    if args.docs:
        command = f"python examples/payload_id.py --train {args.train} --test {args.test} --tune {args.tune} --epochs {args.epochs} --seeds {args.seeds} --docs"
        footer = (
            f"\n{n} robots (dataset seed 0, generated or loaded in {generation:.0f} s; generating takes about 205 s here): training 0–{args.train - 1} (the filter window"
            f" chosen on 0–{min(args.tune, args.train) - 1}), test {args.train}–{n - 1}. {timing}.\n"
        )
        (ROOT / "docs" / "payload-results.md").write_text(f"<!-- written by {command} -->\n" + "\n".join(lines) + "\n" + footer)


if __name__ == "__main__":
    main()
