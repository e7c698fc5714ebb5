"""Robots of published arms, shipped as spec files (``python/aaria/presets/*.json``, written by
``scripts/make_presets.py`` from their sources): each has a ``name``, a ``description`` that cites
where every number comes from, and its concrete ``robot`` section (docs/urdf.md, "Presets")."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from aaria.errors import SpecError

_HERE = Path(__file__).parent


def preset_names() -> list[str]:
    """Names of the shipped presets, e.g. ``["panda", "puma560", "ur5"]``."""
    return sorted(p.stem for p in _HERE.glob("*.json"))


def preset(name: str) -> dict[str, Any]:
    """The preset ``name`` as a dict (``name``, ``description``, ``robot``)."""
    path = _HERE / f"{name}.json"
    if not (isinstance(name, str) and name in preset_names()):
        err = SpecError(f"robot: unknown preset {name!r}, expected one of {preset_names()}")
        err.path = "robot"
        raise err
    data: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    return data


def robot_json(name: str) -> str:
    """The concrete robot of preset ``name`` as JSON text."""
    return json.dumps(preset(name)["robot"])
