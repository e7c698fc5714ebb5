"""The derivatives of the step (`Robot.step_jacobian`) and of a simulation
(`Robot.simulate_sensitivities`): against an RK4 step and its chain rule assembled here from
Pinocchio's analytic ABA derivatives and regressor (every column: state, effort, inertial
parameters, damping), against central differences of `Robot.simulate` under RK4 and Euler, and
the simulated states themselves bit for bit."""

from __future__ import annotations

import copy

import numpy as np
import pinocchio as pin
import pytest
from conftest import random_robot
from test_pinocchio_oracle import pinocchio_model

import aaria

#: Pinocchio's order of a body's ten parameters in Aaria's ([m, m·c, Ixx, Ixy, Ixz, Iyy, Iyz, Izz]).
PINOCCHIO_ORDER = [0, 1, 2, 3, 4, 5, 7, 6, 8, 9]


def pinocchio_rk4(desc: dict, q: np.ndarray, qd: np.ndarray, tau: np.ndarray, h: float, substeps: int) -> tuple[np.ndarray, np.ndarray]:
    """The state after `substeps` RK4 steps of `h` and the Jacobian ``(2n, 14n)`` of the
    step in [q, qd, tau, parameters (Aaria's order), damping], from Pinocchio's ABA, its
    derivatives and its regressor (the chain rule of RK4's stages on the augmented state)."""
    model = pinocchio_model(desc)
    data = model.createData()
    n = model.nv
    b = np.array([j["damping"] for j in desc["joints"]])
    width = 14 * n

    def slope(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        qx, vx = x[:n], x[n:]
        net = tau - b * vx
        a = pin.aba(model, data, qx, vx, net)
        dq, dv, minv = (np.array(m) for m in pin.computeABADerivatives(model, data, qx, vx, net))
        y = np.array(pin.computeJointTorqueRegressor(model, data, qx, vx, a))
        y = y.reshape(n, n, 10)[:, :, np.argsort(PINOCCHIO_ORDER)].reshape(n, 10 * n)
        jac = np.zeros((2 * n, width))
        jac[:n, n : 2 * n] = np.eye(n)
        jac[n:, :n] = dq
        jac[n:, n : 2 * n] = dv - minv @ np.diag(b)
        jac[n:, 2 * n : 3 * n] = minv
        jac[n:, 3 * n : 13 * n] = -minv @ y
        jac[n:, 13 * n :] = -minv @ np.diag(vx)
        return np.concatenate([vx, a]), jac

    def lift(tangent: np.ndarray) -> np.ndarray:
        """The tangents of the whole augmented state: the state's, then the inputs' (constant)."""
        return np.vstack([tangent, np.eye(width)[2 * n :]])

    x = np.concatenate([q, qd])
    s = np.eye(2 * n, width)
    for _ in range(substeps):
        # The stages' tangents: G_i = J_i · (S + c_i·h·G_(i-1)), as the stages' states.
        k1, j1 = slope(x)
        k2, j2 = slope(x + h / 2 * k1)
        g1 = j1 @ lift(s)
        g2 = j2 @ lift(s + h / 2 * g1)
        k3, j3 = slope(x + h / 2 * k2)
        g3 = j3 @ lift(s + h / 2 * g2)
        k4, j4 = slope(x + h * k3)
        g4 = j4 @ lift(s + h * g3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        s = s + h / 6 * (g1 + 2 * g2 + 2 * g3 + g4)
    return x, s


def stacked(jac: dict) -> np.ndarray:
    return np.concatenate([jac[k] for k in ("dq", "dqd", "dtau", "dparameters", "ddamping")], axis=-1)


@pytest.mark.parametrize("seed", range(40))
def test_the_rk4_step_jacobian_matches_one_assembled_from_pinocchio(seed: int) -> None:
    rng = np.random.default_rng(30_000 + seed)
    desc = random_robot(rng)
    robot = aaria.Robot.from_json(desc)
    n = robot.dof
    q, qd, tau = rng.uniform(-1.5, 1.5, n), rng.uniform(-1.5, 1.5, n), rng.uniform(-5, 5, n)
    ours = robot.step_jacobian(q, qd, tau, dt=2e-3, substeps=3)
    x, jac = pinocchio_rk4(desc, q, qd, tau, 2e-3, 3)
    assert np.allclose(np.concatenate([ours["q"], ours["qd"]]), x, rtol=0, atol=1e-12)
    assert not ours["event"]
    got = stacked(ours)
    assert got.shape == jac.shape == (2 * n, 14 * n)
    assert np.all(np.abs(got - jac) <= 1e-9 * (1 + np.abs(jac))), np.max(np.abs(got - jac))


def advanced(desc: dict, q, qd, tau, integrator: str) -> np.ndarray:
    out = aaria.Robot.from_json(desc).simulate(q, qd, tau, 1, dt=2e-3, substeps=3, integrator=integrator)
    return np.concatenate([out["q"][-1], out["qd"][-1]])


def mass_direction(desc: dict, body: int) -> np.ndarray:
    """How the ten standard parameters of `body` move per kg of its mass, COM and inertia about
    the COM held (``[1, c, |c|²·1 − c·cᵀ]`` in Aaria's order)."""
    c = np.array(desc["joints"][body]["com"])
    shift = c @ c * np.eye(3) - np.outer(c, c)
    return np.concatenate([[1.0], c, shift[[0, 0, 0, 1, 1, 2], [0, 1, 2, 1, 2, 2]]])


@pytest.mark.parametrize("integrator", ["rk4", "euler"])
@pytest.mark.parametrize("seed", range(6))
def test_the_step_jacobian_equals_central_differences_of_simulate(seed: int, integrator: str) -> None:
    rng = np.random.default_rng(40_000 + seed)
    desc = random_robot(rng)
    n = len(desc["joints"])
    q, qd, tau = rng.uniform(-1.5, 1.5, n), rng.uniform(-1.5, 1.5, n), rng.uniform(-5, 5, n)
    ours = aaria.Robot.from_json(desc).step_jacobian(q, qd, tau, dt=2e-3, substeps=3, integrator=integrator)
    e = 1e-6
    for name, x in (("dq", q), ("dqd", qd), ("dtau", tau)):
        for j in range(n):
            step = np.eye(n)[j] * e
            args = {"dq": (q, qd, tau), "dqd": (q, qd, tau), "dtau": (q, qd, tau)}[name]
            plus, minus = list(args), list(args)
            index = ["dq", "dqd", "dtau"].index(name)
            plus[index], minus[index] = x + step, x - step
            numeric = (advanced(desc, *plus, integrator) - advanced(desc, *minus, integrator)) / (2 * e)
            assert np.allclose(ours[name][:, j], numeric, rtol=1e-6, atol=1e-6), (name, j)
    body = int(rng.integers(n))
    for what in ("mass", "damping"):
        moved = [copy.deepcopy(desc), copy.deepcopy(desc)]
        for sign, d in zip((1, -1), moved):
            d["joints"][body][what] += sign * e
        numeric = (advanced(moved[0], q, qd, tau, integrator) - advanced(moved[1], q, qd, tau, integrator)) / (2 * e)
        if what == "mass":
            analytic = ours["dparameters"][:, 10 * body : 10 * body + 10] @ mass_direction(desc, body)
        else:
            analytic = ours["ddamping"][:, body]
        assert np.allclose(analytic, numeric, rtol=1e-6, atol=1e-6), what


@pytest.mark.parametrize("integrator", ["rk4", "euler"])
def test_simulate_sensitivities_follow_simulate_and_its_central_differences(integrator: str) -> None:
    rng = np.random.default_rng(7)
    desc = random_robot(rng, dof=4)
    robot = aaria.Robot.from_json(desc)
    q0, qd0 = rng.uniform(-1, 1, 4), rng.uniform(-1, 1, 4)
    tau = rng.uniform(-3, 3, (200, 4))
    out = robot.simulate_sensitivities(q0, qd0, tau, 200, dt=1e-3, substeps=2, integrator=integrator)
    plain = robot.simulate(q0, qd0, tau, 200, dt=1e-3, substeps=2, integrator=integrator)
    for key, value in plain.items():
        assert np.array_equal(out[key], value), key
    assert out["dq0"].shape == (201, 8, 4) and out["dparameters"].shape == (201, 8, 40) and not out["events"].any()
    assert np.array_equal(out["dq0"][0], np.eye(8, 4)) and np.array_equal(out["dqd0"][0], np.eye(8, 4, -4))
    e = 1e-6
    for j in range(4):
        for key, moved in (("dq0", "q0"), ("dqd0", "qd0")):
            start = {"q0": q0, "qd0": qd0}
            plus = {**start, moved: start[moved] + e * np.eye(4)[j]}
            minus = {**start, moved: start[moved] - e * np.eye(4)[j]}
            ends = [robot.simulate(s["q0"], s["qd0"], tau, 200, dt=1e-3, substeps=2, integrator=integrator) for s in (plus, minus)]
            numeric = np.concatenate([(ends[0][k][-1] - ends[1][k][-1]) / (2 * e) for k in ("q", "qd")])
            assert np.allclose(out[key][-1][:, j], numeric, rtol=1e-5, atol=1e-6), (key, j)


def test_events_and_refusals() -> None:
    desc = random_robot(np.random.default_rng(3), dof=2)
    desc["joints"][0]["limits"] = [-0.1, 0.1]
    desc["joints"][0]["type"] = "revolute"
    robot = aaria.Robot.from_json(desc)
    out = robot.simulate_sensitivities([0.09, 0.0], [8.0, 0.0], [0.0, 0.0], 20)
    assert out["events"].any() and not out["events"][0], "the limit's impulse is reported"
    with pytest.raises(aaria.ArgumentError, match="exponential"):
        robot.step_jacobian([0.0, 0.0], [0.0, 0.0], [0.0, 0.0], integrator="exponential")
    with pytest.raises(aaria.ShapeError):
        robot.step_jacobian(np.zeros((3, 2)), np.zeros((2, 2)), np.zeros((3, 2)))
    batch = robot.step_jacobian(np.zeros((3, 2)), np.ones((3, 2)), np.ones((3, 2)))
    single = robot.step_jacobian(np.zeros(2), np.ones(2), np.ones(2))
    assert batch["dparameters"].shape == (3, 4, 20) and batch["event"].shape == (3,)
    assert all(np.array_equal(batch[k][1], single[k]) for k in ("q", "qd", "dq", "dqd", "dtau", "dparameters", "ddamping"))


def test_output_error_recovers_the_values_from_positions_alone_with_either_jacobian() -> None:
    """`aaria.identify.output_error_fit` on noise-free positions of a random aaria-v0 robot, from
    the middle of the spec's ranges: the densities, payload and damping come back, and the
    analytic Jacobian and finite differences reach the same fit."""
    import json

    import aaria.identify

    robot = aaria.Robot.sample("aaria-v0", seed=1)
    truth = json.loads(robot.to_json())
    tau = np.repeat(np.random.default_rng(1).uniform(-3, 3, (12, robot.dof)), 10, axis=0)
    q = robot.simulate(np.zeros(robot.dof), np.zeros(robot.dof), tau, 120, dt=1e-3, substeps=10)["q"]
    start = copy.deepcopy(truth)
    for joint in start["joints"]:
        joint["link"]["density"], joint["damping"] = 4500.0, 0.5
    start["payload"]["mass"] = 1.0
    fits = [aaria.identify.output_error_fit(start, q, tau, dt=1e-3, substeps=10, window=20, jacobian=j) for j in ("analytic", "finite-differences")]
    for fit in fits:
        for got, want in zip(fit.description["joints"], truth["joints"]):
            assert got["link"]["density"] == pytest.approx(want["link"]["density"], rel=1e-4)
            assert got.get("damping", 0.0) == pytest.approx(want.get("damping", 0.0), abs=1e-4)
        assert fit.description["payload"]["mass"] == pytest.approx(truth["payload"]["mass"], abs=1e-4)
        assert fit.residual < 1e-8
    with pytest.raises(aaria.ArgumentError, match="jacobian"):
        aaria.identify.output_error_fit(start, q, tau, dt=1e-3, jacobian="numeric")


@pytest.mark.parametrize("seed", range(20))
def test_the_parameter_derivatives_of_the_dynamics_match_pinocchio(seed: int) -> None:
    """`dparameters` of inverse dynamics is Pinocchio's joint-torque regressor (its parameter
    order mapped), of forward dynamics −M⁻¹·Y at the accelerations the efforts give; `ddamping`
    is diag(q̇) and −M⁻¹·diag(q̇)."""
    rng = np.random.default_rng(50_000 + seed)
    desc = random_robot(rng)
    robot = aaria.Robot.from_json(desc)
    model = pinocchio_model(desc)
    data = model.createData()
    n = robot.dof
    q, qd, tau = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-10, 10, n)
    qdd = robot.forward_dynamics(q, qd, tau)
    y = np.array(pin.computeJointTorqueRegressor(model, data, q, qd, qdd))
    y = y.reshape(n, n, 10)[:, :, np.argsort(PINOCCHIO_ORDER)].reshape(n, 10 * n)
    inverse = robot.inverse_dynamics_derivatives(q, qd, qdd, parameters=True)
    assert np.all(np.abs(inverse["dparameters"] - y) <= 1e-9 * (1 + np.abs(y)))
    assert np.array_equal(inverse["ddamping"], np.diag(qd))
    forward = robot.forward_dynamics_derivatives(q, qd, tau, parameters=True)
    minv = np.linalg.inv(robot.mass_matrix(q))
    assert np.allclose(forward["dparameters"], -minv @ y, rtol=1e-9, atol=1e-9)
    assert np.allclose(forward["ddamping"], -minv @ np.diag(qd), rtol=1e-9, atol=1e-9)
    assert set(robot.forward_dynamics_derivatives(q, qd, tau)) == {"dq", "dqd", "dtau"}, "parameters are asked for"
    batch = robot.forward_dynamics_derivatives(np.tile(q, (3, 1)), np.tile(qd, (3, 1)), np.tile(tau, (3, 1)), parameters=True)
    assert batch["dparameters"].shape == (3, n, 10 * n) and np.array_equal(batch["dparameters"][2], forward["dparameters"])
