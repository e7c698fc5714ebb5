"""Payload mass of random 2–6-joint robots from torque and IMU signals, by a 1-D CNN.

The robots are those of `Aaria-v0` (envs/aaria-v0.json: random MDH tables, link densities,
damping, a payload of 0–2 kg at the tool, two ADIS16485 IMUs per link at 5 and 10 cm from the
joint) with the second joint always present, driven by random Fourier torques of 10 N·m (or
10 N) on every joint for 5 s, recorded at 100 Hz. Inputs: every joint's torque and every IMU
channel (no joint encoders).

Run: python examples/payload_id.py [--train 10000] [--test 2000] [--epochs 30] [--docs]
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

ROOT = Path(__file__).resolve().parents[1]


def payload_spec() -> dict[str, Any]:
    spec = aaria.load_spec("aaria-v0")
    joints = spec["robot"]["joints"]
    joints[1] = copy.deepcopy(joints[0])  # 2 to 6 joints
    spec["excitation"] = {"copies": [{"name": "fourier", "joints": {"kind": "fourier", "peak": 10.0, "harmonics": 5}}]}
    return spec


def inputs(ds: aaria.datasets.Dataset, stride: int = 2) -> np.ndarray:
    return ex.channel_inputs(ds, [n for n in ds.channels if ".tau" in n or ".imu" in n], stride)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--train", type=int, default=10_000)
    parser.add_argument("--test", type=int, default=2_000)
    parser.add_argument("--epochs", type=int, default=30)
    parser.add_argument("--out", default="data/payload-id")
    parser.add_argument("--docs", action="store_true", help="write docs/payload-results.md")
    args = parser.parse_args()
    n = args.train + args.test
    start = time.perf_counter()
    ds = aaria.datasets.load(aaria.datasets.generate(payload_spec(), n, args.out, seed=0))
    print(f"dataset: {n} episodes in {time.perf_counter() - start:.0f} s (or loaded)", flush=True)
    x, y = inputs(ds), ds.labels["payload_mass"][:, None]
    train, test = slice(0, args.train), slice(args.train, n)
    start = time.perf_counter()
    trained = ex.train_cnn(x[train], y[train], args.epochs, log_targets=False)
    pred, truth = trained.predict(x[test])[:, 0], y[test, 0]
    mean_guess = np.full_like(truth, y[train].mean())
    heavy = truth >= 0.5
    dof = ds.labels["dof"][test]
    lines = ["| predictor | mean abs error | rel. error, payload ≥ 0.5 kg | MAE 2–3 joints | MAE 5–6 joints |", "|---|---|---|---|---|"]
    for name, p in (("CNN (torque + IMU)", pred), ("prior mean", mean_guess)):
        err = np.abs(p - truth)
        lines.append(
            f"| {name} | {err.mean():.3f} kg | {100 * (err[heavy] / truth[heavy]).mean():.1f} % | "
            f"{err[dof <= 3].mean():.3f} kg | {err[dof >= 5].mean():.3f} kg |"
        )
    print("\n".join(lines))
    print(f"training: {time.perf_counter() - start:.0f} s; payloads 0–2 kg, {int(heavy.sum())} test robots with ≥ 0.5 kg")
    if args.docs:
        header = f"<!-- written by examples/payload_id.py --train {args.train} --test {args.test} --epochs {args.epochs} --docs -->\n"
        (ROOT / "docs" / "payload-results.md").write_text(header + "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
