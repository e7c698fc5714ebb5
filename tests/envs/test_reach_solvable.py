"""AariaReach-v0 can be solved: a damped-least-squares controller built only from the episode's
labels (the robot JSON) and the observation brings the tool close to the target. This checks that
observation, action (motion control: position targets over each joint's range) and labels agree
with each other and with the kinematics."""

from __future__ import annotations

import json

import gymnasium
import numpy as np

import aaria
from aaria.envs import AariaEnv


def jacobian(robot: aaria.Robot, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    tool = robot.tool_pose(q)[:3, 3]
    qs = q + h * np.eye(len(q))
    return (robot.tool_pose(qs)[:, :3, 3] - tool).T / h


def target_ranges(robot_json: str, action: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """Joint target range of every dof: the limits within ± the spec's action range."""
    lo, hi = [], []
    for joint in json.loads(robot_json)["joints"]:
        if joint["type"] == "fixed":
            continue
        half = action["prismatic_range"] if joint["type"] == "prismatic" else action["revolute_range"]
        limits = joint.get("limits", [-np.inf, np.inf])
        lo.append(max(limits[0], -half))
        hi.append(min(limits[1], half))
    return np.array(lo), np.array(hi)


def test_damped_least_squares_control_reaches_the_target() -> None:
    env = AariaEnv()
    action_config = aaria.load_spec("aaria-reach-v0")["action"]
    start, end = [], []
    for seed in range(20_000, 20_008):
        obs, info = env.reset(seed=seed)
        robot = aaria.Robot.from_json(info["robot"])
        n, target = robot.dof, info["target"]
        lo, hi = target_ranges(info["robot"], action_config)
        tool_slice, target_slice = slice(*env.layout["tool"]), slice(*env.layout["target"])
        np.testing.assert_allclose(obs[target_slice], target, atol=1e-6)
        start.append(np.linalg.norm(obs[tool_slice] - target))
        q_goal = obs[:n].astype(float)
        for _ in range(gymnasium.spec("AariaReach-v0").max_episode_steps or 0):
            q = obs[:n].astype(float)
            np.testing.assert_allclose(obs[tool_slice], robot.tool_pose(q)[:3, 3], atol=1e-5)
            j = jacobian(robot, q_goal)
            error = target - robot.tool_pose(q_goal)[:3, 3]
            step = j.T @ np.linalg.solve(j @ j.T + 0.05**2 * np.eye(3), error)
            q_goal = np.clip(q_goal + np.clip(step, -0.1, 0.1), lo, hi)
            action = np.zeros(6, np.float32)
            action[:n] = 2.0 * (q_goal - lo) / (hi - lo) - 1.0
            obs, *_ = env.step(action)
        end.append(np.linalg.norm(obs[tool_slice] - target))
    assert np.mean(end) < 0.1 * np.mean(start), (np.mean(start), np.mean(end))
