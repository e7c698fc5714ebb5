"""Dataset generation speed: the thesis dataset (3 beams, 10 s, 1 kHz physics, 100 Hz output)
generated and written by Aaria, beside an independent NumPy simulation of the same beams
(vectorised over episodes, semi-implicit Euler with implicit damping, nothing written).

Run: python benches/datasets.py [--episodes 100000] [--out DIR]
Prints episodes/s, MB/s written and the ratio to NumPy; see docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

import aaria


def numpy_beams(episodes: int, seed: int = 0) -> float:
    """Episodes per second of a NumPy simulation of the thesis beams (same physics and rates)."""
    rng = np.random.default_rng(seed)
    length = rng.uniform(0.2, 1.0, episodes)
    mass = rng.uniform(1000, 8000, episodes) * length * 0.04**2
    inertia = mass * length**2 / 3 + mass * 0.04**2 / 12
    h, b, dt, steps, stride = mass * length / 2, 57.29577951308232, 1e-3, 10_000, 10
    start = time.perf_counter()
    out = np.empty((episodes, steps // stride, 12), np.float32)
    q = np.zeros((3, episodes))
    qd = np.zeros((3, episodes))
    for k in range(steps):
        t = k * dt
        step = 50 * (1 - np.exp(-(t - 1) / 0.1)) if 1 <= t < 6 else (50 * (1 - np.exp(-50)) * np.exp(-(t - 6) / 0.1) if t >= 6 else 0.0)
        tau = np.array([50 * min(t / 10, 1), step, 50 * np.sin(t)])[:, None]
        qdd = (tau - h * 9.81 * np.sin(q) - b * qd) / inertia
        qd = (qd + dt * (tau - h * 9.81 * np.sin(q)) / inertia) / (1 + dt * b / inertia)
        q = q + dt * qd
        if k % stride == 0:
            for c in range(3):
                out[:, k // stride, 4 * c : 4 * c + 4] = np.stack([np.broadcast_to(tau[c], q[c].shape), q[c], qd[c], qdd[c]], 1)
    return episodes / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=100_000)
    parser.add_argument("--numpy-episodes", type=int, default=2_000)
    parser.add_argument("--out", default=None, help="where to write (default: a temporary directory, removed after)")
    args = parser.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, aaria {aaria.__version__}")
    root = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="aaria-bench-"))
    out = root / "thesis-swing"
    try:
        start = time.perf_counter()
        aaria.datasets.generate("thesis-swing", args.episodes, out, overwrite=True, progress=False)
        elapsed = time.perf_counter() - start
        size = sum(p.stat().st_size for p in out.iterdir() if p.is_file())
    finally:
        if not args.out:
            shutil.rmtree(root, ignore_errors=True)
    rate = args.episodes / elapsed
    np_rate = numpy_beams(args.numpy_episodes)
    print(
        f"aaria generate thesis-swing: {args.episodes} episodes in {elapsed:.1f} s = {rate:,.0f} episodes/s, {size / elapsed / 1e6:,.1f} MB/s ({size / 1e9:.2f} GB)"
    )
    print(f"  100,000 episodes would take {100_000 / rate:.0f} s (target < 120 s)")
    print(f"numpy simulation of the same beams (nothing written): {np_rate:,.0f} episodes/s")
    print(f"ratio aaria / numpy: {rate / np_rate:.2f}x")


if __name__ == "__main__":
    main()
