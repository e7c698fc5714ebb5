"""Every shipped spec validates against docs/spec.schema.json and samples valid robots."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest

import aaria

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = json.loads((ROOT / "docs" / "spec.schema.json").read_text())


def test_there_are_shipped_specs() -> None:
    assert "aaria-v0" in aaria.spec_names()


@pytest.mark.parametrize("name", aaria.spec_names())
def test_shipped_spec_matches_schema_and_samples(name: str) -> None:
    spec = aaria.load_spec(name)
    jsonschema.validate(spec, SCHEMA)
    dofs = set()
    for seed in range(200):
        robot = aaria.Robot.sample(spec["robot"], seed=seed)
        dofs.add(robot.dof)
        q = np.zeros(robot.dof)
        assert np.all(np.isfinite(robot.forward_dynamics(q, q, q)))
    assert dofs <= set(range(1, 7))


def test_schema_rejects_a_typo() -> None:
    spec = aaria.load_spec("aaria-v0")
    spec["robot"]["joints"][0]["dampnig"] = 1.0
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(spec, SCHEMA)


def test_sampling_is_deterministic_and_varied() -> None:
    spec = aaria.load_spec("aaria-v0")["robot"]
    a = [aaria.Robot.sample(spec, seed=s).to_json() for s in range(20)]
    b = [aaria.Robot.sample(spec, seed=s).to_json() for s in range(20)]
    assert a == b
    assert len(set(a)) == 20


def test_simulation_of_the_thesis_beam_reaches_terminal_velocity() -> None:
    # 1 N·m/(deg/s) on a short light beam (b/I ≈ 1.3e4 s⁻¹) under 50 N·m, no gravity: qd → tau/b.
    beam = {
        "gravity": [0, 0, 0],
        "joints": [{"type": "revolute", "damping": 57.3, "link": {"density": 1000, "width": 0.04, "height": 0.04, "radius": 0.02}}],
        "tool": {"a": 0.2},
    }
    robot = aaria.Robot.from_json(beam)
    run = robot.simulate([0.0], [0.0], [50.0], 1000, dt=1e-3)
    assert np.all(np.isfinite(run["qd"]))
    assert run["qd"][-1, 0] == pytest.approx(50.0 / 57.3, rel=1e-9)
    assert run["q"].shape == (1001, 1) and run["t"][-1] == pytest.approx(1.0)


def test_energy_is_conserved_by_an_undamped_simulation() -> None:
    spec = aaria.load_spec("aaria-v0")["robot"]
    for seed in range(5):
        robot = aaria.Robot.sample(spec, seed=seed)
        desc = json.loads(robot.to_json())
        for j in desc["joints"]:
            j.pop("damping", None)
            j.pop("limits", None)
        robot = aaria.Robot.from_json(desc)
        n = robot.dof
        run = robot.simulate(np.zeros(n), np.full(n, 0.5), np.zeros(n), 200, dt=1e-3, substeps=5)
        kinetic, potential = robot.energy(run["q"], run["qd"])
        total = kinetic + potential
        assert kinetic.shape == (201,)
        assert np.ptp(total) < 1e-7 * max(1.0, np.ptp(kinetic)), (seed, np.ptp(total))


@pytest.mark.parametrize("path", sorted((ROOT / "benches").glob("*.json")), ids=lambda p: p.name)
def test_benchmark_specs_match_schema_and_build(path: Path) -> None:
    spec = json.loads(path.read_text())
    jsonschema.validate(spec, SCHEMA)
    venv = aaria.AariaVectorEnv(num_envs=2, spec=spec)
    obs, _ = venv.reset(seed=0)
    assert obs.shape == venv.observation_space.shape


def test_robot_sample_takes_a_shipped_spec_name_as_everything_else_does() -> None:
    by_name = aaria.Robot.sample("aaria-v0", seed=3)
    assert by_name.to_json() == aaria.Robot.sample(aaria.load_spec("aaria-v0"), seed=3).to_json()
    with pytest.raises(aaria.SpecError, match="aaria-v9"):
        aaria.Robot.sample("aaria-v9")
