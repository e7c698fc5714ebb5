"""The thesis experiment without joint encoders: beam length and mass from the commanded torque
and two ADIS16485 IMUs per beam (gyro + accelerometer, full noise), mounted either at fractions
of the beam length (the thesis's layout, which gives the length away through the lever arm: the
radial acceleration difference of two sensors is L·Δfraction·ω²) or at fixed distances from
the joint (which does not).

Run: python examples/thesis_swing/imu_only.py [--train 10000] [--test 2000] [--epochs 40] [--docs]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import experiment as ex  # noqa: E402

import aaria  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
MOUNTS = {"fractions": [0.4, 0.9], "distances": [0.05, 0.18]}


def imu_spec(placement: str) -> dict[str, Any]:
    spec = aaria.load_spec("thesis-swing")
    spec["imu"] = {"preset": "adis16485", "placement": placement, "values": MOUNTS[placement]}
    return spec


def imu_inputs(ds: aaria.datasets.Dataset, stride: int = 4) -> np.ndarray:
    """``(episodes, channels, T / stride)``: each copy's commanded torque and its IMU channels."""
    return ex.channel_inputs(ds, [n for n in ds.channels if n.endswith(".tau0") or ".imu" in n], stride)


def gyro_inputs(ds: aaria.datasets.Dataset, stride: int = 4) -> np.ndarray:
    """``(episodes, 4·copies, T / stride)``: torque and the beam's angle, velocity and
    acceleration *derived from the gyros* as an engineer would: each gyro's reading is the joint
    rate along one fixed direction of the sensor frame (found here as the principal direction of
    the readings, signed so that rate follows torque), the sensors of a beam averaged; the angle
    is its integral from rest (every episode starts at q = 0), the acceleration its
    Savitzky–Golay derivative. No joint encoder is used."""
    dt = 1.0 / float(ds.manifest["rate_hz"])
    out = []
    for copy in ds.manifest["copies"]:
        tau = np.asarray(ds.data[:, :, ds.channel(f"{copy}.tau0")], np.float64)
        slots = sorted({n.split(".")[1] for n in ds.channels if n.startswith(f"{copy}.imu")})
        rates = []
        for slot in slots:
            gyro = np.asarray(ds.data[:, :, [ds.channel(f"{copy}.{slot}.gyro_{a}") for a in "xyz"]], np.float64)
            _, _, vt = np.linalg.svd(gyro[:200].reshape(-1, 3), full_matrices=False)
            rate = gyro @ vt[0]
            rates.append(rate * np.sign(np.sum(rate[:200] * tau[:200])))
        qd = np.mean(rates, axis=0)
        q = np.concatenate([np.zeros((len(qd), 1)), np.cumsum(0.5 * (qd[:, 1:] + qd[:, :-1]) * dt, axis=1)], axis=1)
        qdd = ex.smoothed(qd, dt, 7)[1]
        out.append(np.stack([tau, q, qd, qdd], axis=1))
    return np.ascontiguousarray(np.concatenate(out, axis=1)[:, :, ::stride], dtype=np.float32)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--train", type=int, default=10_000)
    parser.add_argument("--test", type=int, default=2_000)
    parser.add_argument("--epochs", type=int, default=40)
    parser.add_argument("--out", default="data", help="parent directory of the datasets")
    parser.add_argument("--docs", action="store_true", help="write docs/thesis-swing-imu-results.md")
    parser.add_argument("--placements", nargs="+", choices=list(MOUNTS), default=list(MOUNTS))
    args = parser.parse_args()
    n = args.train + args.test
    lines = ["| IMU mounts | length, all | mass, all | length Q1 (lightest) | mass Q1 | length Q4 | mass Q4 | time |", "|---|---|---|---|---|---|---|---|"]
    for placement in args.placements:
        start = time.perf_counter()
        out = Path(args.out) / f"thesis-swing-imu-{placement}"
        ds = aaria.datasets.load(aaria.datasets.generate(imu_spec(placement), n, out, seed=0))
        y = ex.targets(ds)
        variants = [("raw channels", imu_inputs)] + ([("gyro-derived q, qd, qdd", gyro_inputs)] if placement == "distances" else [])
        for name, make in variants:
            x = make(ds)
            trained = ex.train_cnn(x[: args.train], y[: args.train], args.epochs)
            err = ex.relative_errors(trained.predict(x[args.train :]), y[args.train :])
            table = ex.quartile_table(err, ds.labels["axis_inertia"][args.train :, 0])
            lines.append(ex.table_row([f"{placement} {MOUNTS[placement]}, {name}"], table, time.perf_counter() - start))
            print(lines[-1], flush=True)
            start = time.perf_counter()
    print("\n".join(lines))
    if args.docs:
        header = f"<!-- written by examples/thesis_swing/imu_only.py --train {args.train} --test {args.test} --epochs {args.epochs} --docs -->\n"
        (ROOT / "docs" / "thesis-swing-imu-results.md").write_text(header + "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
