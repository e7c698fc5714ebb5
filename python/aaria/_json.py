"""Turns what users pass as a robot or spec (JSON text, dict, path) into JSON text."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from aaria.errors import SpecError


def _first_not_json(value: Any, path: str = "") -> tuple[str, str] | None:
    """The path of the first value in `value` that JSON cannot hold, and why: a non-finite
    number, or a value that is not a number, text, bool, None, list or dict with text keys
    (numpy scalars and arrays are numbers and lists)."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    elif isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return path or ".", "must be finite"
    if value is None or isinstance(value, (str, bool, int, float)):
        return None
    if isinstance(value, dict):
        for key, item in value.items():
            if not isinstance(key, str):
                return path or ".", f"has a key {key!r} that is not text"
            found = _first_not_json(item, f"{path}.{key}" if path else key)
            if found:
                return found
        return None
    if isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            found = _first_not_json(item, f"{path}[{i}]")
            if found:
                return found
        return None
    return path or ".", f"cannot be JSON ({type(value).__name__})"


def _plain(value: Any) -> Any:
    """numpy scalars and arrays as the Python numbers and lists JSON writes."""
    if isinstance(value, (np.ndarray, np.generic)):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON")


def dumps(document: Any) -> str:
    """JSON text of a document given as Python values (numpy numbers and arrays allowed); a
    value JSON cannot hold is a :class:`SpecError` at its path."""
    bad = _first_not_json(document)
    if bad:
        raise _error(*bad)
    return json.dumps(document, default=_plain)


def _error(path: str, message: str) -> SpecError:
    """A SpecError at `path`; the document itself (path ``.``) is not named in the message."""
    err = SpecError(message if path == "." else f"{path}: {message}")
    err.path = path
    return err


#: What may come before a text's first character: white space and a byte-order mark.
_BLANK = " \t\r\n\ufeff"


def is_json_text(source: Any) -> bool:
    """True when `source` is JSON object text (its first character, after white space and a
    byte-order mark, is ``{``) rather than a name or a path."""
    return isinstance(source, str) and source.lstrip(_BLANK).startswith("{")


def _read_text(path: Path, field: str, text_kind: str, utf8_note: str) -> str:
    """The UTF-8 text of the file `path`; errors are SpecErrors at `field` (`text_kind` names what
    a string that is not a path should have been)."""
    try:
        return path.read_text(encoding="utf-8-sig")  # a byte-order mark some editors write is dropped
    except OSError as exc:
        raise _error(field, f"cannot read {str(path)!r}: {exc.strerror or exc}") from exc
    except ValueError as exc:  # a NUL character: neither text nor a path
        raise _error(field, f"{str(path)[:40]!r} is neither {text_kind} nor a file path ({exc})") from exc
    except UnicodeDecodeError as exc:
        raise _error(field, f"{str(path)!r} is not UTF-8 text{utf8_note}: {exc.reason} at byte {exc.start}") from exc


def json_text(source: Any) -> str:
    """JSON text of ``source``: a JSON string, a mapping, or a path (str or PathLike) to a file."""
    if isinstance(source, dict):
        return dumps(source)
    if is_json_text(source):
        return source.lstrip(_BLANK)
    if isinstance(source, (str, os.PathLike)):
        return _read_text(Path(source), ".", "JSON text (which starts with '{')", " (a JSON spec is)")
    raise _error(".", f"expected JSON text, a dict or a path, got {type(source).__name__}")


def urdf_text(source: Any) -> str:
    """URDF text of ``source``: XML text (starting with ``<``) or a path (str or PathLike) to a file."""
    if isinstance(source, str) and source.lstrip(_BLANK).startswith("<"):
        return source.lstrip(_BLANK)
    if isinstance(source, (str, os.PathLike)):
        return _read_text(Path(source), "urdf", "URDF text (which starts with '<')", "")
    raise _error("urdf", f"expected URDF text or a path, got {type(source).__name__}")
