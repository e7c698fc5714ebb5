"""Kinematic calibration and the tool-position channel: the numpy MDH chain against the engine's
forward kinematics, the recorded tool position against the robot's own, calibration and the
torque-refined geometric fit recovering robots of aaria-v0 from one exact record."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import aaria
from aaria import calibration, identify
from aaria.errors import ArgumentError

SECTION = {"width": 0.04, "height": 0.04, "radius": 0.02}
BOUNDS = {"a": (0.1, 0.5), "d": (0.0, 0.3)}


def tool_dataset(tmp_path: Path, episodes: int, seed: int = 7) -> aaria.datasets.Dataset:
    spec = aaria.load_spec("aaria-v0")
    spec["sensing"] = {"tool_position": True}
    return aaria.datasets.load(aaria.datasets.generate(spec, episodes, tmp_path / "tool", seed=seed, progress=False))


def columns(ds: aaria.datasets.Dataset, e: int, names: list[str]) -> np.ndarray:
    return np.asarray(ds.data[e][:, [ds.channel(n) for n in names]], np.float64)


def blind_template(description: dict) -> tuple[dict, list[tuple[str, ...]]]:
    """What a user knows of an aaria-v0 robot before calibration: its joint types and link sections."""
    types = [j["type"] for j in description["joints"]]
    template = {
        "joints": [{"type": t, "alpha": 0.0, "a": 0.2, "theta": 0.0, "d": 0.0, "link": {"density": 1.0, **SECTION}} for t in types],
        "tool": {"a": 0.2},
        "payload": {"mass": 0.0},
        "gravity": description["gravity"],
    }
    return template, [("alpha", "a", "d") if t == "revolute" else ("alpha", "a") for t in types]


def test_tool_positions_match_the_engine_forward_kinematics() -> None:
    rng = np.random.default_rng(0)
    spec = aaria.load_spec("aaria-v0")
    for seed in range(12):
        robot = aaria.Robot.sample(spec, seed=seed)
        q = rng.uniform(-0.25, 0.25, (20, robot.dof))
        want = np.stack([np.asarray(robot.tool_pose(x))[:3, 3] for x in q])
        np.testing.assert_allclose(calibration.tool_positions(json.loads(robot.to_json()), q), want, atol=1e-12)


def test_the_tool_channel_is_the_robots_tool_position(tmp_path: Path) -> None:
    ds = tool_dataset(tmp_path, 6)
    assert ds.channels[-3:] == ["random.tool_x", "random.tool_y", "random.tool_z"]
    assert {ds.units[c] for c in ds.channels[-3:]} == {"m"}
    for e, text in enumerate(ds.robots()):
        robot = aaria.Robot.from_json(text)
        q = columns(ds, e, [f"random.q{k}" for k in range(robot.dof)])
        want = np.stack([np.asarray(robot.tool_pose(x))[:3, 3] for x in q[::25]])
        np.testing.assert_allclose(columns(ds, e, ds.channels[-3:])[::25], want, atol=2e-5)  # float32 records
        assert np.ptp(want, axis=0).max() > 0.05, "the tool moves"


def test_calibration_reproduces_the_tool_path_and_the_identifiable_table() -> None:
    """A 3-joint arm with twisted axes: every a and the tool's length come back to 10 µm
    (scipy's default tolerances)."""
    truth = {
        "joints": [
            {"type": "revolute", "alpha": 0.0, "a": 0.3, "theta": 0.0, "d": 0.1},
            {"type": "revolute", "alpha": np.pi / 2, "a": 0.25, "theta": 0.0, "d": 0.0},
            {"type": "revolute", "alpha": -np.pi / 2, "a": 0.4, "theta": 0.0, "d": 0.2},
        ],
        "tool": {"a": 0.15},
    }
    q = np.random.default_rng(1).uniform(-2, 2, (150, 3))
    template = {"joints": [{"type": "revolute"} for _ in range(3)], "tool": {}}
    fit = calibration.calibrate(template, q, calibration.tool_positions(truth, q), bounds=BOUNDS, restarts=24)
    assert fit.rms < 1e-5  # m: scipy's default tolerances
    got = fit.description
    np.testing.assert_allclose([j["a"] for j in got["joints"][1:]] + [got["tool"]["a"]], [0.25, 0.4, 0.15], atol=1e-5)
    np.testing.assert_allclose([j["alpha"] for j in got["joints"][1:]], [np.pi / 2, -np.pi / 2], atol=1e-12)


def test_geometric_fit_identifies_random_robots_from_one_record(tmp_path: Path) -> None:
    """Exact records of aaria-v0 robots (the spec's random torques, prismatic joints hitting
    their limits): every tool path is reproduced; the MDH table, densities and payload of most
    come back to 1e-4 (the others are equivalent robots, or a local minimum of the refinement)."""
    ds = tool_dataset(tmp_path, 8, seed=50_000)
    exact = 0
    for e, text in enumerate(ds.robots()):
        truth = json.loads(text)
        n = len(truth["joints"])
        q, qd, qdd, tau = (columns(ds, e, [f"random.{x}{k}" for k in range(n)]) for x in ("q", "qd", "qdd", "tau"))
        rows = identify.away_from_limits(aaria.Robot.from_json(text), q)  # a prismatic joint on its ±0.3 m limit
        template, free_parameters = blind_template(truth)
        fit = calibration.geometric_fit(template, q, qd, qdd, tau, columns(ds, e, ds.channels[-3:]), rows=rows, free=free_parameters, bounds=BOUNDS)
        assert fit.position_rms < 1e-5, (e, fit.position_rms)
        got = fit.description
        want = [truth["payload"]["mass"]] + [j["link"]["density"] / 1e4 for j in truth["joints"]] + [j["a"] for j in truth["joints"]]
        have = [got["payload"]["mass"]] + [j["link"]["density"] / 1e4 for j in got["joints"]] + [j["a"] for j in got["joints"]]
        exact += bool(np.allclose(have, want, atol=1e-4) and fit.torque_rms < 1e-4)
    assert exact >= 6, f"{exact} of 8 robots identified exactly"


def test_rows_leave_out_the_equations_an_unmodelled_force_acts_in() -> None:
    robot = aaria.Robot.sample(aaria.load_spec("aaria-v0"), seed=3)
    description = json.loads(robot.to_json())
    rng = np.random.default_rng(2)
    q, qd, qdd = (rng.uniform(-1, 1, (60, robot.dof)) for _ in range(3))
    tau = np.asarray(robot.inverse_dynamics(q, qd, qdd))
    rows = np.ones(tau.shape, bool)
    rows[::3, 0] = False
    tau[::3, 0] += 50.0  # a limit force in joint 0's equation at every third sample
    fit = identify.geometric_least_squares(description, q, qd, qdd, tau, rows)
    assert fit["payload_mass"] == pytest.approx(description["payload"]["mass"], abs=1e-8)
    assert np.all(fit["residual"][~rows] == 0.0) and np.abs(fit["residual"]).max() < 1e-8
    with pytest.raises(ArgumentError, match="rows"):
        identify.geometric_least_squares(description, q, qd, qdd, tau, rows[:10])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"free": ("alpha", "length")}, "not an MDH parameter"),
        ({"restarts": 0}, "restarts"),
        ({"bounds": {"a": (0.5, 0.1)}}, "low < high"),
        ({"free": [("a",)]}, "one tuple per joint"),
    ],
)
def test_bad_calibration_arguments_are_typed_errors(kwargs: dict, match: str) -> None:
    template = {"joints": [{"type": "revolute"}, {"type": "revolute"}], "tool": {}}
    q = np.zeros((5, 2))
    with pytest.raises(ArgumentError, match=match):
        calibration.calibrate(template, q, np.zeros((5, 3)), **kwargs)


def test_calibration_refuses_mismatched_or_non_finite_measurements() -> None:
    template = {"joints": [{"type": "revolute"}], "tool": {}}
    with pytest.raises(ArgumentError, match="tool"):
        calibration.calibrate(template, np.zeros((5, 1)), np.zeros((4, 3)))
    with pytest.raises(ArgumentError, match="tool"):
        calibration.calibrate(template, np.zeros((5, 1)), np.full((5, 3), np.nan))
    with pytest.raises(ArgumentError, match="type"):
        calibration.tool_positions({"joints": [{"type": "fixed"}]}, np.zeros((1, 1)))


def test_measuring_again_cannot_add_or_drop_the_tool_channels(tmp_path: Path) -> None:
    ds = tool_dataset(tmp_path, 2)
    assert np.array_equal(ds.measure(), np.asarray(ds.data))
    with pytest.raises(aaria.SpecError, match="tool_position"):
        ds.measure(sensing={"tool_position": False})
