"""Robots of published arms, shipped as spec files in the native core (``crates/robot/presets/*.json``,
written by ``scripts/make_presets.py`` from their sources): each has a ``name``, a ``description``
that cites where every number comes from, and its concrete ``robot`` section (docs/urdf.md,
"Presets")."""

from __future__ import annotations

import json
from typing import Any

from aaria import _core


def preset_names() -> list[str]:
    """Names of the shipped presets, e.g. ``["panda", "puma560", "ur5"]``."""
    return list(_core.Robot.presets())


def preset(name: str) -> dict[str, Any]:
    """The preset ``name`` as a dict (``name``, ``description``, ``robot``); an unknown name is a
    :class:`aaria.SpecError` at ``robot``."""
    data: dict[str, Any] = json.loads(_core.Robot.preset_text(name))
    return data


def robot_json(name: str) -> str:
    """The concrete robot of preset ``name`` as JSON text."""
    return json.dumps(preset(name)["robot"])
