"""AariaExcite-v0 and aaria.leaderboards.excite: the estimator's parameters are the robot's (checked through
``Robot.regressor`` and ``Robot.inverse_dynamics``), its error is the documented measure,
excitation matters, the baselines do what they say, and the physically consistent estimate is
consistent."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

import aaria
import aaria.leaderboards.excite as ex


def run(policy: ex.Policy, seed: int, steps: int) -> tuple[dict, dict]:
    env = gym.make("AariaExcite-v0").unwrapped
    obs, labels = env.reset(seed=seed)
    for _ in range(steps):
        obs, _, _, _, info = env.step(policy(obs[None, :])[0])
    return env.estimator(), {**labels, **info}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_parameters_are_the_robots_and_predict_its_efforts(seed: int) -> None:
    est, info = run(ex.random_policy(seed), seed, 3)
    robot = aaria.Robot.from_json(info["robot"])
    nb = est["n_bodies"]
    np.testing.assert_allclose(est["truth"][: 10 * nb], robot.inertial_parameters(), rtol=1e-12, atol=1e-15)
    damping = [j.get("damping", 0.0) for j in json.loads(info["robot"])["joints"]]
    np.testing.assert_allclose(est["truth"][10 * nb :], damping)
    rng = np.random.default_rng(seed)
    q, qd, qdd = (rng.uniform(-1, 1, robot.dof) for _ in range(3))
    rows = np.hstack([robot.regressor(q, qd, qdd), np.diag(qd)])
    expected = robot.inverse_dynamics(q, qd, qdd)  # actuator efforts, damping included
    np.testing.assert_allclose(rows @ est["truth"], expected, rtol=1e-9, atol=1e-9)


def test_the_error_is_the_documented_measure_and_rewards_sum_to_its_log_reduction() -> None:
    env = gym.make("AariaExcite-v0").unwrapped
    _, info = env.reset(seed=4)
    start = env.estimator()
    assert start["samples"] == 0 and start["error"] == info["estimate_error"]
    assert ex.effort_error(start["prior_mean"], start) == pytest.approx(start["error"], rel=1e-9)
    assert ex.effort_error(start["truth"], start) == 0.0
    np.testing.assert_array_equal(start["estimate"], start["prior_mean"])
    total, policy = 0.0, ex.random_policy(4)
    obs = None
    for _ in range(50):
        obs, _, _, _, step_info = env.step(policy(np.zeros((1, 1)))[0])
        total += step_info["reward_estimate"]
    now = env.estimator()
    assert now["samples"] == 50 and ex.effort_error(now["estimate"], now) == pytest.approx(now["error"], rel=1e-9)
    assert total == pytest.approx(np.log(start["error"] / now["error"]), rel=1e-9)
    info_part = obs[slice(*env.layout["information"])]
    assert (info_part >= 0).all() and info_part.max() > 1.0


def test_excitation_matters_and_the_baselines_do_what_they_say() -> None:
    zero = ex.score(ex.zero_policy, episodes=16)
    random = ex.score(ex.random_policy(), episodes=16)
    fourier = ex.FourierExcitation()
    assert np.all(zero["effort"] == 0.0) and random["effort"].mean() == pytest.approx(1 / 3, abs=0.02)
    assert (random["error"] < zero["error"]).mean() > 0.9, "exciting the robot identifies it better than letting it fall"
    assert (random["error"] < random["start_error"]).all()
    signal = np.array([fourier(np.zeros((1, 1)))[0] for _ in range(400)])
    np.testing.assert_allclose(np.abs(signal).max(axis=0), 1.0, atol=0.02)
    np.testing.assert_allclose(signal[:200], signal[200:], atol=1e-5)  # periodic over the 2 s episode
    fourier.reset()
    np.testing.assert_array_equal(fourier(np.zeros((1, 1))), signal[:1])


def test_consistency_is_the_pseudo_inertia_and_the_projection_is_consistent() -> None:
    est, _ = run(ex.random_policy(5), 5, 20)
    nb = est["n_bodies"]
    assert ex.is_consistent(est["truth"], nb) and ex.is_consistent(est["prior_mean"], nb)
    negative_mass = est["truth"].copy()
    negative_mass[0] = -1.0
    assert not ex.is_consistent(negative_mass, nb)
    thin = est["truth"].copy()  # Ixx > Iyy + Izz about the COM breaks the triangle inequality
    thin[4] += 10 * (thin[7] + thin[9])
    assert not ex.is_consistent(thin, nb)
    projected = ex.consistent_estimate(est)
    assert ex.is_consistent(projected, nb) or np.linalg.eigvalsh(ex.pseudo_inertia(projected[:10]))[0] > -1e-12
    a = est["information"]

    def cost(theta: np.ndarray) -> float:
        d = theta - est["estimate"]
        return float(d @ a @ d)

    assert cost(projected) <= cost(est["prior_mean"])
    exact = dict(est, estimate=est["truth"])  # an already consistent estimate is kept
    assert ex.effort_error(ex.consistent_estimate(exact), exact) < 1e-3


def test_score_refuses_an_id_without_the_excitation_task() -> None:
    with pytest.raises(aaria.ArgumentError, match="not an excitation id"):
        ex.score(ex.random_policy(), env_id="AariaReach-v0", episodes=1)
