"""The analytic derivatives of the dynamics against Pinocchio's on the same robots, in one run:
`Robot.inverse_dynamics_derivatives` against `pinocchio.computeRNEADerivatives` and
`Robot.forward_dynamics_derivatives` against `pinocchio.computeABADerivatives`, one call and a
batch of 4 096 states (on every core) against a Python loop over Pinocchio, for a 6- and a
7-joint robot. The results are checked equal first (damping set to 0: Pinocchio's have none).

Run: python benches/derivatives_vs_pinocchio.py   (after pip install ".[test]"); see docs/benchmarks.md.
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

BATCH = 4096


def best_per_call(fn, number: int, repeat: int = 7) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def timings(ours, theirs, batch: tuple[np.ndarray, ...]) -> tuple[float, float, float, float]:
    """Seconds per state: Pinocchio one call, a Python loop over Pinocchio, Aaria one call and
    Aaria's batch."""
    one = tuple(b[0] for b in batch)
    t_pin = best_per_call(lambda: theirs(*one), 5000)
    t_loop = best_per_call(lambda: [theirs(*(b[r] for b in batch)) for r in range(BATCH)], 1, 3) / BATCH
    t_one = best_per_call(lambda: ours(*one), 5000)
    t_batch = best_per_call(lambda: ours(*batch), 5) / BATCH
    return t_pin, t_loop, t_one, t_batch


def compare(dof: int, rng: np.random.Generator) -> None:
    desc = random_robot(rng, dof=dof)
    for j in desc["joints"]:
        j["damping"] = 0.0
    robot = aaria.Robot.from_json(desc)
    model = pinocchio_model(desc)
    data = model.createData()
    q, qd, x = (rng.uniform(-1, 1, (BATCH, dof)) for _ in range(3))
    pairs = (
        ("inverse", robot.inverse_dynamics_derivatives, pin.computeRNEADerivatives, ("dq", "dqd")),
        ("forward", robot.forward_dynamics_derivatives, pin.computeABADerivatives, ("dq", "dqd", "dtau")),
    )
    for name, ours, theirs, keys in pairs:
        got = ours(q[0], qd[0], x[0])
        for key, want in zip(keys, theirs(model, data, q[0], qd[0], x[0])):
            assert np.allclose(got[key], np.array(want), rtol=1e-9, atol=1e-9), (name, key)
        t_pin, t_loop, t_one, t_batch = timings(ours, lambda *a, f=theirs: f(model, data, *a), (q, qd, x))
        print(
            f"{dof} joints, {name:7s}: pinocchio one call {t_pin * 1e6:6.2f} us, Python loop {t_loop * 1e6:6.2f} us/state | "
            f"aaria one call {t_one * 1e6:6.2f} us ({t_pin / t_one:4.2f}x), batch {t_batch * 1e6:6.2f} us/state ({t_loop / t_batch:4.1f}x the loop)"
        )


def main() -> None:
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, pin {pin.__version__}, aaria {aaria.__version__}"
    )
    rng = np.random.default_rng(0)
    for dof in (6, 7):
        compare(dof, rng)


if __name__ == "__main__":
    main()
