"""What the env classes read from the native batch: spaces, control rate, seeds, names."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
from gymnasium import spaces

from aaria import _core

SEED_BOUND = 2**63


def spaces_of(batch: _core.Batch) -> tuple[spaces.Box, spaces.Box]:
    """The observation and action spaces, from the native layout's bounds."""
    low, high = batch.observation_bounds()
    obs = spaces.Box(low, high, dtype=np.float32)
    act = spaces.Box(np.float32(-1.0), np.float32(1.0), (batch.action_dim,), dtype=np.float32)
    return obs, act


def control_fps(batch: _core.Batch) -> int:
    """Control steps per second: real-time playback of the frames."""
    return max(1, round(1.0 / float(batch.control_dt)))


def draw_seed(rng: np.random.Generator) -> int:
    return int(rng.integers(0, SEED_BOUND))


def spec_name(spec: Any) -> str:
    """A short name of a spec for ``repr``: the shipped name, a path, or the spec's ``name``."""
    if isinstance(spec, dict):
        return str(spec.get("name", "<dict>"))
    if isinstance(spec, str) and spec.lstrip().startswith("{"):
        return str(json.loads(spec).get("name", "<json>"))
    return str(spec)
