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


@pytest.mark.parametrize("seed", range(12))
def test_hybrid_derivatives_equal_central_differences(seed: int) -> None:
    """`Robot.hybrid_dynamics_derivatives` against central differences of `hybrid_dynamics` in
    q, q̇ and u, with half the joints motion-controlled; with none, its accelerations' rows are
    `forward_dynamics_derivatives`."""
    rng = np.random.default_rng(2000 + seed)
    desc = random_robot(rng)
    n = len(desc["joints"])
    for joint, m in zip(desc["joints"], rng.random(n) < 0.5):
        joint["control"] = "motion" if m else "torque"
    robot = aaria.Robot.from_json(desc)
    x = [rng.uniform(-1.5, 1.5, n) for _ in range(3)]
    d = robot.hybrid_dynamics_derivatives(*x)
    h = 1e-6
    for by, name in enumerate(("dq", "dqd", "du")):
        for j in range(n):
            plus, minus = [v.copy() for v in x], [v.copy() for v in x]
            plus[by][j] += h
            minus[by][j] -= h
            (qdd_p, tau_p), (qdd_m, tau_m) = robot.hybrid_dynamics(*plus), robot.hybrid_dynamics(*minus)
            assert np.allclose(d[f"dqdd_{name}"][:, j], (qdd_p - qdd_m) / (2 * h), rtol=1e-6, atol=1e-6)
            assert np.allclose(d[f"dtau_{name}"][:, j], (tau_p - tau_m) / (2 * h), rtol=1e-6, atol=1e-6)
    free = aaria.Robot.from_json(random_robot(np.random.default_rng(seed)))
    y = [np.full(free.dof, 0.2), np.full(free.dof, -0.3), np.full(free.dof, 1.0)]
    hybrid, forward = free.hybrid_dynamics_derivatives(*y), free.forward_dynamics_derivatives(*y)
    for a, b in (("dqdd_dq", "dq"), ("dqdd_dqd", "dqd"), ("dqdd_du", "dtau")):
        assert np.allclose(hybrid[a], forward[b], rtol=1e-10, atol=1e-10)
    assert np.array_equal(hybrid["dtau_du"], np.eye(free.dof)) and not hybrid["dtau_dq"].any()
