"""What the env classes read from the native batch: spaces, control rate, seeds, names."""

from __future__ import annotations

import json
import numbers
from typing import Any

import numpy as np
from gymnasium import spaces

from aaria import _core
from aaria._json import is_json_text, json_text
from aaria.errors import ArgumentError, NonFiniteError, ShapeError

SEED_BOUND = 2**63


def spaces_of(batch: _core.Batch) -> tuple[spaces.Box, spaces.Box]:
    """The observation and action spaces, from the native layout's bounds."""
    low, high = batch.observation_bounds()
    obs = spaces.Box(low, high, dtype=np.float32)
    act = spaces.Box(np.float32(-1.0), np.float32(1.0), (batch.action_dim,), dtype=np.float32)
    return obs, act


def checked_actions(actions: Any, shape: tuple[int, ...], name: str) -> np.ndarray:
    """`actions` as the C-contiguous float32 array of `shape` the native step reads, clipped to
    the action space [-1, 1] (which the native step does too, so values beyond float32's range
    are clipped, not turned into infinity). What is not an array of real numbers of that shape is
    a :class:`ShapeError` (complex, text, ragged, object); NaN or infinity a :class:`NonFiniteError`."""
    if type(actions) is np.ndarray and actions.dtype == np.float32 and actions.shape == shape:
        # What a policy gives: the native step checks finiteness (naming the entry) and clips.
        return actions if actions.flags.c_contiguous else np.ascontiguousarray(actions)
    try:
        a = np.asarray(actions)
    except (ValueError, TypeError) as exc:
        raise ShapeError(f"{name}: cannot be read as an array of shape {shape} ({exc})") from None
    if a.dtype.kind not in "biuf":
        raise ShapeError(f"{name}: must hold real numbers, got dtype {a.dtype}")
    if a.shape != shape:
        raise ShapeError(f"{name}: expected shape {shape}, got {a.shape}")
    if a.dtype.kind == "f" and not (finite := np.isfinite(a)).all():
        raise NonFiniteError(f"{name}: value {int(np.argmin(finite.reshape(-1)))} is not finite")
    return np.ascontiguousarray(np.clip(a, -1.0, 1.0), dtype=np.float32)


def control_fps(batch: _core.Batch) -> int:
    """Control steps per second: real-time playback of the frames."""
    return max(1, round(1.0 / float(batch.control_dt)))


def draw_seed(rng: np.random.Generator) -> int:
    return int(rng.integers(0, SEED_BOUND))


def checked_seed(seed: Any, name: str = "seed") -> int | None:
    """`seed` as an int in [0, 2**63) (a Python or numpy integer), or None; anything else is an
    :class:`aaria.ArgumentError` naming the argument. Seeds are 63-bit everywhere (datasets
    store them as int64)."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or not 0 <= int(seed) < SEED_BOUND:
        raise ArgumentError(f"{name}: must be an integer in [0, 2**63) or None, got {seed!r}")
    return int(seed)


def checked_flag(value: Any, name: str) -> bool:
    """`value` as a bool (a Python or numpy bool); anything else, text such as ``'no'`` or a
    number included, is an :class:`aaria.ArgumentError` naming the argument."""
    if not isinstance(value, (bool, np.bool_)):
        raise ArgumentError(f"{name}: expected True or False, got {value!r}")
    return bool(value)


def checked_options(options: Any) -> dict[str, Any]:
    """`options` of ``reset`` as a dict (None is empty); anything else is an ArgumentError."""
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise ArgumentError(f"options: expected a dict, got {type(options).__name__}")
    return options


def spec_name(spec: Any) -> str:
    """A short name of a spec for ``repr``: the shipped name, a path, or the spec's ``name``."""
    if isinstance(spec, dict):
        return str(spec.get("name", "<dict>"))
    if is_json_text(spec):
        try:
            document = json.loads(json_text(spec))
        except json.JSONDecodeError:
            return "<json>"  # the spec's own parse names the fault
        return str(document.get("name", "<json>")) if isinstance(document, dict) else "<json>"
    return str(spec)
