"""Prints the ranges of a dataset's channels as a Markdown table (docs/datasets.md, "What the
default data hold"): per quantity and joint slot (IMU channels pooled over the sensors), the
0.1st, 50th and 99.9th percentiles and the largest magnitude over the episodes not flagged
diverged, the joint channels over the samples where the joint exists; then how many episodes are
flagged and how many hold an acceleration above 1e5 rad/s² (or m/s²).

Run: python scripts/dataset_ranges.py DATASET [--episodes 4000]
"""

from __future__ import annotations

import argparse
import re

import numpy as np

import aaria


def groups(ds: aaria.datasets.Dataset) -> dict[str, list[int]]:
    """Channel indices by group name: ``tau0``, ``q3``, …, ``imu gyro``, ``imu accel``."""
    out: dict[str, list[int]] = {}
    for i, name in enumerate(ds.channels):
        imu = re.search(r"\.imu\d+\.(gyro|accel)_", name)
        key = f"imu {imu.group(1)}" if imu else name.split(".", 1)[1]
        out.setdefault(key, []).append(i)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dataset")
    parser.add_argument("--episodes", type=int, default=4000, help="episodes read (evenly spaced)")
    args = parser.parse_args()
    ds = aaria.datasets.load(args.dataset)
    picked = np.arange(0, len(ds), max(1, len(ds) // args.episodes))
    picked = picked[ds.labels["diverged"][picked] == 0]
    data = np.asarray(ds.data[picked], np.float64)
    present = ds.labels["joint_type"][picked] != 0
    print(f"{len(picked)} episodes of {ds.path} (not flagged), {data.shape[1]} samples each\n")
    print("| channels | unit | 0.1 % | median | 99.9 % | largest magnitude |\n|---|---|---|---|---|---|")
    for key, columns in groups(ds).items():
        joint = re.search(r"(\d+)$", key)
        values = data[:, :, columns]
        if joint and not key.startswith("imu"):
            values = values[present[:, int(joint.group(1))]]
        if values.size == 0:
            continue
        lo, mid, hi = np.percentile(values, [0.1, 50, 99.9])
        unit = ds.units[ds.channels[columns[0]]]
        print(f"| `{key}` | {unit} | {lo:.3g} | {mid:.3g} | {hi:.3g} | {np.abs(values).max():.3g} |")
    qdd = [i for key, cols in groups(ds).items() if key.startswith("qdd") for i in cols]
    peak = np.concatenate([np.abs(np.asarray(ds.clean[s : s + 1000][:, :, qdd])).max(axis=(1, 2)) for s in range(0, len(ds), 1000)])
    print(f"\nflagged diverged: {int(ds.labels['diverged'].sum())} of {len(ds)}; |qdd| above 1e5: {int((peak > 1e5).sum())} episodes")


if __name__ == "__main__":
    main()
