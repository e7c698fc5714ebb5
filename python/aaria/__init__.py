"""Aaria: random robot manipulators from modified Denavit-Hartenberg tables, simulated exactly
and fast, streamed to learning code.

>>> import aaria
>>> robot = aaria.Robot.sample(aaria.spec_path("aaria-v0"), seed=0)   # doctest: +SKIP
"""

from __future__ import annotations

from aaria._core import Imu, Robot, __version__
from aaria._env import AariaEnv, AariaExciteEnv, AariaReachEnv, AariaSysidEnv, AariaSysidV1Env, AariaVectorEnv
from aaria.errors import (
    AariaError,
    ArgumentError,
    DatasetError,
    MissingDependencyError,
    NoDisplayError,
    NonFiniteError,
    ShapeError,
    SimulationDiverged,
    SingularError,
    SpecError,
)
from aaria.specs import check_spec, load_spec, spec_names, spec_path


def _register() -> None:
    """Registers the environment ids with Gymnasium (on ``import aaria``)."""
    import gymnasium

    ids = [
        ("Aaria-v0", "aaria-v0", "AariaSysidEnv"),
        ("Aaria-v1", "aaria-v1", "AariaSysidV1Env"),
        ("AariaExcite-v0", "aaria-excite-v0", "AariaExciteEnv"),
        ("AariaReach-v0", "aaria-reach-v0", "AariaReachEnv"),
    ]
    for env_id, spec, cls in ids:
        gymnasium.register(
            id=env_id,
            entry_point=f"aaria._env:{cls}",
            vector_entry_point="aaria._env:AariaVectorEnv",
            max_episode_steps=_core.Batch.spec_episode_steps(_json_text(spec_path(spec))),
            kwargs={"spec": spec},
        )


from aaria import _core  # noqa: E402
from aaria._json import json_text as _json_text  # noqa: E402

_register()

from aaria import datasets  # noqa: E402

__all__ = [
    "AariaEnv",
    "AariaError",
    "AariaExciteEnv",
    "AariaReachEnv",
    "AariaSysidEnv",
    "AariaSysidV1Env",
    "AariaVectorEnv",
    "ArgumentError",
    "DatasetError",
    "MissingDependencyError",
    "Imu",
    "NoDisplayError",
    "NonFiniteError",
    "Robot",
    "ShapeError",
    "SimulationDiverged",
    "SingularError",
    "SpecError",
    "__version__",
    "check_spec",
    "datasets",
    "load_spec",
    "spec_names",
    "spec_path",
]
