"""Randomisation around a nominal robot (a preset, a URDF, a Robot): the environments' `robot=`
argument and the spec's `preset` / `urdf` / `nominal` robot forms."""

from __future__ import annotations

import json
import pickle
from importlib.metadata import distribution
from pathlib import Path

import gymnasium as gym
import jsonschema
import numpy as np
import pytest

import aaria
from aaria.errors import SpecError

REPO = Path(__file__).resolve().parents[2]
SCHEMA = json.loads((REPO / "docs" / "spec.schema.json").read_text())
ROBOTS = Path(str(distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots")))
RANDOMISE = {"mass": 0.1, "com": 0.005, "inertia": 0.05, "damping": 0.2, "payload": {"mass": {"uniform": [0.0, 3.0]}}}


def masses(info: dict) -> list[float]:
    return [j["mass"] for j in json.loads(info["robot"])["joints"]]


def test_env_draws_robots_around_the_preset() -> None:
    nominal = [j["mass"] for j in aaria.presets.preset("ur5")["robot"]["joints"]]
    env = gym.make("Aaria-v0", robot={"preset": "ur5", "randomise": RANDOMISE})
    drawn = []
    for seed in range(20):
        _, info = env.reset(seed=seed)
        m = masses(info)
        assert info["dof"] == 6
        assert all(0.9 * n <= x <= 1.1 * n for x, n in zip(m, nominal)), (m, nominal)
        payload = json.loads(info["robot"])["payload"]["mass"]
        assert 0.0 <= payload <= 3.0 and info["parameters"][0] == pytest.approx(payload)
        drawn.append(m)
    assert len({tuple(m) for m in drawn}) == 20, "every seed its own robot"
    _, again = env.reset(seed=3)
    assert masses(again) == drawn[3], "same seed, same robot"
    for _ in range(5):
        obs, reward, *_ = env.step(env.action_space.sample())
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)


def test_the_identification_prior_is_the_randomisation() -> None:
    """The sysid task's prior over the payload is the drawn range, not a degenerate one."""
    env = aaria.AariaEnv(spec="aaria-v0", robot={"preset": "ur5", "randomise": RANDOMISE})
    _, info = env.reset(seed=0)
    lo, hi = info["prior_low"][0], info["prior_high"][0]
    assert 0.0 <= lo < 0.2 and 2.8 < hi <= 3.0


def test_robot_argument_forms() -> None:
    robot = aaria.Robot.preset("ur5")
    forms = ["ur5", robot, {"nominal": json.loads(robot.to_json())}, {"urdf": str(ROBOTS / "ur_description/urdf/ur5_robot.urdf"), "tip": "tool0"}]
    for form in forms:
        env = aaria.AariaEnv(spec="aaria-v0", robot=form)
        _, info = env.reset(seed=0)
        assert json.loads(info["robot"]) == json.loads(robot.to_json()), form
    twin = pickle.loads(pickle.dumps(env))
    assert twin.spec_text == env.spec_text


def test_spec_files_name_presets_and_urdfs() -> None:
    spec = aaria.load_spec("aaria-v0")
    for robot in ({"preset": "ur5", "randomise": RANDOMISE}, {"urdf": "arm.urdf", "tip": "tool0"}, {"nominal": aaria.presets.preset("ur5")["robot"]}):
        jsonschema.validate({**spec, "robot": robot}, SCHEMA)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({**spec, "robot": {"preset": "ur5", "randomise": {"mass": 2.0}}}, SCHEMA)
    aaria.check_spec({**spec, "robot": {"preset": "ur5", "randomise": RANDOMISE}})
    env = aaria.AariaEnv(spec={**spec, "robot": {"preset": "ur5"}})
    assert env.reset(seed=0)[1]["dof"] == 6


@pytest.mark.parametrize(
    ("robot", "path"),
    [
        ({"preset": "nope"}, "robot"),
        ({"preset": "ur5", "randomise": {"mass": 1.5}}, "robot.randomise.mass"),
        ({"preset": "ur5", "randomise": {"masses": 0.1}}, "robot.randomise.masses"),
        ({"preset": "ur5", "urdf": "x.urdf"}, "robot"),
    ],
)
def test_bad_robot_arguments_name_the_field(robot: object, path: str) -> None:
    with pytest.raises(SpecError) as err:
        aaria.AariaEnv(spec="aaria-v0", robot=robot).reset(seed=0)
    assert err.value.path == path, err.value


def test_generate_on_a_preset(tmp_path: Path) -> None:
    """`aaria generate ur5` is the default spec on the preset; --robot takes a randomised one."""
    from aaria.cli import main

    assert main(["generate", "ur5", "--episodes", "2", "--out", str(tmp_path / "a"), "--quiet"]) == 0
    randomised = json.dumps({"preset": "ur5", "randomise": {"mass": 0.1}})
    assert main(["generate", "aaria-v0", "--robot", randomised, "--episodes", "2", "--out", str(tmp_path / "b"), "--quiet"]) == 0
    nominal = aaria.datasets.load(tmp_path / "a")
    drawn = aaria.datasets.load(tmp_path / "b")
    assert list(nominal.labels["dof"]) == [6, 6] == list(drawn.labels["dof"])
    assert not np.array_equal(nominal.labels["mass"], drawn.labels["mass"])


@pytest.mark.parametrize("env_id", ["Aaria-v0", "Aaria-v1", "AariaExcite-v0", "AariaActive-v0", "AariaReach-v0"])
def test_every_task_runs_on_randomised_real_arms(env_id: str) -> None:
    """The PUMA 560's link 3 lies on the triangle-inequality boundary (a flat body): scaled by the
    mass draw it must stay valid (it did not, before the inertia check's tolerance scaled with
    the body), and every task runs on it and on the UR5 (Aaria-v0's IMUs at 5 and 10 cm did not
    fit its 2 cm link 3: on a real arm they are placed at fractions of each link)."""
    robots = [{"preset": "ur5", "randomise": RANDOMISE}, {"preset": "puma560", "randomise": {"mass": 0.1, "inertia": 0.05}}]
    for robot in robots:
        env = gym.make(env_id, robot=robot)
        env.action_space.seed(0)
        for seed in range(3):
            env.reset(seed=seed)
            for _ in range(10):
                obs, reward, *_ = env.step(env.action_space.sample())
            assert np.all(np.isfinite(obs)) and np.isfinite(reward)


def test_a_relative_urdf_path_in_a_spec_file_is_relative_to_the_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    folder = tmp_path / "specs"
    folder.mkdir()
    (folder / "arm.urdf").write_text((ROBOTS / "ur_description/urdf/ur5_robot.urdf").read_text())
    spec = {**aaria.load_spec("aaria-v0"), "robot": {"urdf": "arm.urdf", "tip": "tool0"}}
    (folder / "ur5.json").write_text(json.dumps(spec))
    monkeypatch.chdir(tmp_path)  # not the spec's folder
    env = aaria.AariaEnv(spec=str(folder / "ur5.json"))
    assert env.reset(seed=0)[1]["dof"] == 6
    with pytest.raises(SpecError):
        aaria.AariaEnv(spec=json.dumps(spec)).reset(seed=0)  # JSON text has no folder: the working directory's
