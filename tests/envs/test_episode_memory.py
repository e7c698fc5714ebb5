"""The episode memory of the observation (``history.*``, ``mean.*``, ``rms.*``) and Aaria-v1: the
entries are what the instant parts showed, oldest first, and their running mean and root mean
square; v0 is kept as it was; SB3 sees the identification infos."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import aaria

MEMORY = {"parts": ["q", "qd", "effort", "imu"], "history": {"steps": 4, "parts": ["effort", "q"]}, "statistics": ["q", "imu"]}


def rollout(env: gym.Env, steps: int, seed: int = 3) -> list[np.ndarray]:
    """Observations from the reset on, under random excitation with the estimates at the middle."""
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    seen = [obs]
    for _ in range(steps):
        action = np.zeros(env.action_space.shape, np.float32)
        action[:6] = rng.uniform(-1, 1, 6)
        obs, *_ = env.step(action)
        seen.append(obs)
    return seen


def test_history_is_the_last_samples_oldest_first_with_zeros_before_the_start() -> None:
    env = gym.make("Aaria-v0", observation=MEMORY).unwrapped
    layout = env.layout
    seen = rollout(env, 6)
    part = {name: np.array([o[slice(*layout[name])] for o in seen]) for name in ("q", "effort")}
    for t, obs in enumerate(seen):
        for name in ("q", "effort"):
            history = obs[slice(*layout[f"history.{name}"])].reshape(4, 6)
            for k in range(4):
                past = t - 3 + k
                expected = part[name][past] if past >= 0 else np.zeros(6)
                np.testing.assert_array_equal(history[k], expected, err_msg=f"{name} t={t} row={k}")


def test_statistics_are_the_running_mean_and_rms_of_every_sample() -> None:
    env = gym.make("Aaria-v0", observation=MEMORY).unwrapped
    layout = env.layout
    seen = np.array(rollout(env, 40))
    for name in ("q", "imu"):
        values = seen[:, slice(*layout[name])].astype(np.float64)
        for t in (0, 1, 17, 40):
            mean = seen[t, slice(*layout[f"mean.{name}"])]
            rms = seen[t, slice(*layout[f"rms.{name}"])]
            np.testing.assert_allclose(mean, values[: t + 1].mean(0), rtol=1e-5, atol=1e-5)
            np.testing.assert_allclose(rms, np.sqrt((values[: t + 1] ** 2).mean(0)), rtol=1e-5, atol=1e-5)
    assert np.abs(seen[-1, slice(*layout["rms.imu"])]).max() > 5.0, "the accelerometers feel gravity"


def test_memory_restarts_at_every_reset() -> None:
    env = gym.make("Aaria-v0", observation=MEMORY).unwrapped
    rollout(env, 10, seed=1)
    first = rollout(env, 0, seed=1)[0]
    fresh = gym.make("Aaria-v0", observation=MEMORY).unwrapped.reset(seed=1)[0]
    np.testing.assert_array_equal(first, fresh)


def test_v1_observes_the_statistics_and_v0_is_unchanged() -> None:
    v0 = gym.make("Aaria-v0").unwrapped
    v1 = gym.make("Aaria-v1").unwrapped
    assert v0.observation_space.shape == (111,) and not any("." in name for name in v0.layout)
    stats = ["q", "qd", "effort", "tool", "imu"]
    assert [n for n in v1.layout if "." in n] == [f"mean.{p}" for p in stats] + [f"rms.{p}" for p in stats]
    assert v1.observation_space.shape == (111 + 2 * (6 + 6 + 6 + 3 + 72),)
    assert v1.action_space == v0.action_space
    start, end = v1.layout["rms.imu"]
    assert (v1.observation_space.low[start:end] == 0).all()


def test_observation_list_keeps_the_spec_memory_and_a_dict_replaces_it() -> None:
    kept = gym.make("Aaria-v1", observation=["q", "mask"]).unwrapped.layout
    assert list(kept)[:2] == ["q", "mask"] and "mean.imu" in kept
    replaced = gym.make("Aaria-v1", observation={"parts": ["q"], "history": {"steps": 2, "parts": ["qd"]}}).unwrapped.layout
    assert list(replaced) == ["q", "history.qd"] and replaced["history.qd"] == (6, 18)


@pytest.mark.parametrize(
    ("observation", "path"),
    [
        ({"history": {"steps": 0, "parts": ["q"]}}, "observation.history.steps"),
        ({"history": {"steps": 3, "parts": ["mask"]}}, "observation.history.parts[0]"),
        ({"statistics": ["q", "target"]}, "observation.statistics[1]"),
        ({"statistics": ["q"], "memory": 3}, "observation.memory"),
    ],
)
def test_bad_memory_is_a_spec_error_naming_the_field(observation: dict, path: str) -> None:
    with pytest.raises(aaria.SpecError, match=path.replace("[", r"\[").replace("]", r"\]")):
        gym.make("Aaria-v0", observation=observation)


def test_sb3_infos_carry_the_estimate_error_to_vec_monitor() -> None:
    from stable_baselines3.common.vec_env import VecMonitor

    import aaria.sb3

    venv = VecMonitor(aaria.sb3.make_vec_env("Aaria-v1", n_envs=2, seed=0, monitor=False), info_keywords=("estimate_error",))
    venv.reset()
    steps = gym.spec("Aaria-v1").max_episode_steps or 0
    action = np.zeros((2, 19), np.float32)
    action[:, 6:] = 0.5
    for t in range(steps):
        _, _, dones, infos = venv.step(action)
        assert {"estimate_error", "reward_estimate", "reward_ctrl", "TimeLimit.truncated"} <= set(infos[0])
        assert infos[1]["estimate_error"] == pytest.approx(-infos[1]["reward_estimate"])
        assert dones.all() == (t == steps - 1)
    episode = infos[0]["episode"]
    assert episode["estimate_error"] == pytest.approx(infos[0]["estimate_error"]) and episode["estimate_error"] > 0
