"""Turns what users pass as a robot or spec (JSON text, dict, path) into JSON text."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

from aaria.errors import SpecError


def _first_non_finite(value: Any, path: str = "") -> str | None:
    if isinstance(value, float) and not math.isfinite(value):
        return path or "."
    if isinstance(value, dict):
        for key, item in value.items():
            found = _first_non_finite(item, f"{path}.{key}" if path else str(key))
            if found:
                return found
    if isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            found = _first_non_finite(item, f"{path}[{i}]")
            if found:
                return found
    return None


def _error(path: str, message: str) -> SpecError:
    err = SpecError(f"{path}: {message}")
    err.path = path
    return err


def json_text(source: Any) -> str:
    """JSON text of ``source``: a JSON string, a mapping, or a path (str or PathLike) to a file."""
    if isinstance(source, dict):
        bad = _first_non_finite(source)
        if bad:
            raise _error(bad, "must be finite")
        return json.dumps(source)
    if isinstance(source, str) and source.lstrip().startswith("{"):
        return source
    if isinstance(source, (str, os.PathLike)):
        path = Path(source)
        try:
            return path.read_text(encoding="utf-8")
        except OSError as exc:
            raise _error(".", f"cannot read {str(path)!r}: {exc.strerror or exc}") from exc
        except ValueError as exc:  # a NUL character: neither JSON text nor a path
            raise _error(".", f"{str(path)[:40]!r} is neither JSON text (which starts with '{{') nor a file path ({exc})") from exc
        except UnicodeDecodeError as exc:
            raise _error(".", f"{str(path)!r} is not UTF-8 text (a JSON spec is): {exc.reason} at byte {exc.start}") from exc
    raise _error(".", f"expected JSON text, a dict or a path, got {type(source).__name__}")


def urdf_text(source: Any) -> str:
    """URDF text of ``source``: XML text (starting with ``<``) or a path (str or PathLike) to a file."""
    if isinstance(source, str) and source.lstrip().startswith("<"):
        return source
    if isinstance(source, (str, os.PathLike)):
        path = Path(source)
        try:
            return path.read_text(encoding="utf-8")
        except OSError as exc:
            raise _error("urdf", f"cannot read {str(path)!r}: {exc.strerror or exc}") from exc
        except ValueError as exc:  # a NUL character: neither XML text nor a path
            raise _error("urdf", f"{str(path)[:40]!r} is neither URDF text (which starts with '<') nor a file path ({exc})") from exc
        except UnicodeDecodeError as exc:
            raise _error("urdf", f"{str(path)!r} is not UTF-8 text: {exc.reason} at byte {exc.start}") from exc
    raise _error("urdf", f"expected URDF text or a path, got {type(source).__name__}")
