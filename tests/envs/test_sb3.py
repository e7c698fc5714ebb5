"""The SB3 adapter over the native batch (conformance checklist items 4, 22, 23, 24)."""

from __future__ import annotations

import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.env_checker import check_env

import aaria.sb3


@pytest.mark.parametrize("env_id", ["Aaria-v0", "Aaria-v1", "AariaExcite-v0", "AariaActive-v0", "AariaReach-v0"])
def test_sb3_check_env_passes_without_warnings(env_id: str) -> None:
    env = gym.make(env_id)  # (Aaria-v0 warns that v1 exists, as Gymnasium does for an old version)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, warn=True)


def test_terminal_observation_exactly_when_done() -> None:
    env = aaria.sb3.make_vec_env("AariaReach-v0", n_envs=3, seed=2, monitor=False)
    obs = env.reset()
    assert obs.shape == (3, env.observation_space.shape[0])
    zeros = np.zeros((3, env.action_space.shape[0]), np.float32)
    for _ in range(gym.spec("AariaReach-v0").max_episode_steps or 0):
        obs, reward, dones, infos = env.step(zeros)
        assert reward.dtype == np.float32 and dones.dtype == np.bool_
        for i, info in enumerate(infos):
            assert ("terminal_observation" in info) == bool(dones[i])
            assert info["TimeLimit.truncated"] == bool(dones[i])
    assert dones.all(), "the time limit ends every episode on the same step"
    assert not np.array_equal(infos[0]["terminal_observation"], obs[0]), "obs is the next episode's"


def test_ppo_runs_on_the_native_batch_with_no_subprocesses() -> None:
    env = aaria.sb3.make_vec_env("AariaReach-v0", n_envs=4, seed=0)
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=128, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=512)
    actions, _ = model.predict(env.reset(), deterministic=True)
    assert actions.shape == (4, 6)


def test_a_gymnasium_vector_env_is_refused_by_sb3() -> None:
    with pytest.raises(ValueError):
        PPO("MlpPolicy", gym.make_vec("AariaReach-v0", num_envs=2))


def test_sac_stores_the_terminal_observation_as_next_obs_at_done_rows() -> None:
    """Checklist item 23: off-policy learning bootstraps from the terminal observation, not from
    the next episode's first one."""
    env = aaria.sb3.make_vec_env("AariaReach-v0", n_envs=2, seed=3, monitor=False)
    terminal: list[np.ndarray] = []
    step_wait = env.step_wait

    def recording_step_wait() -> Any:
        result = step_wait()
        for done, info in zip(result[2], result[3]):
            if done:
                terminal.append(info["terminal_observation"].copy())
        return result

    env.step_wait = recording_step_wait  # type: ignore[method-assign]
    model = SAC("MlpPolicy", env, learning_starts=100, batch_size=64, buffer_size=1_000, seed=0, device="cpu")
    model.learn(total_timesteps=500)
    buffer = model.replay_buffer
    rows = np.argwhere(buffer.dones[: buffer.pos] > 0)
    assert len(rows) == len(terminal) == 2, "500 steps on two envs: one 200-step episode ends on each"
    stored = [buffer.next_observations[pos, i] for pos, i in rows]
    for got, want in zip(stored, terminal):
        np.testing.assert_array_equal(got, want)
    first_obs_of_next = buffer.observations[rows[0][0] + 1, rows[0][1]]
    assert not np.array_equal(stored[0], first_obs_of_next)


def test_make_vec_env_keeps_torch_to_one_thread_unless_told() -> None:
    import torch

    before = torch.get_num_threads()
    try:
        torch.set_num_threads(2)
        aaria.sb3.make_vec_env("AariaReach-v0", n_envs=2, torch_threads=None).close()
        assert torch.get_num_threads() == 2
        aaria.sb3.make_vec_env("AariaReach-v0", n_envs=2).close()
        assert torch.get_num_threads() == 1
        with pytest.raises(aaria.ArgumentError, match="torch_threads"):
            aaria.sb3.make_vec_env("AariaReach-v0", n_envs=2, torch_threads=0)
    finally:
        torch.set_num_threads(before)
