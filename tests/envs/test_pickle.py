"""Robots, IMUs and environments pickle and deepcopy to their exact state: stepping a copy gives
the same bytes as stepping the original."""

from __future__ import annotations

import copy
import json
import pickle
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import aaria
from aaria.specs import spec_text


def roundtrips(obj: Any) -> list[Any]:
    return [pickle.loads(pickle.dumps(obj)), copy.deepcopy(obj)]


def test_robot_pickles_to_the_same_robot(rng: np.random.Generator) -> None:
    from conftest import random_robot

    robot = aaria.Robot.from_json(random_robot(rng, dof=5))
    q, qd, tau = rng.normal(size=(3, 5))
    for copied in roundtrips(robot):
        assert copied.to_json() == robot.to_json()
        assert np.array_equal(copied.forward_dynamics(q, qd, tau), robot.forward_dynamics(q, qd, tau))
        assert np.array_equal(copied.mass_matrix(q), robot.mass_matrix(q))


def test_robot_repr_says_what_it_is() -> None:
    robot = aaria.Robot.sample(aaria.spec_path("aaria-v0"), seed=3)
    text = repr(robot)
    assert text.startswith(f"Robot(dof={robot.dof}, joints=") and "kg" in text


@pytest.mark.parametrize("decimation", [1, 4])
def test_imu_continues_its_noise_exactly_after_a_copy(rng: np.random.Generator, decimation: int) -> None:
    imu = aaria.Imu("adis16485", rate_hz=200.0, seed=7, sensor=3, decimation=decimation)
    rate, force = rng.normal(size=(2, 1003, 3))
    imu.measure(rate[:501], force[:501])  # leaves a partial window when decimating
    copies = roundtrips(imu)
    expected = imu.measure(rate[501:], force[501:])
    for copied in copies:
        got = copied.measure(rate[501:], force[501:])
        assert np.array_equal(got[0], expected[0]) and np.array_equal(got[1], expected[1])
    assert "readings=" in repr(imu)


def _actions(space: gym.spaces.Box, steps: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(-1, 1, (steps, *space.shape)).astype(np.float32)


@pytest.mark.parametrize("env_id", ["Aaria-v0", "Aaria-v1", "AariaExcite-v0", "AariaActive-v0", "AariaReach-v0"])
def test_env_copy_steps_to_the_same_bytes(env_id: str) -> None:
    env = gym.make(env_id)
    env.reset(seed=11)
    actions = _actions(env.action_space, 40, 0)
    for a in actions[:25]:
        env.step(a)
    copies = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    ref = [env.step(a)[:4] for a in actions[25:]]
    for copied in copies:
        got = [copied.step(a)[:4] for a in actions[25:]]
        for (o1, r1, t1, u1), (o2, r2, t2, u2) in zip(ref, got):
            assert o1.tobytes() == o2.tobytes() and r1 == r2 and (t1, u1) == (t2, u2)
    # The copy's next episodes are drawn like the original's.
    assert copies[0].reset()[0].tobytes() == env.reset()[0].tobytes()


@pytest.mark.parametrize("mode", ["NextStep", "SameStep"])
def test_vector_env_copy_steps_to_the_same_bytes_across_autoresets(mode: str) -> None:
    venv = aaria.AariaVectorEnv(num_envs=3, spec="aaria-reach-v0", autoreset_mode=mode)
    venv.reset(seed=5)
    actions = _actions(venv.action_space, 260, 1)  # past the 200-step episode: autoreset
    for a in actions[:190]:
        venv.step(a)
    copies = [pickle.loads(pickle.dumps(venv)), copy.deepcopy(venv)]
    ref = [venv.step(a)[:4] for a in actions[190:]]
    for copied in copies:
        for a, (o, r, t, u) in zip(actions[190:], ref):
            o2, r2, t2, u2, _ = copied.step(a)
            assert o.tobytes() == o2.tobytes() and r.tobytes() == r2.tobytes()
            assert np.array_equal(t, t2) and np.array_equal(u, u2)
    assert repr(copies[0]).startswith("AariaVectorEnv(num_envs=3")


def test_a_copy_keeps_an_exact_reset_robot_and_state() -> None:
    env = aaria.AariaEnv(spec="aaria-reach-v0")
    robot = aaria.Robot.sample(aaria.spec_path("aaria-reach-v0"), seed=99)
    q = np.linspace(-0.3, 0.3, robot.dof)
    env.reset(seed=1, options={"robot": robot, "q": q})
    env.step(np.full(6, 0.2, dtype=np.float32))
    copied = pickle.loads(pickle.dumps(env))
    a = np.full(6, -0.4, dtype=np.float32)
    assert env.step(a)[0].tobytes() == copied.step(a)[0].tobytes()
    assert copied._info()["robot"] == robot.to_json()


def test_async_vector_env_with_spawn_runs_aaria_in_subprocesses() -> None:
    envs = gym.make_vec("AariaReach-v0", num_envs=2, vectorization_mode="async", vector_kwargs={"context": "spawn"})
    try:
        obs, _ = envs.reset(seed=3)
        native = aaria.AariaVectorEnv(num_envs=2, spec="aaria-reach-v0")
        native_obs, _ = native.reset(seed=3)
        assert obs.tobytes() == native_obs.tobytes()
        a = _actions(envs.action_space, 5, 2)
        for row in a:
            obs, *_ = envs.step(row)
            native_obs, *_ = native.step(row)
        assert obs.tobytes() == native_obs.tobytes()
    finally:
        envs.close()


def test_an_env_pickle_does_not_grow_with_the_episode() -> None:
    env = gym.make("Aaria-v0")
    env.reset(seed=4)
    actions = _actions(env.action_space, 300, 3)
    env.step(actions[0])
    early = len(pickle.dumps(env))
    for a in actions[1:]:
        env.step(a)
    assert len(pickle.dumps(env)) <= early + 256


def test_a_corrupted_env_state_raises_a_spec_error_naming_the_field() -> None:
    native = aaria._core.Batch(spec_text("aaria-v0"), 2, 0)
    native.step(np.zeros((2, native.action_dim), np.float32))
    restore, (spec, states) = native.__reduce__()
    state = json.loads(states[1])
    state["sim"]["qd"] = state["sim"]["qd"][:-1]
    with pytest.raises(aaria.SpecError, match=r"states\[1\]\.state\.qd"):
        restore(spec, [states[0], json.dumps(state)])
    with pytest.raises(aaria.SpecError, match=r"states\[0\]"):
        restore(spec, ["{}"])
    twin = restore(spec, states)
    assert twin.num_envs == 2
