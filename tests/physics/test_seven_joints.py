"""Robots of seven joints (the Panda) in the environments and the datasets: the padded widths
follow the spec (its most joint rows, at least six), the six-joint specs keep theirs, and what a
seven-joint env records is the physical system's trajectory."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from test_trajectory_oracle import TOLERANCE, channel_errors, piecewise_radau

import aaria

#: (observation, action) widths of the shipped ids: every shipped spec has six joint slots.
SHIPPED = {"Aaria-v0": (111, 19), "Aaria-v1": (297, 19), "AariaExcite-v0": (127, 6), "AariaActive-v0": (303, 6), "AariaReach-v0": (198, 6)}
#: The same ids on the Panda: every joint part one slot wider, the estimates 1 + 2·7.
PANDA = {"Aaria-v0": (129, 22), "Aaria-v1": (345, 22), "AariaExcite-v0": (147, 7), "AariaActive-v0": (352, 7), "AariaReach-v0": (230, 7)}
RANDOMISE = {"mass": 0.1, "com": 0.005, "inertia": 0.05, "damping": 0.2, "payload": {"mass": {"uniform": [0.0, 3.0]}}}


@pytest.mark.parametrize("env_id", sorted(SHIPPED))
def test_shipped_widths_are_six_slots(env_id: str) -> None:
    env = gym.make(env_id)
    assert (env.observation_space.shape[0], env.action_space.shape[0]) == SHIPPED[env_id]
    assert env.unwrapped.native.joint_slots == 6


@pytest.mark.parametrize("env_id", sorted(PANDA))
def test_the_panda_in_every_env(env_id: str) -> None:
    env = gym.make(env_id, robot={"preset": "panda", "randomise": RANDOMISE})
    assert (env.observation_space.shape[0], env.action_space.shape[0]) == PANDA[env_id]
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=4)
    layout = env.unwrapped.native.layout()
    if "mask" in layout:
        assert list(obs[slice(*layout["mask"])]) == [1.0] * 7
    assert info["dof"] == 7 and len(json.loads(info["robot"])["joints"]) == 7
    if "parameters" in info:
        assert info["parameters"].shape == (15,) and info["parameters_mask"].all()
    env.action_space.seed(0)
    for _ in range(20):
        obs, reward, *_ = env.step(env.action_space.sample())
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)


def test_the_panda_identification_rewards_its_true_parameters() -> None:
    """The 15 estimates of a 7-slot sysid action are decoded from entries 7..21: the truth
    scores 0, a wrong payload less."""
    env = aaria.AariaEnv(spec="aaria-v0", robot={"preset": "panda", "randomise": RANDOMISE})
    _, info = env.reset(seed=1)
    lo, hi, truth = info["prior_low"], info["prior_high"], info["parameters"]
    encode = lambda v: np.concatenate([np.zeros(7), 2.0 * (v - lo) / (hi - lo) - 1.0]).astype(np.float32)  # noqa: E731
    _, exact, *_ = env.step(encode(truth))
    off = truth.copy()
    off[0] = hi[0] if truth[0] < 0.5 * (lo[0] + hi[0]) else lo[0]
    _, wrong, *_ = env.step(encode(off))
    assert exact == pytest.approx(0.0, abs=1e-5), "zero efforts cost nothing, the truth errs by nothing"
    assert wrong < exact - 0.01, (exact, wrong)


def free_panda() -> dict:
    """The Panda without joint limits and friction (the oracle integrates the smooth system)."""
    robot = json.loads(aaria.Robot.preset("panda").to_json())
    for joint in robot["joints"]:
        joint.pop("limits", None)
        joint["friction"] = 0.0
    return robot


def test_a_seven_joint_env_records_the_physical_trajectory() -> None:
    """The reach env on the Panda under efforts held over each control step: q and qd at every
    step match scipy's Radau (rtol 1e-10) on the same robot within 1e-3 of their range."""
    spec = aaria.load_spec("aaria-reach-v0")
    spec["action"] = {**spec.get("action", {}), "revolute_effort": 20.0, "gravity_compensation": False}
    robot = free_panda()
    env = aaria.AariaEnv(spec=spec, robot={"nominal": robot}, observation=["q", "qd"])
    obs, _ = env.reset(seed=0, options={"q": np.zeros(7), "qd": np.zeros(7)})
    steps, dt = 100, env.unwrapped.native.control_dt
    actions = np.random.default_rng(0).uniform(-0.3, 0.3, (steps, 7)).astype(np.float32)
    q, qd = [obs[:7]], [obs[7:14]]
    for a in actions:
        obs, *_ = env.step(a)
        q.append(obs[:7])
        qd.append(obs[7:14])
    ref = piecewise_radau(aaria.Robot.from_json(robot), 20.0 * actions.astype(np.float64), np.arange(steps + 1) * dt)
    for name, got in (("q", q), ("qd", qd)):
        worst = channel_errors(np.array(got, dtype=np.float64)[1:], ref[name][1:])
        assert worst.max() < TOLERANCE, f"{name}: {worst.max():.1e} of the range (joint {worst.argmax()})"
    assert np.ptp(ref["q"], axis=0).min() > 1e-3, "every joint moves"


def test_a_seven_joint_dataset(tmp_path: Path) -> None:
    """`aaria generate` on the Panda: seven joints of channels and labels, IMUs on its links
    (placed at fractions: the spec's distances do not fit its 8 cm links), and the recorded
    accelerations those of the recorded torques and states (the dynamics evaluated
    independently at every sample)."""
    robot = free_panda()
    out = aaria.datasets.generate("aaria-v0", 2, tmp_path / "panda", seed=2, progress=False, robot={"nominal": robot})
    ds = aaria.datasets.load(out)
    assert list(ds.labels["dof"]) == [7, 7]
    assert ds.labels["mass"].shape == (2, 7) and ds.labels["imu_mask"].shape == (2, 14)
    assert ds.labels["imu_mask"][0].sum() == 6, "two sensors on each of the three links along x"
    kinds = ("tau", "q", "qd", "qdd")
    columns = {kind: [ds.channels.index(f"random.{kind}{k}") for k in range(7)] for kind in kinds}
    record = np.asarray(ds.data[0], dtype=np.float64)
    tau, q, qd, qdd = (record[:, columns[kind]] for kind in kinds)
    assert np.ptp(q, axis=0).min() > 1e-3, "every joint moves"
    ref = aaria.Robot.from_json(robot).forward_dynamics(q, qd, tau)
    assert channel_errors(qdd, ref).max() < 1e-3


def test_seven_joint_lanes_agree_with_the_scalar_path(tmp_path: Path) -> None:
    """Randomised free Pandas without IMUs under semi-implicit Euler run four at a time in the
    SIMD lanes; huge (never reached) limits send the same robots down the scalar path. The
    records agree (over 0.4 s: the undamped arm flails under the spec's 20 N·m excitation, and
    past ~0.6 s the lanes' last-bit differences grow chaotically), and a lane record does not
    depend on which episodes shared its lanes."""
    spec = {k: v for k, v in aaria.load_spec("aaria-v0").items() if k != "imu"}
    spec["simulation"] = {**spec["simulation"], "integrator": "euler", "dt": 0.0005, "substeps": 20, "duration": 0.4}
    spec["action"] = {**spec.get("action", {}), "gravity_compensation": False}
    robot = {"nominal": free_panda(), "randomise": {"mass": 0.1, "com": 0.005}}
    walled = {**robot, "nominal": {**robot["nominal"], "joints": [{**j, "limits": [-1e9, 1e9]} for j in robot["nominal"]["joints"]]}}
    lanes = aaria.datasets.load(aaria.datasets.generate(spec, 6, tmp_path / "lanes", shard_episodes=4, progress=False, robot=robot))
    scalar = aaria.datasets.load(aaria.datasets.generate(spec, 6, tmp_path / "scalar", shard_episodes=4, progress=False, robot=walled))
    np.testing.assert_allclose(lanes.data, scalar.data, rtol=1e-5, atol=1e-5)
    alone = aaria.datasets.load(aaria.datasets.generate(spec, 6, tmp_path / "alone", shard_episodes=1, progress=False, robot=robot))
    np.testing.assert_array_equal(alone.data, lanes.data)
    assert len({float(m) for m in lanes.labels["mass"][:, 0]}) == 6, "six different robots"
