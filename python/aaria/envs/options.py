"""The ``options`` of ``reset``: a given robot, changed parameters of the drawn one, an initial state."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from aaria import _core
from aaria._json import dumps, json_text
from aaria.errors import ArgumentError

RESET_OPTIONS = ("robot", "parameters", "q", "qd", "reset_mask")


def set_field(robot: dict[str, Any], path: str, value: Any) -> None:
    """Sets the field at `path` (``joints[1].a``, ``payload.mass``: a path in the concrete robot
    JSON, as ``info["robot"]`` shows it) of `robot` to `value`; every part of the path but the
    last must exist."""
    node: Any = robot
    parts = path.replace("[", ".[").split(".")
    for k, part in enumerate(parts):
        last = k == len(parts) - 1
        key: Any = int(part[1:-1]) if part.startswith("[") and part.endswith("]") else part
        if isinstance(key, int):
            if not isinstance(node, list) or not -len(node) <= key < len(node):
                raise ArgumentError(f"options['parameters']: {path!r}: the spec's robot has no {part} there")
        elif not isinstance(node, dict) or not key or (not last and key not in node):
            raise ArgumentError(f"options['parameters']: {path!r}: the spec's robot has no field {part!r} there")
        if last:
            node[key] = value
        else:
            node = node[key]


def start_options(spec: str, options: dict[str, Any] | None, seed: int | None) -> dict[str, Any]:
    """The keyword arguments of ``Batch.reset`` that `options` asks for: ``robot`` (a robot spec
    as JSON text) from ``options["robot"]``, or the robot `seed` draws from `spec` with the fields
    of ``options["parameters"]`` set (every other value stays as drawn), and the initial state
    ``q``, ``qd`` (a missing one is zeros)."""
    options = options or {}
    if not isinstance(options, dict):
        raise ArgumentError(f"options: expected a dict, got {type(options).__name__}")
    unknown = sorted(set(options) - set(RESET_OPTIONS))
    if unknown:
        raise ArgumentError(f"options: unknown keys {unknown}, expected some of {list(RESET_OPTIONS)}")
    out: dict[str, Any] = {}
    if "robot" in options and "parameters" in options:
        raise ArgumentError("options: give 'robot' or 'parameters', not both")
    if "robot" in options:
        robot = options["robot"]
        out["robot"] = robot.to_json() if isinstance(robot, _core.Robot) else json_text(robot)
    if "parameters" in options:
        parameters = options["parameters"]
        if not isinstance(parameters, dict):
            raise ArgumentError("options['parameters']: expected a dict of field path -> value")
        if seed is None:
            raise ArgumentError("options['parameters']: needs the episode's seed (the robot it draws is changed)")
        robot = json.loads(_core.Robot.sample(spec, seed=seed).to_json())
        for path, value in parameters.items():
            set_field(robot, str(path), value)
        out["robot"] = dumps(robot)
    if "q" in options or "qd" in options:
        try:
            given = [np.asarray(options[k], dtype=np.float64).ravel() for k in ("q", "qd") if k in options]
        except (TypeError, ValueError) as exc:
            raise ArgumentError(f"options['q'], options['qd']: must be sequences of numbers ({exc})") from None
        size = given[0].size
        out["q"] = [float(v) for v in np.asarray(options.get("q", np.zeros(size)), dtype=np.float64).ravel()]
        out["qd"] = [float(v) for v in np.asarray(options.get("qd", np.zeros(size)), dtype=np.float64).ravel()]
    return out
