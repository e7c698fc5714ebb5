"""aaria.Robot against Pinocchio on random mixed revolute/prismatic MDH robots:
qdd, tau, M, frame poses and the derivatives of inverse and forward dynamics to 1e-9."""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from conftest import random_robot

import aaria

N_ROBOTS = 120
TOL = 1e-9


def mdh_se3(alpha: float, a: float, theta: float, d: float) -> pin.SE3:
    """Craig's Rx(alpha)·Tx(a)·Rz(theta)·Tz(d), built independently of Aaria."""
    ca, sa, ct, st = np.cos(alpha), np.sin(alpha), np.cos(theta), np.sin(theta)
    rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    rz = np.array([[ct, -st, 0], [st, ct, 0], [0, 0, 1]])
    rot = rx @ rz
    trans = np.array([a, 0.0, 0.0]) + rot @ np.array([0.0, 0.0, d])
    return pin.SE3(rot, trans)


def pinocchio_model(desc: dict[str, Any]) -> pin.Model:
    model = pin.Model()
    parent = 0
    for i, j in enumerate(desc["joints"]):
        joint = pin.JointModelRZ() if j["type"] == "revolute" else pin.JointModelPZ()
        placement = mdh_se3(j["alpha"], j["a"], j["theta"], j["d"])
        parent = model.addJoint(parent, joint, placement, f"j{i}")
        inertia = pin.Inertia(j["mass"], np.array(j["com"]), np.array(j["inertia"]))
        model.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
    tool = desc["tool"]
    payload = desc["payload"]
    tool_se3 = mdh_se3(tool["alpha"], tool["a"], tool["theta"], tool["d"])
    p_inertia = pin.Inertia(payload["mass"], np.array(payload["com"]), np.zeros((3, 3)))
    model.appendBodyToJoint(parent, p_inertia, tool_se3)
    model.gravity = pin.Motion(np.array(desc["gravity"]), np.zeros(3))
    return model


def close(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.all(np.abs(a - b) <= TOL * (1.0 + np.abs(b))))


@pytest.mark.parametrize("seed", range(N_ROBOTS))
def test_matches_pinocchio(seed: int) -> None:
    rng = np.random.default_rng(seed)
    desc = random_robot(rng)
    robot = aaria.Robot.from_json(desc)
    model = pinocchio_model(desc)
    data = model.createData()
    n = robot.dof
    assert model.nv == n
    damping = np.array([j["damping"] for j in desc["joints"]])
    q, qd = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
    tau, qdd = rng.uniform(-10, 10, n), rng.uniform(-5, 5, n)

    # Aaria's tau is the actuator effort; the joint also feels −damping·qd.
    qdd_pin = pin.aba(model, data, q, qd, tau - damping * qd)
    assert close(robot.forward_dynamics(q, qd, tau), qdd_pin)

    tau_pin = pin.rnea(model, data, q, qd, qdd) + damping * qd
    assert close(robot.inverse_dynamics(q, qd, qdd), tau_pin)

    m_pin = pin.crba(model, data, q)
    m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
    assert close(robot.mass_matrix(q), m_pin)

    pin.forwardKinematics(model, data, q)
    poses = robot.forward_kinematics(q)
    assert poses.shape == (n, 4, 4)
    for i in range(n):
        assert close(poses[i], data.oMi[i + 1].homogeneous)


@pytest.mark.parametrize("seed", range(N_ROBOTS))
def test_inverse_dynamics_derivatives_match_pinocchio(seed: int) -> None:
    """∂τ/∂q, ∂τ/∂q̇ (Aaria's with the joints' damping on the diagonal) and ∂τ/∂q̈ against
    Pinocchio's analytic computeRNEADerivatives."""
    rng = np.random.default_rng(10_000 + seed)
    desc = random_robot(rng)
    robot = aaria.Robot.from_json(desc)
    model = pinocchio_model(desc)
    data = model.createData()
    n = robot.dof
    damping = np.array([j["damping"] for j in desc["joints"]])
    q, qd, qdd = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-5, 5, n)
    dq_pin, dqd_pin, dqdd_pin = (np.array(x) for x in pin.computeRNEADerivatives(model, data, q, qd, qdd))
    dqdd_pin = np.triu(dqdd_pin) + np.triu(dqdd_pin, 1).T
    ours = robot.inverse_dynamics_derivatives(q, qd, qdd)
    assert set(ours) == {"dq", "dqd", "dqdd"} and all(v.shape == (n, n) for v in ours.values())
    assert close(ours["dq"], dq_pin), np.max(np.abs(ours["dq"] - dq_pin))
    assert close(ours["dqd"], dqd_pin + np.diag(damping)), np.max(np.abs(ours["dqd"] - dqd_pin - np.diag(damping)))
    assert close(ours["dqdd"], dqdd_pin)


@pytest.mark.parametrize("seed", range(N_ROBOTS))
def test_forward_dynamics_derivatives_match_pinocchio(seed: int) -> None:
    """∂q̈/∂q, ∂q̈/∂q̇ and ∂q̈/∂τ against Pinocchio's analytic computeABADerivatives, which takes
    the joint torque τ − D·q̇ (D the damping): ∂q̈/∂q̇ = ∂ABA/∂v − ∂ABA/∂τ·D."""
    rng = np.random.default_rng(20_000 + seed)
    desc = random_robot(rng)
    robot = aaria.Robot.from_json(desc)
    model = pinocchio_model(desc)
    data = model.createData()
    n = robot.dof
    damping = np.diag([j["damping"] for j in desc["joints"]])
    q, qd, tau = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-10, 10, n)
    dq_pin, dv_pin, dtau_pin = (np.array(x) for x in pin.computeABADerivatives(model, data, q, qd, tau - damping @ qd))
    ours = robot.forward_dynamics_derivatives(q, qd, tau)
    assert set(ours) == {"dq", "dqd", "dtau"} and all(v.shape == (n, n) for v in ours.values())
    assert close(ours["dq"], dq_pin), np.max(np.abs(ours["dq"] - dq_pin))
    assert close(ours["dqd"], dv_pin - dtau_pin @ damping), np.max(np.abs(ours["dqd"] - dv_pin + dtau_pin @ damping))
    assert close(ours["dtau"], dtau_pin)


def test_the_derivatives_are_batched_like_the_other_methods() -> None:
    rng = np.random.default_rng(5)
    robot = aaria.Robot.from_json(random_robot(rng))
    n = robot.dof
    q, qd, qdd = (rng.uniform(-1, 1, (7, n)) for _ in range(3))
    for method in (robot.inverse_dynamics_derivatives, robot.forward_dynamics_derivatives):
        batch = method(q, qd, qdd)
        assert all(v.shape == (7, n, n) and v.flags.c_contiguous for v in batch.values())
        for r in range(7):
            row = method(q[r], qd[r], qdd[r])
            for name, value in row.items():
                np.testing.assert_array_equal(batch[name][r], value)


def test_batch_equals_rows() -> None:
    rng = np.random.default_rng(7)
    robot = aaria.Robot.from_json(random_robot(rng, dof=6))
    batch = 257
    q, qd, tau = (rng.uniform(-2, 2, (batch, 6)) for _ in range(3))
    qdd = robot.forward_dynamics(q, qd, tau)
    assert qdd.shape == (batch, 6) and qdd.dtype == np.float64
    # The batch runs four rows at a time in SIMD lanes; it equals the scalar path up to rounding.
    for r in (0, 100, 256):
        np.testing.assert_allclose(qdd[r], robot.forward_dynamics(q[r], qd[r], tau[r]), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(robot.inverse_dynamics(q, qd, qdd), tau, rtol=1e-9, atol=1e-9)
    assert robot.mass_matrix(q).shape == (batch, 6, 6)
    assert robot.forward_kinematics(q).shape == (batch, 6, 4, 4)


# Pinocchio's dynamic parameters per joint: m, mc, then Ixx, Ixy, Iyy, Ixz, Iyz, Izz (about the
# joint frame's origin); Aaria's order is m, mc, Ixx, Ixy, Ixz, Iyy, Iyz, Izz.
PIN_ORDER = [0, 1, 2, 3, 4, 5, 7, 6, 8, 9]


@pytest.mark.parametrize("seed", range(30))
def test_regressor_matches_pinocchio_column_by_column(seed: int) -> None:
    rng = np.random.default_rng(1000 + seed)
    desc = random_robot(rng)
    robot = aaria.Robot.from_json(desc)
    model = pinocchio_model(desc)
    data = model.createData()
    n = robot.dof
    q, qd, qdd = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-5, 5, n)
    ours = robot.regressor(q, qd, qdd)
    theirs = np.atleast_2d(pin.computeJointTorqueRegressor(model, data, q, qd, qdd))
    assert ours.shape == theirs.shape == (n, 10 * n)
    perm = np.concatenate([10 * b + np.array(PIN_ORDER) for b in range(n)])
    assert close(ours[:, perm], theirs)
    params = robot.inertial_parameters()
    pin_params = np.concatenate([model.inertias[b + 1].toDynamicParameters() for b in range(n)])
    assert close(params[perm], pin_params)
    assert close(ours @ params, pin.rnea(model, data, q, qd, qdd))
