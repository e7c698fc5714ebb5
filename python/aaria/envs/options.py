"""The ``options`` of ``reset``: a given robot, changed parameters of the drawn one (set by the
native reset), an initial state."""

from __future__ import annotations

from typing import Any

import numpy as np

from aaria import _core
from aaria._json import dumps, json_text
from aaria.errors import ArgumentError

RESET_OPTIONS = ("robot", "parameters", "q", "qd", "reset_mask")


def start_options(options: dict[str, Any] | None) -> dict[str, Any]:
    """The keyword arguments of ``Batch.reset`` that `options` asks for: ``robot`` (a robot spec
    as JSON text) from ``options["robot"]``, or ``parameters``, the fields of
    ``options["parameters"]`` (path -> value) the native reset sets in the robot the episode's
    seed draws (every other value stays as drawn), and the initial state ``q``, ``qd`` (a missing
    one is zeros)."""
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
        out["parameters"] = dumps([[str(path), value] for path, value in parameters.items()])
    if "q" in options or "qd" in options:
        try:
            given = [np.asarray(options[k], dtype=np.float64).ravel() for k in ("q", "qd") if k in options]
        except (TypeError, ValueError) as exc:
            raise ArgumentError(f"options['q'], options['qd']: must be sequences of numbers ({exc})") from None
        size = given[0].size
        out["q"] = [float(v) for v in np.asarray(options.get("q", np.zeros(size)), dtype=np.float64).ravel()]
        out["qd"] = [float(v) for v in np.asarray(options.get("qd", np.zeros(size)), dtype=np.float64).ravel()]
    return out
