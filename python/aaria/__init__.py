"""Aaria: random robot manipulators from modified Denavit-Hartenberg tables, simulated exactly
and fast, streamed to learning code.

>>> import aaria
>>> robot = aaria.Robot.sample(aaria.spec_path("aaria-v0"), seed=0)   # doctest: +SKIP
"""

from __future__ import annotations

from aaria._core import Imu, Robot, __version__
from aaria.envs import AariaActiveEnv, AariaEnv, AariaExciteEnv, AariaReachEnv, AariaSysidEnv, AariaSysidV1Env, AariaVectorEnv
from aaria.envs import register as _register
from aaria.errors import (
    AariaError,
    ArgumentError,
    DatasetError,
    InternalError,
    MissingDependencyError,
    NoDisplayError,
    NonFiniteError,
    ShapeError,
    SimulationDiverged,
    SingularError,
    SpecError,
)
from aaria.specs import check_spec, load_spec, spec_names, spec_path

_register()

from aaria import datasets, presets  # noqa: E402  (after the envs are registered)

__all__ = [
    "AariaEnv",
    "AariaError",
    "AariaActiveEnv",
    "AariaExciteEnv",
    "AariaReachEnv",
    "AariaSysidEnv",
    "AariaSysidV1Env",
    "AariaVectorEnv",
    "ArgumentError",
    "DatasetError",
    "InternalError",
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
    "presets",
    "spec_names",
    "spec_path",
]


def __getattr__(name: str) -> object:
    """``aaria.learn`` (and the other optional modules) on first use: they import torch or
    others only then."""
    import importlib

    if name in ("learn", "identify", "calibration", "sysid", "sb3", "minari", "excite"):
        try:
            return importlib.import_module(f"aaria.{name}")
        except ImportError as exc:  # an optional dependency is missing: hasattr() says False
            raise AttributeError(f"aaria.{name} is not available: {exc}") from exc
    raise AttributeError(f"module 'aaria' has no attribute {name!r}")
