"""reset(options=...) sets an exact robot, exact parameters or an exact initial state (ground
truth for identification), and the reward's terms are reported in info as Gymnasium's MuJoCo
environments report them."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

import aaria


def test_options_robot_sets_the_episode_robot() -> None:
    env = gym.make("Aaria-v0")
    robot = aaria.Robot.sample(aaria.spec_path("aaria-v0"), seed=1234)
    for given in (robot, robot.to_json(), json.loads(robot.to_json())):
        _, info = env.reset(seed=0, options={"robot": given})
        assert info["robot"] == robot.to_json() and info["dof"] == robot.dof
    # The labels follow the given robot: its true parameters.
    _, other = env.reset(seed=0)
    assert other["robot"] != robot.to_json()


def test_options_parameters_change_fields_of_the_drawn_robot_and_keep_the_rest() -> None:
    env = aaria.AariaEnv(spec="aaria-v0")
    for seed in range(5, 10):
        _, drawn = env.reset(seed=seed)
        last = drawn["dof"] - 1
        changes = {f"joints[{last}].a": 0.35, "payload.mass": 1.25}
        _, fixed = env.reset(seed=seed, options={"parameters": changes})
        expected = json.loads(drawn["robot"])
        expected["joints"][last]["a"] = 0.35
        expected["payload"]["mass"] = 1.25
        assert json.loads(fixed["robot"]) == expected, "only the given fields change"
        assert fixed["parameters"][0] == 1.25, "the labels are those of the changed robot"
    with pytest.raises(aaria.ArgumentError, match="no field"):
        env.reset(seed=5, options={"parameters": {"jonts[0].a": 0.3}})
    with pytest.raises(aaria.ArgumentError, match="not both"):
        env.reset(options={"robot": {}, "parameters": {}})
    with pytest.raises(aaria.SpecError):
        env.reset(seed=5, options={"parameters": {"payload.mass": -1.0}})


def test_options_initial_state_is_the_first_observation() -> None:
    env = aaria.AariaEnv(spec="aaria-v0", observation=["q", "qd", "mask"])
    robot = aaria.Robot.sample(aaria.spec_path("aaria-v0"), seed=8)
    n = robot.dof
    q, qd = np.linspace(0.2, -0.4, n), np.linspace(-1.0, 1.0, n)
    obs, _ = env.reset(seed=2, options={"robot": robot, "q": q, "qd": qd})
    layout = env.layout
    assert np.array_equal(obs[slice(*layout["q"])][:n], q.astype(np.float32))
    assert np.array_equal(obs[slice(*layout["qd"])][:n], qd.astype(np.float32))
    obs, _ = env.reset(seed=2, options={"robot": robot, "q": q})
    assert not obs[slice(*layout["qd"])].any(), "a missing qd is zeros"
    with pytest.raises(aaria.SpecError, match="expected"):
        env.reset(seed=2, options={"robot": robot, "q": np.zeros(n + 1)})
    with pytest.raises(aaria.ArgumentError, match="unknown keys"):
        env.reset(options={"robto": robot})


def test_an_initial_state_outside_the_joints_limits_or_huge_is_refused_naming_the_entry() -> None:
    """A position past its joint's limit, or a velocity so large that the first step's
    arithmetic overflows, is a SpecError naming the entry; nothing changes (the env steps on)."""
    robot = aaria.Robot.preset("puma560")  # a real arm: every joint has limits
    env = aaria.AariaEnv(spec="aaria-v0", observation=["q", "qd", "mask"], robot=robot)
    limits = np.array([j["limits"] for j in json.loads(robot.to_json())["joints"] if j["type"] != "fixed"])
    assert len(limits) == robot.dof
    env.reset(seed=2)
    beyond = np.zeros(robot.dof)
    beyond[-1] = limits[-1, 1] + 1e-6
    with pytest.raises(aaria.SpecError) as info:
        env.reset(seed=2, options={"q": beyond})
    assert info.value.path.endswith(f"q[{robot.dof - 1}]") and "limits" in str(info.value), info.value
    with pytest.raises(aaria.SpecError, match=r"qd\[0\]"):
        env.reset(seed=2, options={"qd": np.full(robot.dof, -1e308)})
    obs, *_ = env.step(env.action_space.sample() * 0)
    assert np.isfinite(obs).all()


def test_an_exact_initial_state_starts_the_same_motion_as_the_robot_alone() -> None:
    """The given state is the state the physics starts from: from rest at the drawn q of the same
    robot, the episode is the same as one started without options."""
    env = aaria.AariaEnv(spec="aaria-reach-v0", observation=["q", "qd"])
    obs, info = env.reset(seed=4)
    robot = aaria.Robot.from_json(info["robot"])
    n = robot.dof
    # Re-create the very start: same robot, its drawn q (float32 in obs, so take it from a
    # start at that exact value on both sides).
    q0 = obs[slice(*env.layout["q"])][:n].astype(np.float64)
    a = np.full(6, 0.3, dtype=np.float32)
    first, _ = env.reset(seed=4, options={"robot": robot, "q": q0})
    run1 = [env.step(a)[0] for _ in range(20)]
    env.reset(seed=4, options={"robot": info["robot"], "q": q0, "qd": np.zeros(n)})
    run2 = [env.step(a)[0] for _ in range(20)]
    assert all(x.tobytes() == y.tobytes() for x, y in zip(run1, run2))
    assert np.abs(run1[-1] - first).max() > 1e-3, "the robot moved"


def test_vector_env_options_apply_to_the_envs_reset() -> None:
    venv = aaria.AariaVectorEnv(num_envs=3, spec="aaria-v0")
    robot = aaria.Robot.sample(aaria.spec_path("aaria-v0"), seed=77)
    venv.reset(seed=0)
    mask = np.array([False, True, False])
    venv.reset(seed=0, options={"robot": robot, "reset_mask": mask})
    assert venv.labels(1)["robot"] == robot.to_json()
    assert venv.labels(0)["robot"] != robot.to_json()


@pytest.mark.parametrize(("env_id", "task_term"), [("Aaria-v0", "reward_estimate"), ("AariaReach-v0", "reward_dist")])
def test_reward_terms_in_info_sum_to_the_reward(env_id: str, task_term: str) -> None:
    env = gym.make(env_id)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(5):
        _, reward, *_, info = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        assert reward == info[task_term] + info["reward_ctrl"]
        assert info[task_term] < 0 and info["reward_ctrl"] < 0
    if env_id == "Aaria-v0":
        assert info["reward_estimate"] == -info["estimate_error"]


def test_vector_env_reports_reward_terms_with_masks() -> None:
    venv = gym.make_vec("AariaReach-v0", num_envs=4)
    venv.reset(seed=0)
    actions = np.full((4, 6), 0.5, dtype=np.float32)
    _, reward, *_, infos = venv.step(actions)
    assert np.array_equal(reward, infos["reward_dist"] + infos["reward_ctrl"])
    assert infos["_reward_dist"].all() and infos["_reward_ctrl"].dtype == np.bool_
    # The same as the single envs, as make_vec "sync" would aggregate them.
    sync = gym.make_vec("AariaReach-v0", num_envs=4, vectorization_mode="sync")
    sync.reset(seed=0)
    _, _, _, _, sync_infos = sync.step(actions)
    assert np.array_equal(sync_infos["reward_dist"], infos["reward_dist"])
    assert np.array_equal(sync_infos["reward_ctrl"], infos["reward_ctrl"])
