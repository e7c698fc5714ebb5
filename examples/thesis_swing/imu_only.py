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
import aaria.learn  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
MOUNTS = {"fractions": [0.4, 0.9], "distances": [0.05, 0.18]}


def imu_spec(placement: str) -> dict[str, Any]:
    spec = aaria.load_spec("thesis-swing")
    spec["imu"] = {"preset": "adis16485", "placement": placement, "values": MOUNTS[placement]}
    return spec


def imu_estimates(ds: aaria.datasets.Dataset, train: int, epochs: int) -> np.ndarray:
    """Length and mass of the beams after the first `train`, by `aaria.learn`'s CNN trained on
    those on each copy's commanded torque and its IMU channels."""
    est = aaria.learn.fit(ds, list(ex.TARGETS), channels=["*.tau0", "*.imu*"], episodes=slice(0, train), epochs=epochs, budget=None, progress=False)
    return est.predict(ds, slice(train, None))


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
        err = ex.relative_errors(imu_estimates(ds, args.train, args.epochs), y[args.train :])
        table = ex.quartile_table(err, ds.labels["axis_inertia"][args.train :, 0])
        lines.append(ex.table_row([f"{placement} {MOUNTS[placement]}, raw channels"], table, time.perf_counter() - start))
        print(lines[-1], flush=True)
        start = time.perf_counter()
    print("\n".join(lines))
    if args.docs:
        header = f"<!-- written by examples/thesis_swing/imu_only.py --train {args.train} --test {args.test} --epochs {args.epochs} --docs -->\n"
        (ROOT / "docs" / "thesis-swing-imu-results.md").write_text(header + "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
