"""Observation parts chosen at make time: spaces, layout and values follow the choice; bad names
are refused with the field's path."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import aaria
import aaria.sb3


def test_imu_only_observation_has_exactly_the_chosen_slices() -> None:
    full = gym.make("Aaria-v0").unwrapped
    imu_only = gym.make("Aaria-v0", observation=["imu_mask", "mask", "imu"]).unwrapped
    assert list(imu_only.layout) == ["mask", "imu", "imu_mask"]
    size = sum(end - start for start, end in imu_only.layout.values())
    assert imu_only.observation_space.shape == (size,)
    obs_full, _ = full.reset(seed=3)
    obs_imu, _ = imu_only.reset(seed=3)
    for name, (start, end) in imu_only.layout.items():
        full_start, full_end = full.layout[name]
        np.testing.assert_array_equal(obs_imu[start:end], obs_full[full_start:full_end], err_msg=name)
    assert imu_only.observation_space.contains(obs_imu)
    action = np.full(imu_only.action_space.shape, 0.3, np.float32)
    np.testing.assert_array_equal(imu_only.step(action)[0][slice(*imu_only.layout["imu"])], full.step(action)[0][slice(*full.layout["imu"])])


def test_vector_env_and_sb3_take_the_parts_too() -> None:
    venv = gym.make_vec("AariaReach-v0", num_envs=3, observation=["q", "qdd"])
    assert venv.single_observation_space.shape == (12,)
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (3, 12)
    sb3_env = aaria.sb3.make_vec_env("AariaReach-v0", n_envs=2, observation=["tool", "target"])
    assert sb3_env.observation_space.shape == (6,)


@pytest.mark.parametrize(("parts", "path"), [(["q", "joints"], "observation.parts[1]"), (["target"], "observation.parts[0]"), ([], "observation.parts")])
def test_bad_parts_raise_spec_errors_with_the_path(parts: list[str], path: str) -> None:
    with pytest.raises(aaria.SpecError) as info:
        gym.make("Aaria-v0", observation=parts)
    assert info.value.path == path


def test_a_bare_string_is_not_a_list_of_parts() -> None:
    with pytest.raises(aaria.ArgumentError):
        gym.make("Aaria-v0", observation="imu")
