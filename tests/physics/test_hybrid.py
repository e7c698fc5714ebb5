"""Hybrid dynamics from Python: motion-controlled joints follow their acceleration, and the
efforts they report drive the same robot to the same motion when applied as torques."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from conftest import random_robot

import aaria


@pytest.mark.parametrize("seed", range(30))
def test_hybrid_is_consistent_with_forward_dynamics(seed: int) -> None:
    rng = np.random.default_rng(1000 + seed)
    desc = random_robot(rng)
    n = len(desc["joints"])
    motion = rng.random(n) < 0.5
    hybrid_desc = copy.deepcopy(desc)
    for joint, m in zip(hybrid_desc["joints"], motion):
        joint["control"] = "motion" if m else "torque"
    torque_robot = aaria.Robot.from_json(desc)
    hybrid_robot = aaria.Robot.from_json(hybrid_desc)
    q, qd, u = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-5, 5, n)
    qdd, tau = hybrid_robot.hybrid_dynamics(q, qd, u)
    np.testing.assert_array_equal(qdd[motion], u[motion])
    np.testing.assert_array_equal(tau[~motion], u[~motion])
    # Applying the reported efforts as torques reproduces every acceleration.
    np.testing.assert_allclose(torque_robot.forward_dynamics(q, qd, tau), qdd, rtol=1e-9, atol=1e-9)


def test_hybrid_batch_shapes() -> None:
    rng = np.random.default_rng(5)
    desc = random_robot(rng, dof=3)
    desc["joints"][0]["control"] = "motion"
    robot = aaria.Robot.from_json(desc)
    q = rng.uniform(-1, 1, (7, 3))
    qdd, tau = robot.hybrid_dynamics(q, q, q)
    assert qdd.shape == (7, 3) and tau.shape == (7, 3)
    one_qdd, one_tau = robot.hybrid_dynamics(q[2], q[2], q[2])
    np.testing.assert_array_equal(qdd[2], one_qdd)
    np.testing.assert_array_equal(tau[2], one_tau)
