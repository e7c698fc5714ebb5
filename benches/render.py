"""Rendering speed: frames per second of `env.render()` at 480×480 for 6-joint robots of
Aaria-v0, on one core (the process is pinned to CPU 0), with and without MDH frames and IMUs.

Run: python benches/render.py [--frames 500]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

import aaria


def six_joint_seed() -> int:
    """The first seed whose Aaria-v0 robot has 6 joints."""
    for seed in range(1000):
        if aaria.Robot.sample(aaria.spec_path("aaria-v0"), seed=seed).dof == 6:
            return seed
    raise RuntimeError("no 6-joint robot in the first 1000 seeds")


def fps(frames: int, **kwargs: object) -> float:
    env = aaria.AariaEnv("aaria-v0", render_mode="rgb_array", **kwargs)  # type: ignore[arg-type]
    env.reset(seed=six_joint_seed())
    action = np.zeros(env.action_space.shape, np.float32)
    env.render()
    start = time.perf_counter()
    for _ in range(frames):
        env.step(action)
        env.render()
    stepping = time.perf_counter() - start
    start = time.perf_counter()
    for _ in range(frames):
        env.step(action)
    return frames / (stepping - (time.perf_counter() - start))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=500)
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    print(f"machine: {platform.processor() or platform.machine()}, pinned to one core, Python {platform.python_version()}, aaria {aaria.__version__}")
    plain = fps(args.frames)
    extras = fps(args.frames, render_frames=True, render_imus=True)
    small = fps(args.frames, render_width=84, render_height=84)
    print(f"480x480, 6-joint robot:                  {plain:8,.0f} frames/s (target >= 300)")
    print(f"480x480, with MDH frames and 12 IMUs:    {extras:8,.0f} frames/s")
    print(f"84x84 (an image observation's size):     {small:8,.0f} frames/s")


if __name__ == "__main__":
    main()
