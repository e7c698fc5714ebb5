"""The shipped specs, JSON files in this package (``python/aaria/specs/*.json``; the repository's
``envs/`` links to them), and :func:`spec_text`, the one resolver of a spec argument."""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from aaria._json import is_json_text, json_text
from aaria.errors import ArgumentError, SpecError

_SHIPPED = Path(__file__).parent


def spec_names() -> list[str]:
    """Names of the shipped specs, e.g. ``["aaria-v0", ...]``."""
    return sorted(p.stem for p in _SHIPPED.glob("*.json"))


def spec_path(name_or_path: str | Path) -> Path:
    """Path of a shipped spec by name (``"aaria-v0"``), or the given path if it is a file."""
    if not isinstance(name_or_path, (str, os.PathLike)):
        err = SpecError(f"expected a shipped spec's name or a path, got {type(name_or_path).__name__}")
        err.path = "."
        raise err
    candidate = Path(name_or_path)
    if candidate.is_file():
        return candidate
    shipped = _SHIPPED / f"{name_or_path}.json"
    if shipped.is_file():
        return shipped
    err = SpecError(f"no spec file {str(name_or_path)!r} and no shipped spec of that name (have {spec_names()})")
    err.path = "."
    raise err


def load_spec(name_or_path: str | Path) -> dict[str, Any]:
    """The spec as a dict."""
    path = spec_path(name_or_path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        err = SpecError(f"{path.name} is not JSON: {exc}")
        err.path = "."
        raise err from exc
    if not isinstance(data, dict):
        err = SpecError(f"{path.name} must hold a JSON object")
        err.path = "."
        raise err
    return data


def spec_text(
    spec: str | Path | dict[str, Any],
    observation: Sequence[str] | dict[str, Any] | None = None,
    robot: Any = None,
) -> str:
    """JSON text of a spec given as a shipped name, a path, JSON text or a dict: the one place a
    spec argument is turned into text. The native resolver (``aaria_robot::resolve_spec``) then
    does the rest: a robot section that names a ``preset`` or a ``urdf`` (a relative path is
    relative to the spec file) becomes the ``nominal`` robot the native code reads;
    ``observation`` as a sequence of part names replaces the spec's observation parts (its
    history and statistics stay), as a dict the whole ``observation`` section; ``robot``
    replaces the spec's robot section: a preset name (``"panda"``, see
    ``aaria.Robot.presets()``), an :class:`aaria.Robot`, a robot section (a dict with ``joints``,
    numbers or distributions), or a robot randomised around a nominal one: ``{"preset": "panda"
    | "urdf": path, "base": link, "tip": link, "randomise": {...}}`` (docs/urdf.md). When
    ``robot`` is a real arm (a preset, a URDF, an :class:`aaria.Robot`, a ``nominal`` section),
    IMUs the spec places at ``distances`` from each joint (chosen so that random rods do not give
    their length away; they need not fit a real arm's short links) are placed at as many evenly
    spread ``fractions`` of each link instead (``k / (n + 1)``, k = 1..n)."""
    from aaria import _core

    if not isinstance(spec, (str, os.PathLike, dict)):
        raise ArgumentError(f"spec: expected a shipped spec name, a path, JSON text or a dict, got {type(spec).__name__}")
    if (
        observation is not None
        and not isinstance(observation, dict)
        and (isinstance(observation, str) or not isinstance(observation, Sequence) or not all(isinstance(p, str) for p in observation))
    ):
        raise ArgumentError(f"observation: expected a list of part names or an observation section (dict), got {observation!r}")
    if robot is not None and not isinstance(robot, (str, dict, _core.Robot)):
        raise ArgumentError(f"robot: expected a preset name, an aaria.Robot or a robot section (dict), got {type(robot).__name__}")
    folder = None  # a spec file's folder: a relative "urdf" path in it is relative to the file
    if isinstance(spec, dict) or is_json_text(spec):
        text = json_text(spec)
    else:
        path = spec_path(spec)
        text, folder = json_text(path), path.parent
    if isinstance(robot, _core.Robot):
        robot = {"nominal": json.loads(robot.to_json())}
    return _core.resolve_spec(text, folder, robot, None if observation is None else observation if isinstance(observation, dict) else list(observation))


def check_spec(spec: str | Path | dict[str, Any]) -> None:
    """Checks a whole spec (a shipped name, a path, JSON text or a dict) as every part of Aaria
    reads it: its sections (an unknown top-level key is an error, with the name meant), the
    simulation, action, task, IMU, observation, excitation and sensing settings, and a robot
    drawn with seed 0. Raises :class:`SpecError` whose ``path`` names the offending field."""
    from aaria import _core

    _core.check_spec(spec_text(spec))
