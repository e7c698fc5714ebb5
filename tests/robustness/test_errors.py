"""Bad input raises typed errors that name the offending field; nothing panics."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import aaria

GOOD: dict[str, Any] = {
    "gravity": [0, 0, -9.81],
    "joints": [
        {
            "type": "revolute",
            "alpha": 0.0,
            "a": 0.0,
            "theta": 0.0,
            "d": 0.1,
            "mass": 2.0,
            "com": [0.1, 0, 0],
            "inertia": [[0.01, 0, 0], [0, 0.02, 0], [0, 0, 0.02]],
            "damping": 0.0,
        },
        {"type": "prismatic", "alpha": 1.0, "a": 0.3, "mass": 1.0, "inertia": [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.01]]},
    ],
}


def edited(path: list[Any], value: Any) -> dict[str, Any]:
    robot = copy.deepcopy(GOOD)
    node = robot
    for key in path[:-1]:
        node = node[key]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return robot


_DELETE = object()


@pytest.mark.parametrize(
    ("robot", "field"),
    [
        (edited(["joints", 0, "mass"], -1.0), "joints[0].mass"),
        (edited(["joints", 1, "inertia"], [[1, 0, 0], [0, -0.1, 0], [0, 0, 1]]), "joints[1].inertia"),
        (edited(["joints", 1, "inertia"], [[1, 0, 0], [0, 1, 0], [0, 0, 2.5]]), "joints[1].inertia"),
        (edited(["joints", 0, "inertia"], [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]), "joints[0].inertia"),
        (edited(["joints", 0, "type"], "spherical"), "joints[0].type"),
        (edited(["joints", 0, "com"], [0.1, 0.0]), "joints[0].com"),
        (edited(["joints", 0, "com"], [0.1, float("nan"), 0.0]), "joints[0].com[1]"),
        (edited(["joints", 1, "alpha"], float("inf")), "joints[1].alpha"),
        (edited(["joints", 0, "damping"], -0.5), "joints[0].damping"),
        (edited(["joints", 0, "masss"], 1.0), "joints[0]"),
        (edited(["gravity"], [0, 0]), "gravity"),
        (edited(["joints"], []), "joints"),
        (edited(["joints", 1, "mass"], 0.0), "joints[1]"),
    ],
)
def test_bad_robot_names_the_field(robot: dict[str, Any], field: str) -> None:
    with pytest.raises(aaria.SpecError) as info:
        aaria.Robot.from_json(robot)
    assert isinstance(info.value, ValueError) and isinstance(info.value, aaria.AariaError)
    assert info.value.path.startswith(field), (info.value.path, str(info.value))
    assert field in str(info.value)


def test_bad_json_text_and_paths(tmp_path: Path) -> None:
    with pytest.raises(aaria.SpecError):
        aaria.Robot.from_json('{"joints": [')
    with pytest.raises(aaria.SpecError, match="cannot read"):
        aaria.Robot.from_json(tmp_path / "missing.json")
    with pytest.raises(aaria.SpecError):
        aaria.Robot.from_json(42)  # type: ignore[arg-type]
    good = tmp_path / "good.json"
    good.write_text(json.dumps(GOOD))
    assert aaria.Robot.from_json(good).dof == 2
    assert aaria.Robot.from_json(str(good)).dof == 2


def test_round_trip_through_json() -> None:
    robot = aaria.Robot.from_json(GOOD)
    again = aaria.Robot.from_json(robot.to_json())
    q = np.array([0.3, 0.1])
    np.testing.assert_array_equal(robot.mass_matrix(q), again.mass_matrix(q))


@pytest.mark.parametrize(
    ("args", "error"),
    [
        ((np.zeros(3), np.zeros(2), np.zeros(2)), aaria.ShapeError),
        ((np.zeros(2), np.zeros((4, 2)), np.zeros(2)), aaria.ShapeError),
        ((np.zeros((3, 2)), np.zeros((4, 2)), np.zeros((4, 2))), aaria.ShapeError),
        ((np.zeros((2, 2, 2)), np.zeros(2), np.zeros(2)), aaria.ShapeError),
        ((np.array([0.0, np.nan]), np.zeros(2), np.zeros(2)), aaria.NonFiniteError),
        ((np.zeros(2), np.zeros(2), np.array([np.inf, 0.0])), aaria.NonFiniteError),
        ((["a", "b"], np.zeros(2), np.zeros(2)), aaria.ShapeError),
    ],
)
def test_bad_arrays_raise_typed_errors(args: tuple[Any, ...], error: type[Exception]) -> None:
    robot = aaria.Robot.from_json(GOOD)
    with pytest.raises(error) as info:
        robot.forward_dynamics(*args)
    assert isinstance(info.value, ValueError)


def test_array_likes_and_other_dtypes_are_accepted() -> None:
    robot = aaria.Robot.from_json(GOOD)
    a = robot.forward_dynamics([0.1, 0.2], (0, 0), np.array([1, 2], dtype=np.int32))
    b = robot.forward_dynamics(np.array([0.1, 0.2]), np.zeros(2), np.array([1.0, 2.0]))
    np.testing.assert_array_equal(a, b)
    strided = np.zeros((2, 4))[:, ::2]
    assert robot.forward_dynamics(strided, strided, strided).shape == (2, 2)


def test_simulate_rejects_bad_options() -> None:
    robot = aaria.Robot.from_json(GOOD)
    with pytest.raises(aaria.ArgumentError):
        robot.simulate(np.zeros(2), np.zeros(2), np.zeros(2), 10, integrator="leapfrog")
    with pytest.raises(aaria.ArgumentError):
        robot.simulate(np.zeros(2), np.zeros(2), np.zeros(2), 10, dt=-1.0)
    with pytest.raises(aaria.ShapeError):
        robot.simulate(np.zeros(2), np.zeros(2), np.zeros((5, 2)), 10)


def test_a_misspelt_label_or_channel_names_the_nearest(tmp_path: Path) -> None:
    ds = aaria.datasets.load(aaria.datasets.generate("aaria-v0", 2, tmp_path / "d", progress=False))
    with pytest.raises(aaria.errors.UnknownNameError, match=r"no label 'masses' \(did you mean 'mass'\?\)") as caught:
        ds.labels["masses"]
    assert isinstance(caught.value, KeyError) and isinstance(caught.value, aaria.ArgumentError)
    with pytest.raises(aaria.errors.UnknownNameError, match=r"did you mean 'random.qd5'"):
        ds.channel("random.qd9")
    pytest.importorskip("torch")
    with pytest.raises(aaria.errors.UnknownNameError, match="did you mean 'length'"):
        ds.torch(targets=["lenght"])


def test_an_error_of_the_whole_document_does_not_name_a_path_and_text_that_is_not_json_says_where() -> None:
    """The document's own errors (path ``.``) read as plain sentences; text that is not JSON says
    so, with the line and column of the fault."""
    with pytest.raises(aaria.SpecError) as info:
        aaria.check_spec('{"robot": {}, bad}')
    assert info.value.path == "." and str(info.value).startswith("not JSON: ") and "line 1 column 15" in str(info.value), info.value
    for call in (lambda: aaria.Robot.sample("aaria-v9"), lambda: aaria.Robot.from_json("no-such-file.json")):
        with pytest.raises(aaria.SpecError) as info:
            call()
        assert info.value.path == "." and not str(info.value).startswith("."), info.value
