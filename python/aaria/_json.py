"""Turns what users pass as a robot or spec (JSON text, dict, path) into JSON text."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from aaria.errors import SpecError


def dumps(document: Any) -> str:
    """JSON text of a document given as Python values (numpy numbers and arrays allowed); a
    value JSON cannot hold is a :class:`SpecError` at its path."""
    from aaria import _core

    return _core.json_dumps(document)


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
