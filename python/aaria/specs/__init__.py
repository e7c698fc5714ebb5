"""The shipped specs, JSON files in this package (``python/aaria/specs/*.json``; the repository's
``envs/`` links to them), and :func:`spec_text`, the one resolver of a spec argument."""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from aaria._json import dumps, is_json_text, json_text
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
    spec argument is resolved. ``observation`` as a sequence of part names replaces the spec's
    observation parts (its history and statistics stay); as a dict it replaces the whole
    ``observation`` section (``parts``, ``history``, ``statistics``). ``robot`` replaces the
    spec's robot section (see :func:`robot_section`); a robot section that names a ``preset`` or
    a ``urdf`` is resolved into the ``nominal`` robot the native code reads. When ``robot`` is a
    real arm (a preset, a URDF, an :class:`aaria.Robot`, a ``nominal`` section), IMUs the spec
    places at ``distances`` from each joint (chosen so that random rods do not give their length
    away; they need not fit a real arm's short links) are placed at as many evenly spread
    ``fractions`` of each link instead (see :func:`real_robot_imu`)."""
    if not isinstance(spec, (str, os.PathLike, dict)):
        raise ArgumentError(f"spec: expected a shipped spec name, a path, JSON text or a dict, got {type(spec).__name__}")
    if (
        observation is not None
        and not isinstance(observation, dict)
        and (isinstance(observation, str) or not isinstance(observation, Sequence) or not all(isinstance(p, str) for p in observation))
    ):
        raise ArgumentError(f"observation: expected a list of part names or an observation section (dict), got {observation!r}")
    folder = None  # a spec file's folder: a relative "urdf" path in it is relative to the file
    if isinstance(spec, dict) or is_json_text(spec):
        text = json_text(spec)
    else:
        path = spec_path(spec)
        text, folder = json_text(path), path.parent
    if observation is None and robot is None and '"preset"' not in text and '"urdf"' not in text:
        return text  # nothing to change: no need to parse it here
    try:
        document = json.loads(text)
    except json.JSONDecodeError:
        return text  # not JSON: the native parser's SpecError names the place
    if not isinstance(document, dict):
        return text
    if robot is not None:
        document["robot"] = robot_section(robot)
        if "nominal" in document["robot"] and isinstance(document.get("imu"), dict):
            document["imu"] = real_robot_imu(document["imu"])
    elif _names_a_robot(document.get("robot")):
        document["robot"] = robot_section(_relative_to(document["robot"], folder))
    elif observation is None:
        return text  # an IMU preset, not a robot's: the text as it was
    if observation is None:
        return dumps(document)
    if isinstance(observation, dict):
        document["observation"] = dict(observation)
    elif isinstance(observation, str) or not all(isinstance(p, str) for p in observation):
        raise ArgumentError(f"observation: expected a sequence of part names or an observation dict, got {observation!r}")
    else:
        document["observation"] = {**document.get("observation", {}), "parts": list(observation)}
    return dumps(document)


def real_robot_imu(imu: dict[str, Any]) -> dict[str, Any]:
    """The IMU section of a spec put on a real arm: a placement at ``distances`` becomes one at as
    many evenly spread ``fractions`` of each link (``k / (n + 1)``, k = 1..n: 1/3 and 2/3 for
    the two sensors of ``aaria-v0``); any other placement is kept."""
    if imu.get("placement") != "distances" or not isinstance(imu.get("values"), list):
        return imu
    n = len(imu["values"])
    return {**imu, "placement": "fractions", "values": [k / (n + 1) for k in range(1, n + 1)]}


def _relative_to(robot: dict[str, Any], folder: Path | None) -> dict[str, Any]:
    """`robot` with a relative ``urdf`` path made relative to `folder` (the spec file's)."""
    urdf = robot.get("urdf")
    if folder is None or not isinstance(urdf, str) or urdf.lstrip().startswith("<") or Path(urdf).is_absolute():
        return robot
    return {**robot, "urdf": str(folder / urdf)}


def _names_a_robot(robot: Any) -> bool:
    """Whether a spec's robot section names a ``preset`` or a ``urdf`` to resolve."""
    return isinstance(robot, dict) and ("preset" in robot or "urdf" in robot)


def robot_section(robot: Any) -> dict[str, Any]:
    """A spec's robot section from what a user passes as ``robot``: a preset name (``"panda"``,
    see ``aaria.Robot.presets()``), an :class:`aaria.Robot`, a robot section (a dict with
    ``joints``, numbers or distributions), or a robot randomised around a nominal one:
    ``{"preset": "panda" | "urdf": path, "base": link, "tip": link, "randomise": {...}}``
    (docs/urdf.md) — the preset or URDF becomes its ``nominal`` robot."""
    from aaria import _core, presets

    if isinstance(robot, str):
        return {"nominal": presets.preset(robot)["robot"]}
    if isinstance(robot, _core.Robot):
        return {"nominal": json.loads(robot.to_json())}
    if not isinstance(robot, dict):
        raise ArgumentError(f"robot: expected a preset name, an aaria.Robot or a robot section (dict), got {type(robot).__name__}")
    if sum(key in robot for key in ("preset", "urdf", "nominal")) > 1:
        raise _spec_error("robot", "give one of preset, urdf and nominal, not several")
    if "preset" in robot:
        rest = {k: v for k, v in robot.items() if k != "preset"}
        return {"nominal": presets.preset(robot["preset"])["robot"], **rest}
    if "urdf" in robot:
        chain = {k: robot.get(k) for k in ("base", "tip")}
        rest = {k: v for k, v in robot.items() if k not in ("urdf", "base", "tip")}
        return {"nominal": json.loads(_core.Robot.from_urdf(robot["urdf"], **chain).to_json()), **rest}
    return dict(robot)


def _spec_error(path: str, message: str) -> SpecError:
    err = SpecError(f"{path}: {message}")
    err.path = path
    return err


def check_spec(spec: str | Path | dict[str, Any]) -> None:
    """Checks a whole spec (a shipped name, a path, JSON text or a dict) as every part of Aaria
    reads it: its sections (an unknown top-level key is an error, with the name meant), the
    simulation, action, task, IMU, observation, excitation and sensing settings, and a robot
    drawn with seed 0. Raises :class:`SpecError` whose ``path`` names the offending field."""
    from aaria import _core

    _core.check_spec(spec_text(spec))
