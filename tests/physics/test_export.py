"""Robot.to_mjcf() and Robot.to_urdf() describe the robot Aaria simulates: MuJoCo's forward
dynamics and Pinocchio's mass matrix, RNEA and frame poses agree with Aaria's to 1e-9, and a
trajectory under MuJoCo's RK4 at a small step matches Aaria's."""

from __future__ import annotations

import json
from typing import Any

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from conftest import random_robot

import aaria
from aaria.cli import main as cli

TOL = 1e-9
SPECS = ["aaria-v0", "aaria-reach-v0", "thesis-swing"]


def without_friction(robot: aaria.Robot) -> aaria.Robot:
    """The robot without Coulomb friction (MuJoCo's frictionloss is a constraint, not the
    smooth model of a state; the other exported quantities are compared exactly)."""
    desc = json.loads(robot.to_json())
    for joint in desc["joints"]:
        joint["friction"] = 0.0
    return aaria.Robot.from_json(desc)


def spec_draws() -> list[tuple[str, aaria.Robot]]:
    """100 robots: draws of every shipped spec, and random MDH robots (prismatic joints, random
    gravity, payloads)."""
    robots = [(f"{name}[{seed}]", aaria.Robot.sample(aaria.load_spec(name), seed=seed)) for name in SPECS for seed in range(25)]
    rng = np.random.default_rng(5)
    robots += [(f"random[{k}]", aaria.Robot.from_json(random_robot(rng))) for k in range(25)]
    return [(label, without_friction(r)) for label, r in robots]


ROBOTS = spec_draws()


def random_state(robot: aaria.Robot, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q strictly inside every joint's limits, qd, and efforts inside the effort limits."""
    desc = json.loads(robot.to_json())
    n = robot.dof
    lo = np.array([(j.get("limits") or [-3.0, 3.0])[0] for j in desc["joints"]])
    hi = np.array([(j.get("limits") or [-3.0, 3.0])[1] for j in desc["joints"]])
    q = lo + (hi - lo) * rng.uniform(0.1, 0.9, n)
    effort = np.array([j.get("effort_limit") or 10.0 for j in desc["joints"]])
    return q, rng.uniform(-2.0, 2.0, n), effort * rng.uniform(-0.9, 0.9, n)


def mujoco_indices(model: mujoco.MjModel, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where Aaria's joint k sits in MuJoCo's qpos, qvel and ctrl (by name)."""
    qpos = np.array([model.joint(f"joint{k + 1}").qposadr[0] for k in range(n)])
    qvel = np.array([model.joint(f"joint{k + 1}").dofadr[0] for k in range(n)])
    ctrl = np.array([model.actuator(f"motor{k + 1}").id for k in range(n)])
    return qpos, qvel, ctrl


@pytest.mark.parametrize(("label", "robot"), ROBOTS, ids=[label for label, _ in ROBOTS])
def test_mujoco_forward_dynamics_equals_aaria(label: str, robot: aaria.Robot) -> None:
    model = mujoco.MjModel.from_xml_string(robot.to_mjcf())
    data = mujoco.MjData(model)
    n = robot.dof
    assert model.nv == n, label
    qpos, qvel, ctrl = mujoco_indices(model, n)
    rng = np.random.default_rng(len(label))
    for _ in range(3):
        q, qd, tau = random_state(robot, rng)
        data.qpos[qpos], data.qvel[qvel], data.ctrl[ctrl] = q, qd, tau
        mujoco.mj_forward(model, data)
        want = robot.forward_dynamics(q, qd, tau)
        got = data.qacc[qvel]
        assert np.all(np.abs(got - want) <= TOL * (1.0 + np.abs(want))), f"{label}: MuJoCo {got} vs Aaria {want}"


def pinocchio_q(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """Pinocchio's configuration of Aaria's joint positions (a continuous joint is cos, sin)."""
    out = pin.neutral(model)
    for k, value in enumerate(q):
        joint = model.joints[model.getJointId(f"joint{k + 1}")]
        if joint.nq == 2:
            out[joint.idx_q : joint.idx_q + 2] = np.cos(value), np.sin(value)
        else:
            out[joint.idx_q] = value
    return out


@pytest.mark.parametrize(("label", "robot"), ROBOTS, ids=[label for label, _ in ROBOTS])
def test_pinocchio_on_the_urdf_equals_aaria(label: str, robot: aaria.Robot) -> None:
    model = pin.buildModelFromXML(robot.to_urdf())
    model.gravity = pin.Motion(np.array(json.loads(robot.to_json())["gravity"]), np.zeros(3))
    data = model.createData()
    n = robot.dof
    assert model.nv == n, label
    order = np.array([model.joints[model.getJointId(f"joint{k + 1}")].idx_v for k in range(n)])
    damping = np.array([j.get("damping", 0.0) for j in json.loads(robot.to_json())["joints"]])
    rng = np.random.default_rng(len(label) + 1)
    q, qd, _ = random_state(robot, rng)
    qdd = rng.uniform(-3.0, 3.0, n)
    pq, pv, pa = pinocchio_q(model, q), np.zeros(n), np.zeros(n)
    pv[order], pa[order] = qd, qdd
    mass = pin.crba(model, data, pq)
    mass = np.triu(mass) + np.triu(mass, 1).T
    assert np.allclose(mass[np.ix_(order, order)], robot.mass_matrix(q), rtol=0, atol=TOL), label
    tau = pin.rnea(model, data, pq, pv, pa)[order] + damping * qd
    want = robot.inverse_dynamics(q, qd, qdd)
    assert np.all(np.abs(tau - want) <= TOL * (1.0 + np.abs(want))), f"{label}: {tau} vs {want}"
    pin.framesForwardKinematics(model, data, pq)
    poses = robot.forward_kinematics(q)
    for body in range(robot.n_bodies):
        got = data.oMf[model.getFrameId(f"link{body + 1}")].homogeneous
        assert np.allclose(got, poses[body], atol=TOL), f"{label}: frame of link{body + 1}"
    got = data.oMf[model.getFrameId("tool")].homogeneous
    assert np.allclose(got, robot.tool_pose(q), atol=TOL), f"{label}: tool frame"


@pytest.mark.parametrize("seed", range(3))
def test_a_trajectory_under_mujoco_rk4_matches_aaria(seed: int) -> None:
    """1 s of held random torques: MuJoCo's RK4 at 0.1 ms and Aaria's shipped integrator agree
    to 1e-6 of each joint's range of motion."""
    robot = without_friction(aaria.Robot.sample(aaria.load_spec("aaria-v0"), seed=seed))
    desc = json.loads(robot.to_json())
    for joint in desc["joints"]:
        joint.pop("limits", None)
    robot = aaria.Robot.from_json(desc)
    n, rng = robot.dof, np.random.default_rng(seed)
    tau = rng.uniform(-3.0, 3.0, n)
    ours = robot.simulate(np.zeros(n), np.zeros(n), tau, 100, dt=1e-3, substeps=10, integrator="exponential")
    model = mujoco.MjModel.from_xml_string(robot.to_mjcf(timestep=1e-4))
    data = mujoco.MjData(model)
    qpos, _, ctrl = mujoco_indices(model, n)
    data.ctrl[ctrl] = tau
    theirs = [data.qpos[qpos].copy()]
    for _ in range(100):
        for _ in range(100):
            mujoco.mj_step(model, data)
        theirs.append(data.qpos[qpos].copy())
    theirs_q = np.array(theirs)
    span = np.ptp(theirs_q, axis=0).max()
    assert span > 0.05, "the robot must move"
    assert np.abs(ours["q"] - theirs_q).max() < 1e-6 * span, np.abs(ours["q"] - theirs_q).max() / span


def test_cli_writes_both_files(tmp_path: Any, capsys: pytest.CaptureFixture[str]) -> None:
    mjcf, urdf = tmp_path / "arm.xml", tmp_path / "arm.urdf"
    assert cli(["export", "aaria-v0", "--seed", "3", "--mjcf", str(mjcf), "--urdf", str(urdf)]) == 0
    robot = aaria.Robot.sample(aaria.load_spec("aaria-v0"), seed=3)
    assert mjcf.read_text() == robot.to_mjcf() and urdf.read_text() == robot.to_urdf()
    assert mujoco.MjModel.from_xml_path(str(mjcf)).nv == robot.dof
    (tmp_path / "robot.json").write_text(robot.to_json())
    assert cli(["export", str(tmp_path / "robot.json"), "--mjcf", str(mjcf)]) == 0
    assert mjcf.read_text() == robot.to_mjcf()
    assert "MJCF" in capsys.readouterr().out
    assert cli(["export", "aaria-v0"]) == 2
    assert "--mjcf" in capsys.readouterr().err
    assert cli(["export", "no-such-spec", "--mjcf", str(mjcf)]) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["arm.urdf", "arm.xml", "robot.json"]


def test_timestep_must_be_positive() -> None:
    with pytest.raises(aaria.ArgumentError, match="timestep"):
        aaria.Robot.sample(aaria.load_spec("aaria-v0")).to_mjcf(timestep=0.0)
