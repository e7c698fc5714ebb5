"""The rest of the conformance checklist of the Gymnasium contract reference (items 2, 5, 8-15,
18, 20, 21): determinism, types, fresh memory, truncation step, closing, vector
attributes, NEXT_STEP and DISABLED semantics, and Gymnasium's vector wrappers."""

from __future__ import annotations

import subprocess
import sys
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space
from gymnasium.wrappers import vector as vw

import aaria

ENV_ID = "AariaReach-v0"
STEPS = gym.spec(ENV_ID).max_episode_steps or 0


def test_reset_is_deterministic_per_seed_and_seeds_differ() -> None:
    env = gym.make(ENV_ID)
    for seed in (0, 1, 2):
        a, info_a = env.reset(seed=seed)
        b, info_b = env.reset(seed=seed)
        np.testing.assert_array_equal(a, b)
        assert info_a["robot"] == info_b["robot"]
    assert env.reset(seed=0)[1]["robot"] != env.reset(seed=1)[1]["robot"]


def test_step_types_fresh_memory_and_truncation_on_the_last_step() -> None:
    env = gym.make(ENV_ID)
    obs, info = env.reset(seed=4)
    zeros = np.zeros(6, np.float32)
    for t in range(1, STEPS + 1):
        result = env.step(zeros)
        assert len(result) == 5
        new_obs, reward, terminated, truncated, new_info = result
        assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
        assert not np.shares_memory(new_obs, obs)
        for key, value in new_info.items():
            if isinstance(value, np.ndarray):
                assert not np.shares_memory(value, info[key]), key
        assert truncated == (t == STEPS), t
        obs, info = new_obs, new_info


def test_close_twice_and_with_statement() -> None:
    env = gym.make(ENV_ID)
    env.close()
    env.close()
    with gym.make_vec(ENV_ID, num_envs=2) as venv:
        venv.reset(seed=0)
    venv.close()


def test_vector_attributes_and_output_types() -> None:
    n = 3
    venv = gym.make_vec(ENV_ID, num_envs=n)
    assert isinstance(venv, aaria.AariaVectorEnv)
    assert isinstance(gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point"), aaria.AariaVectorEnv)
    assert isinstance(gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="sync"), gym.vector.SyncVectorEnv)
    assert venv.num_envs == n
    assert venv.observation_space == batch_space(venv.single_observation_space, n)
    assert venv.action_space == batch_space(venv.single_action_space, n)
    assert isinstance(venv.metadata["autoreset_mode"], AutoresetMode)
    obs, infos = venv.reset(seed=0)
    assert obs.shape == (n, venv.single_observation_space.shape[0]) and obs.dtype == np.float32
    obs2, reward, terminated, truncated, infos = venv.step(np.zeros((n, 6), np.float32))
    assert reward.shape == (n,) and np.issubdtype(reward.dtype, np.floating)
    assert terminated.dtype == np.bool_ and truncated.dtype == np.bool_ and terminated.shape == (n,)
    assert not np.shares_memory(obs, obs2)
    for key in infos:
        if not key.startswith("_"):
            assert f"_{key}" in infos and infos[f"_{key}"].shape == (n,)


def test_next_step_ignores_the_action_and_gives_zero_reward_after_an_end() -> None:
    venv = gym.make_vec(ENV_ID, num_envs=2)
    venv.reset(seed=1)
    ones = np.ones((2, 6), np.float32)
    for _ in range(STEPS):
        *_, truncated, _ = venv.step(ones)
    assert truncated.all()
    obs, reward, terminated, truncated, _ = venv.step(ones)
    assert (reward == 0).all() and not terminated.any() and not truncated.any()
    assert venv.single_observation_space.contains(obs[0])


def test_disabled_partial_reset_and_bad_masks() -> None:
    venv = aaria.AariaVectorEnv(num_envs=2, autoreset_mode="Disabled")
    venv.reset(seed=1)
    obs, *_ = venv.step(np.full((2, 6), 0.5, np.float32))
    options = {"reset_mask": np.array([True, False])}
    after, _ = venv.reset(options=options)
    np.testing.assert_array_equal(after[1], obs[1])
    assert not np.array_equal(after[0], obs[0])
    assert list(options) == ["reset_mask"] and options["reset_mask"].tolist() == [True, False]
    for bad in (np.array([1, 0]), np.array([True]), np.array([False, False])):
        with pytest.raises(aaria.ArgumentError):
            venv.reset(options={"reset_mask": bad})


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP, AutoresetMode.DISABLED])
def test_gymnasium_vector_wrappers_run_in_every_mode(mode: AutoresetMode) -> None:
    venv: gym.vector.VectorEnv = aaria.AariaVectorEnv(num_envs=2, autoreset_mode=mode)
    venv = vw.ClipAction(vw.RescaleAction(vw.NormalizeReward(vw.RecordEpisodeStatistics(venv)), min_action=np.float32(-2), max_action=np.float32(2)))
    if mode == AutoresetMode.NEXT_STEP:
        venv = vw.NormalizeObservation(venv)
    venv.reset(seed=0)
    episode_lengths = []
    for _ in range(STEPS):
        *_, infos = venv.step(np.zeros((2, 6), np.float32))
        if "episode" in infos:
            episode_lengths.extend(infos["episode"]["l"][infos["_episode"]].tolist())
    assert episode_lengths == [STEPS, STEPS]


def test_module_prefix_id_works_in_a_fresh_interpreter() -> None:
    """Item 2: gym.make("aaria:Aaria-v0") imports aaria itself; nothing registered beforehand."""
    code = (
        "import gymnasium as gym\n"
        "assert 'Aaria-v0' not in gym.registry\n"
        "env = gym.make('aaria:Aaria-v0')\n"
        "venv = gym.make_vec('aaria:AariaReach-v0', num_envs=2)\n"
        "print(env.reset(seed=0)[0].shape[0], type(venv).__name__)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    size, kind = out.stdout.split()
    assert int(size) == gym.make("Aaria-v0").observation_space.shape[0]
    assert kind == "AariaVectorEnv"


@pytest.mark.parametrize("extra", [{"wrappers": [gym.wrappers.ClipAction]}, {"vector_kwargs": {"copy": False}}])
def test_vector_entry_point_refuses_wrappers_and_vector_kwargs(extra: dict[str, Any]) -> None:
    """Item 13: Gymnasium refuses these for the vector entry point; nothing of ours relies on them."""
    with pytest.raises(gym.error.Error):
        gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", **extra)
