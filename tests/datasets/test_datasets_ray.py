"""The Ray backend: the same shards computed as tasks of a local Ray cluster started
here give the same bytes as a local run."""

from __future__ import annotations

import hashlib
from collections.abc import Iterator
from pathlib import Path

import pytest

import aaria
from aaria import datasets

ray = pytest.importorskip("ray")


@pytest.fixture(scope="module")
def local_ray() -> Iterator[None]:
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    yield
    ray.shutdown()


def test_ray_backend_output_equals_a_local_run(tmp_path: Path, local_ray: None) -> None:
    spec = aaria.load_spec("thesis-swing")
    spec["simulation"]["duration"] = 0.5
    spec["sensing"] = {"encoder_resolution": 1e-4, "derivatives": "differentiated"}
    local = datasets.generate(spec, 7, tmp_path / "local", seed=3, shard_episodes=2, progress=False)
    remote = datasets.generate(spec, 7, tmp_path / "ray", seed=3, shard_episodes=2, backend="ray", progress=False)

    def digest(path: Path) -> dict[str, str]:
        return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(path.iterdir()) if p.is_file()}

    assert digest(remote) == digest(local)


def test_a_ray_task_receives_a_robot(local_ray: None) -> None:
    """Robots pickle, so they travel to Ray workers and compute the same there."""
    import numpy as np

    robot = aaria.Robot.sample(aaria.spec_path("aaria-v0"), seed=4)
    q = np.full(robot.dof, 0.1)

    @ray.remote
    def mass_matrix(r: aaria.Robot, q: np.ndarray) -> np.ndarray:
        return r.mass_matrix(q)

    assert np.array_equal(ray.get(mass_matrix.remote(robot, q)), robot.mass_matrix(q))
