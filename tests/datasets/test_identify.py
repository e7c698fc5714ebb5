"""Least squares on the regressor's base parameters (aaria.identify), checked against Pinocchio's
joint-torque regressor, exact torques and the drawn truth; and the Panda identification example
at a small size."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import aaria
from aaria import identify

REPO = Path(__file__).resolve().parents[2]
PANDA_RANDOMISE = {"mass": 0.1, "inertia": 0.1, "com": 0.01, "payload": {"mass": {"uniform": [0.0, 3.0]}, "com": [0.0, 0.0, 0.05]}}


def states(n: int, dof: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    q, qd, qdd = np.random.default_rng(seed).standard_normal((3, n, dof))
    return q, qd, qdd


def pinocchio_rank(robot: aaria.Robot, n: int = 200) -> int:
    """Rank of Pinocchio's joint-torque regressor of the same robot (its own parameter order)."""
    model = pin.buildModelFromXML(robot.to_urdf())
    data = model.createData()

    def configuration(q: np.ndarray) -> np.ndarray:  # a continuous joint is (cos, sin) in Pinocchio
        out = pin.neutral(model)
        for value, joint in zip(q, list(model.joints)[1:]):
            out[joint.idx_q : joint.idx_q + joint.nq] = (np.cos(value), np.sin(value)) if joint.nq == 2 else value
        return out

    rows = [pin.computeJointTorqueRegressor(model, data, configuration(q), qd, qdd).copy() for q, qd, qdd in zip(*states(n, robot.dof, 1))]
    w = np.vstack(rows)
    s = np.linalg.svd(w, compute_uv=False)
    return int((s > 1e-9 * s[0]).sum())


@pytest.mark.parametrize("robot", [aaria.Robot.preset("panda"), aaria.Robot.preset("ur5"), aaria.Robot.preset("puma560")], ids=["panda", "ur5", "puma560"])
def test_base_parameters_are_those_pinocchio_finds(robot: aaria.Robot) -> None:
    base = identify.base_parameters(robot)
    assert len(base) == pinocchio_rank(robot)
    q, qd, qdd = states(50, robot.dof, 7)
    y, pi = robot.regressor(q, qd, qdd), robot.inertial_parameters()
    np.testing.assert_allclose(base.columns(y) @ base.of(pi), y @ pi, atol=1e-10 * np.abs(y @ pi).max())


def test_random_robots_base_regrouping_is_exact() -> None:
    """aaria-v0 robots (1-6 joints, revolute and prismatic): the base parameters have Pinocchio's
    count, and least squares on exact rigid-body torques returns the true base parameters."""
    spec = aaria.load_spec("aaria-v0")
    for seed in range(10):
        robot = aaria.Robot.sample(spec, seed=seed)
        base = identify.base_parameters(robot)
        assert len(base) == pinocchio_rank(robot), seed
        q, qd, qdd = states(60, robot.dof, seed)
        tau = robot.regressor(q, qd, qdd) @ robot.inertial_parameters()
        beta = identify.least_squares(robot, base, q, qd, qdd, tau)
        truth = base.of(robot.inertial_parameters())
        np.testing.assert_allclose(beta, truth, rtol=1e-7, atol=1e-9 * np.abs(truth).max())


def test_least_squares_needs_enough_states() -> None:
    with pytest.raises(aaria.ArgumentError):
        identify.base_parameters(aaria.Robot.preset("panda"), states=5)


def test_bayesian_least_squares_finds_a_payload_least_squares_cannot() -> None:
    """A Panda's payload mass is no base parameter (it regroups with the links'): ordinary least
    squares cannot give it. With the randomisation's prior the posterior mean does, from noisy
    torques, far better than the prior mean."""
    spec = {"nominal": aaria.presets.preset("panda")["robot"], "randomise": PANDA_RANDOMISE}
    draws = [aaria.Robot.sample(spec, seed=s) for s in range(300)]
    payload = np.array([json.loads(r.to_json())["payload"]["mass"] for r in draws])
    standard = np.array([r.inertial_parameters() for r in draws])
    prior = identify.GaussianPrior.from_draws(standard[:250], payload[:250])
    rng = np.random.default_rng(3)
    errors, prior_errors = [], []
    for robot, truth in zip(draws[250:], payload[250:]):
        q, qd, qdd = states(300, 7, int(rng.integers(1 << 30)))
        tau = robot.inverse_dynamics(q, qd, qdd) + rng.normal(0.0, 0.5, (300, 7))
        _, extra = identify.posterior_mean(robot, prior, q, qd, qdd, tau)
        errors.append(abs(extra[0] - truth))
        prior_errors.append(abs(payload[:250].mean() - truth))
    assert np.mean(errors) < 0.2 * np.mean(prior_errors), (np.mean(errors), np.mean(prior_errors))


def test_the_panda_example_runs_small(tmp_path: Path) -> None:
    sys.path.insert(0, str(REPO / "examples"))
    import panda_id

    robot = {"nominal": panda_id.centred_panda(), "randomise": panda_id.RANDOMISE}
    ds = aaria.datasets.load(aaria.datasets.generate(panda_id.panda_spec(), 50, tmp_path / "d", seed=0, progress=False, robot=robot))
    lines, n_base, payload = panda_id.least_squares_rows(ds, range(40), range(40, 50))
    assert payload.shape == (10,) and np.all(np.isfinite(payload))
    assert n_base == len(identify.base_parameters(aaria.Robot.preset("panda")))
    table = {line.split("|")[1].strip(): line for line in lines if line.startswith("| ")}
    exact = table["least squares, exact signals"]
    assert "0.00 %" in exact, exact
    limits = [np.array(j["limits"]) for j in panda_id.centred_panda()["joints"]]
    assert all(abs(lo + hi) < 1e-12 for lo, hi in limits), "zero in the middle of every range"
    q = np.asarray(ds.clean[:, :, [ds.channel(f"fit.q{k}") for k in range(7)]])
    assert np.all(np.abs(q) <= np.array([hi for _, hi in limits])), "the excitation stays within the joint ranges"


def test_geometric_least_squares_recovers_densities_payload_and_damping() -> None:
    """aaria-v0 robots: knowing the MDH table and the link sections (not the densities, damping or
    payload), least squares on exact torques returns all three; a wrong payload mass in the
    description is not read."""
    spec = aaria.load_spec("aaria-v0")
    for seed in range(6):
        robot = aaria.Robot.sample(spec, seed=seed)
        description = json.loads(robot.to_json())
        q, qd, qdd = states(100, robot.dof, seed)
        tau = robot.inverse_dynamics(q, qd, qdd)
        blind = json.loads(robot.to_json())
        blind["payload"]["mass"] = 99.0
        for joint in blind["joints"]:
            joint["link"]["density"], joint["damping"] = 1.0, 0.0
        got = identify.geometric_least_squares(blind, q, qd, qdd, tau)
        assert got["payload_mass"] == pytest.approx(description["payload"]["mass"], abs=1e-8)
        np.testing.assert_allclose(got["density"], [j["link"]["density"] for j in description["joints"]], rtol=1e-8)
        np.testing.assert_allclose(got["damping"], [j.get("damping", 0.0) for j in description["joints"]], atol=1e-8)


def test_payloads_of_random_robots_by_least_squares_under_realistic_sensing(tmp_path: Path) -> None:
    """The payload example at a small size: robots of aaria-v0 tracking Fourier trajectories;
    least squares knowing the kinematics is near exact on exact signals and, under realistic
    sensing, well within half the prior mean's error (the full run is in
    docs/payload-results.md)."""
    sys.path.insert(0, str(REPO / "examples"))
    import payload_id

    ds = aaria.datasets.load(aaria.datasets.generate(payload_id.payload_spec(), 80, tmp_path / "p", seed=5, progress=False))
    truth = ds.labels["payload_mass"][40:]
    exact = payload_id.least_squares_payloads(ds, range(40, 80), None)
    assert np.nanmean(np.abs(exact - truth)) < 0.01
    window = payload_id.best_window(ds, range(40))
    realistic = np.abs(payload_id.least_squares_payloads(ds, range(40, 80), window) - truth)
    prior = np.abs(ds.labels["payload_mass"][:40].mean() - truth)
    assert np.nanmean(realistic) < 0.5 * prior.mean(), (np.nanmean(realistic), prior.mean())


def test_fit_returns_damping_and_friction_with_the_base_parameters() -> None:
    """Exact torques of aaria-v0 robots with viscous damping and Coulomb friction on every joint:
    the fit gives back both per joint and the base parameters, and predicts other motions."""
    spec = aaria.load_spec("aaria-v0")
    rng = np.random.default_rng(4)
    for seed in range(6):
        robot = aaria.Robot.sample(spec, seed=seed)
        base = identify.base_parameters(robot)
        damping, friction = rng.uniform(0.1, 2.0, (2, robot.dof))
        q, qd, qdd = states(120, robot.dof, seed)
        rigid = robot.regressor(q, qd, qdd) @ robot.inertial_parameters()
        tau = rigid + damping * qd + friction * np.sign(qd)
        every = np.ones(q.shape, bool)  # the synthetic states ignore the joints' limits
        got = identify.fit(robot, q, qd, qdd, tau, base=base, rows=every)
        np.testing.assert_allclose(got.damping, damping, rtol=1e-8)
        np.testing.assert_allclose(got.friction, friction, rtol=1e-8)
        np.testing.assert_allclose(got.beta, base.of(robot.inertial_parameters()), rtol=1e-7, atol=1e-9 * np.abs(got.beta).max())
        q2, qd2, qdd2 = states(30, robot.dof, seed + 100)
        assert got.relative_error(q2, qd2, qdd2, robot.regressor(q2, qd2, qdd2) @ robot.inertial_parameters() + damping * qd2 + friction * np.sign(qd2)) < 1e-9
        rigid_only = identify.fit(robot, q, qd, qdd, tau, base=base, damping=False, friction=False, rows=every)
        assert np.all(rigid_only.damping == 0) and rigid_only.relative_error(q, qd, qdd, tau) > 1e-3


def test_fit_predicts_held_out_torque_of_default_records(tmp_path: Path) -> None:
    """Default aaria-v0 records (exact, float32): fitted on the first half of each episode, the
    second half's torque to 2e-6 of its RMS in the median episode, the joint damping to 0.1 %;
    prismatic joints resting on their ±0.3 m limits are left out."""
    ds = aaria.datasets.load(aaria.datasets.generate("aaria-v0", 40, tmp_path / "d", seed=50_000, progress=False))
    errors = []
    for e, text in enumerate(ds.robots()):
        robot = aaria.Robot.from_json(text)
        n = robot.dof
        q, qd, qdd, tau = (np.asarray(ds.clean[e][:, [ds.channel(f"random.{x}{k}") for k in range(n)]], np.float64) for x in ("q", "qd", "qdd", "tau"))
        free = (ds.labels["joint_type"][e][:n] != 2) | (np.abs(q) < 0.3 - 1e-6)
        rows = free & np.roll(free, 1, axis=0) & np.roll(free, -1, axis=0)
        np.testing.assert_array_equal(identify.away_from_limits(robot, q)[1:-1], rows[1:-1])  # the spec's limits: ±0.3 m
        h = len(q) // 2
        got = identify.fit(robot, q[:h], qd[:h], qdd[:h], tau[:h], friction=False)
        errors.append(got.relative_error(q[h:], qd[h:], qdd[h:], tau[h:], rows[h:]))
        np.testing.assert_allclose(got.damping, ds.labels["damping"][e][:n], rtol=1e-3, atol=1e-3)
    assert np.median(errors) < 2e-6, np.median(errors)


def test_a_smoothing_window_leaves_out_every_joints_equations_around_a_limit_contact() -> None:
    """With `window`, the samples within `window` of a joint's arrival at (or departure from) its
    limit are dropped for every joint (the filter smears the impact into all the coupled
    equations); without, only the touching joint's own and their neighbours are."""

    def limited(seed: int) -> list[bool]:
        joints = json.loads(aaria.Robot.sample("aaria-v0", seed=seed).to_json())["joints"]
        return [j.get("limits") is not None for j in joints if j["type"] != "fixed"]

    seed = next(s for s in range(1000) if any(limited(s)) and not all(limited(s)))
    robot, touching = aaria.Robot.sample("aaria-v0", seed=seed), limited(seed).index(True)
    free = [k for k in range(robot.dof) if k != touching]
    q = np.zeros((100, robot.dof))
    q[40:60, touching] = 0.3  # a prismatic joint rests on its upper limit (±0.3 m) from sample 40 to 59
    plain = identify.away_from_limits(robot, q)
    assert plain[:, free].all() and not plain[39:61, touching].any() and plain[:39, touching].all() and plain[61:, touching].all()
    windowed = identify.away_from_limits(robot, q, window=5)
    dropped = ~windowed.any(axis=1)
    assert dropped[35:45].all() and dropped[55:65].all(), "every joint, both contacts"
    assert windowed[:35].all() and windowed[65:].all() and windowed[45:55][:, free].all(), "nothing else"
