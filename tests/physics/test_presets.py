"""The robot presets against independent models: the Panda's kinematics against its URDF
(franka_ros, as example-robot-data ships it) in Pinocchio, its dynamics against Pinocchio built
from Gaz et al.'s table; the PUMA 560 against Pinocchio built from Corke's standard-DH table; the
UR5 against its URDF; and every shipped file against what scripts/make_presets.py writes."""

from __future__ import annotations

import importlib.util
import json
import sys
from importlib.metadata import distribution
from pathlib import Path
from types import ModuleType

import numpy as np
import pinocchio as pin
import pytest

import aaria
import aaria.presets
from aaria.errors import SpecError

REPO = Path(__file__).resolve().parents[2]
ROBOTS = Path(str(distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots")))
TOL = 1e-9


def script() -> ModuleType:
    spec = importlib.util.spec_from_file_location("make_presets", REPO / "scripts" / "make_presets.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["make_presets"] = module
    spec.loader.exec_module(module)
    return module


def close(a: np.ndarray, b: np.ndarray, tol: float = TOL) -> bool:
    return bool(np.all(np.abs(a - b) <= tol * (1.0 + np.abs(b))))


def test_shipped_presets_are_what_the_script_writes() -> None:
    make = script()
    for build in (make.panda, make.puma560, make.ur5):
        written = build()
        shipped = aaria.presets.preset(written["name"])
        assert json.loads(json.dumps(written)) == shipped, f"crates/robot/presets/{written['name']}.json is stale: run scripts/make_presets.py"
    assert aaria.Robot.presets() == ["panda", "puma560", "ur5"] == aaria.presets.preset_names()
    for name in aaria.Robot.presets():
        assert "description" in aaria.presets.preset(name) and len(aaria.presets.preset(name)["description"]) > 200


def test_unknown_preset_is_a_spec_error() -> None:
    with pytest.raises(SpecError, match="unknown preset 'pandas'") as err:
        aaria.Robot.preset("pandas")
    assert err.value.path == "robot"


def se3(rot: np.ndarray, trans: np.ndarray) -> pin.SE3:
    return pin.SE3(np.asarray(rot, dtype=float), np.asarray(trans, dtype=float))


def rx(a: float) -> np.ndarray:
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


def panda_from_table(make: ModuleType) -> pin.Model:
    """Pinocchio's model of Gaz et al.'s Panda, built from the table in scripts/make_presets.py."""
    model = pin.Model()
    parent = 0
    for k, (alpha, a, d) in enumerate(make.PANDA_MDH):
        placement = se3(rx(alpha), rx(alpha) @ np.array([0, 0, d]) + np.array([a, 0, 0]))
        parent = model.addJoint(parent, pin.JointModelRZ(), placement, f"j{k}")
        inertia = np.array(make.sym(*make.PANDA_INERTIA[k]))
        model.appendBodyToJoint(parent, pin.Inertia(make.PANDA_MASS[k], np.array(make.PANDA_COM[k]), inertia), pin.SE3.Identity())
    model.addFrame(pin.Frame("flange", parent, 0, se3(np.eye(3), [0, 0, 0.107]), pin.FrameType.OP_FRAME))
    return model


def puma_from_table(make: ModuleType) -> pin.Model:
    """Pinocchio's model of Corke's PUMA 560 in standard DH: joint i turns about z_{i-1}, link i's
    inertial sits in frame i = Rz(q)·Tz(d)·Tx(a)·Rx(alpha) of frame i-1."""
    model = pin.Model()
    parent, placement = 0, pin.SE3.Identity()
    for k, (d, a, alpha, m, r, moments, _) in enumerate(make.PUMA):
        parent = model.addJoint(parent, pin.JointModelRZ(), placement, f"j{k}")
        placement = se3(rx(alpha), [a, 0, d])  # frame i in the joint's rotating frame
        lxx, lyy, lzz = make.physical_moments(k, moments)
        model.appendBodyToJoint(parent, pin.Inertia(m, np.array(r), np.diag([lxx, lyy, lzz])), placement)
    model.addFrame(pin.Frame("tool", parent, 0, placement, pin.FrameType.OP_FRAME))
    return model


def compare(robot: aaria.Robot, model: pin.Model, frame: str, seed: int) -> None:
    data = model.createData()
    rng = np.random.default_rng(seed)
    n = robot.dof
    for _ in range(10):
        q, qd, qdd, tau = (rng.uniform(-2, 2, n) for _ in range(4))
        m = pin.crba(model, data, q)
        assert close(robot.mass_matrix(q), np.triu(m) + np.triu(m, 1).T)
        damping = np.array([j.get("damping", 0.0) for j in json.loads(robot.to_json())["joints"]])
        assert close(robot.inverse_dynamics(q, qd, qdd), pin.rnea(model, data, q, qd, qdd) + damping * qd)
        assert close(robot.forward_dynamics(q, qd, tau), pin.aba(model, data, q, qd, tau - damping * qd))
        pin.framesForwardKinematics(model, data, q)
        assert close(robot.tool_pose(q), data.oMf[model.getFrameId(frame)].homogeneous)


def test_panda_dynamics_match_the_table() -> None:
    compare(aaria.Robot.preset("panda"), panda_from_table(script()), "flange", 1)


def test_puma560_matches_corkes_standard_dh_table() -> None:
    compare(aaria.Robot.preset("puma560"), puma_from_table(script()), "tool", 2)


def test_panda_kinematics_match_franka_ros_urdf() -> None:
    """The MDH table and the URDF of franka_ros are two sources of the Panda's kinematics: the
    flange (panda_link8) pose must agree at random configurations."""
    robot = aaria.Robot.preset("panda")
    model = pin.buildModelFromUrdf(str(ROBOTS / "panda_description/urdf/panda.urdf"))
    data = model.createData()
    flange = model.getFrameId("panda_link8")
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = rng.uniform(-2, 2, 7)
        pin.framesForwardKinematics(model, data, np.concatenate([q, np.zeros(model.nq - 7)]))
        assert close(robot.tool_pose(q), data.oMf[flange].homogeneous, 1e-6)  # the URDF has 4-6 digit numbers


def test_ur5_is_its_urdf() -> None:
    preset = aaria.Robot.preset("ur5")
    direct = aaria.Robot.from_urdf(ROBOTS / "ur_description/urdf/ur5_robot.urdf", tip="tool0")
    assert preset.to_json() == direct.to_json()
    masses = [j["mass"] for j in json.loads(preset.to_json())["joints"]]
    assert masses == [3.7, 8.393, 2.275, 1.219, 1.219, 0.1879]


@pytest.mark.parametrize("name", aaria.presets.preset_names())
def test_preset_matches_the_spec_schema_and_simulates(name: str) -> None:
    import jsonschema

    jsonschema.validate(aaria.presets.preset(name), json.loads((REPO / "docs" / "spec.schema.json").read_text()))
    robot = aaria.Robot.preset(name)
    n = robot.dof
    run = robot.simulate(np.zeros(n), np.zeros(n), np.zeros(n), 100, dt=1e-3)
    assert np.all(np.isfinite(run["q"])) and run["q"].shape == (101, n)
