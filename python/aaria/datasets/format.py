"""The dataset directory's files: atomic writes with the user's permissions, the manifest's
versions and label layout, shard files, and the packing of labels into the native int/float
matrices and back. ``aaria teleop`` and ``aaria export`` write through the same functions."""

from __future__ import annotations

import importlib.metadata
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from aaria._core import DatasetGenerator

#: Version of the dataset directory format (``manifest.json``'s ``format``).
FORMAT = 1


def file_mode() -> int:
    """The mode a new file gets by the user's umask (0o644 under the usual 022): temporary files
    are made 0o600, which would leave a dataset unreadable to the user's group and others."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def temp_file(directory: Path, prefix: str) -> tuple[int, str]:
    """A new hidden temporary file in `directory` with the user's normal permissions."""
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=prefix, suffix=".tmp")
    os.fchmod(fd, file_mode())
    return fd, tmp


def atomic_write(path: Path, write: Callable[[Any], None], mode: str = "wb") -> None:
    """Writes through a temporary file in the same directory, flushed and renamed over `path`."""
    fd, tmp = temp_file(path.parent, f".{path.name}.")
    try:
        with os.fdopen(fd, mode) as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def versions() -> dict[str, str]:
    """The versions a manifest records: aaria, numpy and the directory format."""
    return {"aaria": importlib.metadata.version("aaria"), "numpy": np.__version__, "format": str(FORMAT)}


def label_layout(gen: DatasetGenerator) -> list[dict[str, Any]]:
    """The manifest's ``labels``: per label its name, shape, dtype, unit and offset in the native
    int or float matrix."""
    return [
        {"name": name, "shape": shape, "dtype": "int64" if kind == "int" else "float64", "unit": unit, "offset": offset}
        for name, shape, kind, unit, offset in gen.labels
    ]



def shard_ranges(episodes: int, size: int) -> list[tuple[int, int]]:
    """``(first episode, count)`` of each shard of `size` episodes."""
    return [(start, min(size, episodes - start)) for start in range(0, episodes, size)]


def shard_path(out: Path, index: int) -> Path:
    """The file of shard `index` while dataset `out` is being made."""
    return out / "shards" / f"shard-{index:06d}.npz"



def split_labels(layout: list[dict[str, Any]], ints: np.ndarray, floats: np.ndarray) -> dict[str, np.ndarray]:
    """The named label arrays (leading episode axis) of the native int and float matrices."""
    labels = {}
    for entry in layout:
        source = ints if entry["dtype"] == "int64" else floats
        size = int(np.prod(entry["shape"], dtype=np.int64))
        values = source[:, entry["offset"] : entry["offset"] + size]
        labels[entry["name"]] = values.reshape((len(source), *entry["shape"])).copy()
    return labels


def join_labels(layout: list[dict[str, Any]], labels: dict[str, np.ndarray], n: int) -> np.ndarray:
    """The int label matrix of the native layout (what measuring reads)."""
    width = sum(int(np.prod(e["shape"], dtype=np.int64)) for e in layout if e["dtype"] == "int64")
    ints = np.zeros((n, width), np.int64)
    for entry in (e for e in layout if e["dtype"] == "int64"):
        size = int(np.prod(entry["shape"], dtype=np.int64))
        ints[:, entry["offset"] : entry["offset"] + size] = labels[entry["name"]].reshape(n, size)
    return ints
