"""Shared fixtures: random but physically valid MDH robots as JSON dicts; Aaria-v0 made without
Gymnasium's out-of-date warning."""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest


@pytest.fixture(autouse=True)
def _aaria_v0_is_tested_as_it_was() -> Iterator[None]:
    """The suite keeps testing Aaria-v0, which Gymnasium reports as out of date now that v1 exists
    (a DeprecationWarning on every ``gym.make("Aaria-v0")``, which ``-W error`` would make an
    error). Only that message is silenced, inside each test."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=r".*The environment Aaria-v0 is out of date", category=DeprecationWarning)
        yield


def random_inertia(rng: np.random.Generator, mass: float) -> np.ndarray:
    """A valid inertia about the COM: from a positive second-moment diagonal, randomly rotated."""
    s = rng.uniform(0.001, 0.05, 3) * mass
    moments = np.array([s[1] + s[2], s[0] + s[2], s[0] + s[1]])
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return q @ np.diag(moments) @ q.T


def random_robot(rng: np.random.Generator, dof: int | None = None) -> dict[str, Any]:
    """A random serial robot of 1-6 mixed revolute/prismatic joints with damping."""
    dof = int(rng.integers(1, 7)) if dof is None else dof
    joints = []
    for _ in range(dof):
        mass = float(rng.uniform(0.2, 5.0))
        joints.append(
            {
                "type": "prismatic" if rng.random() < 0.35 else "revolute",
                "alpha": float(rng.uniform(-np.pi, np.pi)),
                "a": float(rng.uniform(-0.5, 0.5)),
                "theta": float(rng.uniform(-np.pi, np.pi)),
                "d": float(rng.uniform(-0.5, 0.5)),
                "mass": mass,
                "com": rng.uniform(-0.3, 0.3, 3).tolist(),
                "inertia": random_inertia(rng, mass).tolist(),
                "damping": float(rng.uniform(0.0, 2.0)),
            }
        )
    gravity = rng.normal(size=3)
    gravity *= 9.81 / np.linalg.norm(gravity)
    return {
        "gravity": gravity.tolist(),
        "joints": joints,
        "tool": {"alpha": 0.3, "a": 0.1, "theta": -0.2, "d": 0.05},
        "payload": {"mass": float(rng.uniform(0.0, 2.0)), "com": [0.01, 0.0, 0.02]},
    }


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


# The learning tests take minutes each (test_sysid_learns most of the suite's time): first, so that
# on two workers (scripts/test runs `pytest -n 2 --dist worksteal`) the rest of the suite runs
# beside them, the other worker taking its tests, instead of after them.
LEARNING_TESTS = ("test_sysid_learns.py", "test_excite_learns.py", "test_ppo_learns.py", "test_learn.py")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    def rank(item: pytest.Item) -> int:
        return LEARNING_TESTS.index(item.path.name) if item.path.name in LEARNING_TESTS else len(LEARNING_TESTS)

    items.sort(key=rank)
