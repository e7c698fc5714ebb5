"""aaria.Robot.forward_dynamics against pinocchio.aba on the same 6-joint robot, in one run.

Run: python benches/python_vs_pinocchio.py   (after pip install ".[test]")
Prints per-call times and the ratios; see docs/benchmarks.md.
"""

from __future__ import annotations

import os
import platform
import sys
import timeit
from pathlib import Path

import numpy as np
import pinocchio as pin

TESTS = Path(__file__).resolve().parents[1] / "tests"
sys.path[:0] = [str(TESTS), str(TESTS / "physics")]
from conftest import random_robot  # noqa: E402
from test_pinocchio_oracle import pinocchio_model  # noqa: E402

import aaria  # noqa: E402


def best_per_call(fn, number: int, repeat: int = 7) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def main() -> None:
    rng = np.random.default_rng(0)
    desc = random_robot(rng, dof=6)
    for j in desc["joints"]:
        j["damping"] = 0.0  # pin.aba has no damping: compare the same physics
    robot = aaria.Robot.from_json(desc)
    model = pinocchio_model(desc)
    data = model.createData()
    q, qd, tau = rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6)
    assert np.allclose(robot.forward_dynamics(q, qd, tau), pin.aba(model, data, q, qd, tau), atol=1e-9)

    t_pin = best_per_call(lambda: pin.aba(model, data, q, qd, tau), 20000)
    t_one = best_per_call(lambda: robot.forward_dynamics(q, qd, tau), 20000)
    batch = 4096
    qb, qdb, taub = (rng.uniform(-1, 1, (batch, 6)) for _ in range(3))
    t_batch = best_per_call(lambda: robot.forward_dynamics(qb, qdb, taub), 50) / batch

    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, pin {pin.__version__}, aaria {aaria.__version__}"
    )
    print(f"pinocchio.aba, 6 joints, one call          {t_pin * 1e6:8.3f} us")
    print(f"aaria forward_dynamics, one call           {t_one * 1e6:8.3f} us   ratio pin/aaria {t_pin / t_one:5.2f}x")
    print(f"aaria forward_dynamics, batch {batch}, per robot {t_batch * 1e6:8.3f} us   ratio pin/aaria {t_pin / t_batch:5.2f}x")


if __name__ == "__main__":
    main()
