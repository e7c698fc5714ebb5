"""AariaActive-v0 and aaria.active: the motors between the actions and the joints (against the
closed-form motion of a free joint), the records an episode leaves, the estimator's reward on the
step an episode ends, and an estimator trained on the records that beats the prior's middle."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

import aaria
import aaria.active

pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

import aaria.learn  # noqa: E402

E, W0 = 20.0, 2 * np.pi  # the spec's revolute stall torque (N·m) and no-load speed (rad/s)


def free_joint(damping: float) -> dict:
    """One revolute joint about the vertical axis (gravity exerts no torque on it)."""
    link = {"density": 2700.0, "width": 0.04, "height": 0.04, "radius": 0.02}
    joint = {"type": "revolute", "alpha": 0.0, "a": 0.0, "theta": 0.0, "d": 0.0, "link": link, "damping": damping}
    payload = {"mass": 0.5, "com": [0.0, 0.0, 0.0], "inertia": [[0.0] * 3] * 3}
    return {"gravity": [0.0, 0.0, -9.81], "joints": [joint], "tool": {"alpha": 0.0, "a": 0.3, "theta": 0.0, "d": 0.0}, "payload": payload}


@pytest.mark.parametrize("damping", [0.0, 0.7])
def test_a_motor_drives_a_free_joint_along_its_torque_speed_line(damping: float) -> None:
    robot = free_joint(damping)
    inertia = float(aaria.Robot.from_json(json.dumps(robot)).mass_matrix(np.zeros(1))[0, 0])
    env = gym.make("AariaActive-v0")
    obs, _ = env.reset(seed=0, options={"robot": robot, "q": [0.0], "qd": [0.0]})
    layout = env.unwrapped.layout
    c = E / W0 + damping  # total viscous coefficient, N·m·s/rad
    speed, tau = E / c, inertia / c  # the final speed and the time constant
    for step in range(1, 101):
        obs, reward, *_ = env.step(np.array([1.0, 0, 0, 0, 0, 0], np.float32))
        expected = speed * (1 - np.exp(-step * 0.01 / tau))
        qd = obs[layout["qd"][0]]
        assert qd == pytest.approx(expected, rel=1e-5, abs=1e-6)
        # What the joint receives, over the stall torque: the command less the back-EMF.
        assert obs[layout["effort"][0]] == pytest.approx(1 - qd / W0, rel=1e-5, abs=1e-6)
        assert reward == 0.0
    assert qd == pytest.approx(speed, rel=1e-3), "a free joint ends at the torque-speed line's speed"


def test_the_active_task_needs_the_motors_and_takes_efforts_only() -> None:
    env = gym.make("AariaActive-v0")
    assert env.action_space.shape == (6,)
    spec = aaria.load_spec("aaria-active-v0")
    del spec["excitation"]["no_load_speed"]
    with pytest.raises(aaria.SpecError, match="no_load_speed") as err:
        aaria.AariaActiveEnv(spec=spec)
    assert err.value.path == "excitation.no_load_speed"


def test_a_record_is_the_episode_s_observations_in_channel_order() -> None:
    ds = aaria.active.record(episodes=3, seed=7)
    assert ds.data.shape == (3, 500, 99) and ds.channels[:2] == ["tau0", "tau1"] and ds.channels[-1] == "tool_z"
    env = aaria.AariaActiveEnv()
    layout = aaria.active.RecordLayout(env.layout)
    excite = aaria.active.RandomExcitation([8], 500, env.layout)
    obs, info = env.reset(seed=8)
    rows = []
    for t in range(500):
        obs = env.step(excite(obs[None], t)[0])[0]
        rows.append(obs)
    columns = layout.columns
    np.testing.assert_array_equal(ds.data[1], np.asarray(rows)[:, columns])
    assert ds.labels["payload_mass"][1] == info["parameters"][0]
    assert list(ds.labels["joint_type"][1][: info["dof"]]) == [1 if j["type"] == "revolute" else 2 for j in json.loads(info["robot"])["joints"]]


@pytest.fixture(scope="module")
def estimator() -> aaria.learn.Estimator:
    """An in-context estimator of a few epochs on 1 000 records and 500 new robots an epoch."""
    base = aaria.active.record(episodes=1000, seed=0)
    return aaria.learn.fit(base, list(aaria.active.TARGETS), model="in-context", epochs=3, fresh_robots=500, draw=aaria.active.record, progress=False)


def test_an_estimator_of_the_records_beats_the_prior_s_middle(estimator: aaria.learn.Estimator) -> None:
    errors = aaria.active.record_errors(estimator, aaria.active.record(episodes=300, seed=60_000))
    gain = errors["prior"] - errors["overall"]
    assert gain.mean() > 4 * gain.std(ddof=1) / np.sqrt(gain.size), "robot by robot, more than 4 standard errors better"
    assert errors["overall"].mean() < 0.85 * errors["prior"].mean()


def test_the_reward_of_an_episode_s_end_is_the_estimator_s_gain_on_its_record(estimator: aaria.learn.Estimator) -> None:
    def policy(obs: np.ndarray) -> np.ndarray:
        return np.tanh(3.0 * obs[:, 6:12] + 0.5).astype(np.float32)  # feedback: the record depends on it

    venv = aaria.active.make_vec_env(estimator, n_envs=4, seed=900, monitor=False)
    obs = venv.reset()
    total, ends = np.zeros(4), []
    for _ in range(500):
        obs, reward, done, infos = venv.step(policy(obs))
        total += reward
        ends = infos if done.all() else ends
    assert done.all(), "every episode ends on its 500th step"
    errors = aaria.active.record_errors(estimator, aaria.active.record(episodes=4, seed=900, policy=policy))
    np.testing.assert_allclose(total, errors["prior"] - errors["overall"], rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose([i["estimate_error"] for i in ends], errors["overall"], rtol=1e-5)


def test_a_partial_reset_restarts_only_the_records_it_names(estimator: aaria.learn.Estimator) -> None:
    from gymnasium.vector import AutoresetMode

    venv = aaria.active.ActiveReward(aaria.AariaVectorEnv(num_envs=2, spec="aaria-active-v0", autoreset_mode=AutoresetMode.SAME_STEP), estimator)
    venv.reset(seed=[300, 301])
    zero = np.zeros((2, 6), np.float32)
    for _ in range(100):
        venv.step(zero)
    venv.reset(seed=[400, None], options={"reset_mask": np.array([True, False])})
    ended = {}
    for _ in range(400):
        _, reward, _, truncated, info = venv.step(zero)
        ended = {i: reward[i] for i in np.flatnonzero(truncated)} or ended
    assert list(ended) == [1], "env 1 ends after its 500 steps, env 0 (restarted) 100 steps later"
    errors = aaria.active.record_errors(estimator, aaria.active.record(episodes=1, seed=301, policy=lambda o: np.zeros((len(o), 6), np.float32)))
    assert ended[1] == pytest.approx(errors["prior"][0] - errors["overall"][0], rel=1e-5)


def test_an_estimator_of_another_spec_is_refused_at_once(estimator: aaria.learn.Estimator) -> None:
    from gymnasium.vector import AutoresetMode

    spec = aaria.load_spec("aaria-active-v0")
    spec["simulation"]["duration"] = 2.0
    venv = aaria.AariaVectorEnv(num_envs=2, spec=spec, autoreset_mode=AutoresetMode.SAME_STEP)
    with pytest.raises(aaria.learn.SpecMismatchError, match="trained on records of spec"):
        aaria.active.ActiveReward(venv, estimator)
