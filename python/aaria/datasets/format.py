"""The dataset directory's files: atomic writes with the user's permissions, the manifest's
versions and label layout, shard files, and the packing of labels into the native int/float
matrices and back. ``aaria teleop`` and ``aaria export`` write through the same functions."""

from __future__ import annotations

import fcntl
import hashlib
import importlib.metadata
import json
import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from aaria._core import DatasetGenerator
from aaria.errors import DatasetError

#: Version of the dataset directory format (``manifest.json``'s ``format``).
FORMAT = 1


def file_mode() -> int:
    """The mode a new file gets by the user's umask (0o644 under the usual 022): temporary files
    are made 0o600, which would leave a dataset unreadable to the user's group and others."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def temp_file(directory: Path, prefix: str) -> tuple[int, str]:
    """A new hidden temporary file in `directory` with the user's normal permissions; a
    `directory` that has become a symbolic link since the run began (one planted during the
    run) is a :class:`DatasetError`: nothing is written through it."""
    if directory.is_symlink():
        raise DatasetError(f"{directory}: is a symbolic link (planted while Aaria wrote there); nothing was written through it")
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=prefix, suffix=".tmp")
    os.fchmod(fd, file_mode())
    return fd, tmp


def atomic_write(path: Path, write: Callable[[Any], None], mode: str = "wb") -> None:
    """Writes through a temporary file in the same directory, flushed and renamed over `path`;
    a folder that is not there or not writable is a :class:`DatasetError` that says so."""
    try:
        fd, tmp = temp_file(path.parent, f".{path.name}.")
    except FileNotFoundError:
        raise DatasetError(f"cannot write {path}: the folder {path.parent} does not exist") from None
    except PermissionError:
        raise DatasetError(f"cannot write {path}: the folder {path.parent} is not writable") from None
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


def shard_record_path(out: Path, index: int) -> Path:
    """The record of shard `index` (its episode range, rows, seeds and checksum), written after
    the shard itself: a shard without its record is one a killed run did not finish."""
    return out / "shards" / f"shard-{index:06d}.json"


def sha256_of(path: Path) -> str:
    """The SHA-256 of the file at `path`, hex."""
    with open(path, "rb") as file:
        return hashlib.file_digest(file, "sha256").hexdigest()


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


#: The lock file a run holds in its output directory (``fcntl.flock``; released when the run
#: ends, however it ends).
LOCK_NAME = ".aaria.lock"


def read_manifest(path: Path) -> dict[str, Any]:
    """The parsed ``manifest.json`` of dataset directory `path`; a corrupt one is a
    :class:`DatasetError` naming the file."""
    manifest = path / "manifest.json"
    try:
        data = json.loads(manifest.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DatasetError(f"{manifest}: cannot be read as a dataset manifest ({exc})") from exc
    if not isinstance(data, dict) or not {"format", "spec", "episodes"} <= data.keys():
        raise DatasetError(f"{manifest}: is not an Aaria dataset manifest")
    return data


def is_dataset(path: Path) -> bool:
    """True when `path` is a directory holding an Aaria dataset manifest (complete or not)."""
    try:
        read_manifest(path)
    except DatasetError:
        return False
    return path.is_dir()


#: The files a dataset directory holds once complete (besides the lock and `shards/` while a
#: run is under way): all `--overwrite` ever deletes.
DATASET_FILES = ("manifest.json", "data.npy", "clean.npy", "labels.npz", "robots.jsonl")


def _is_own_file(name: str, folder: str) -> bool:
    """True for a file Aaria writes into a dataset directory (`folder` "" ) or its shards."""
    if name.startswith(".") and name.endswith(".tmp"):  # a temporary file of atomic_write
        return True
    if folder == "shards":
        return name.startswith("shard-") and name.endswith((".npz", ".json"))
    return name in DATASET_FILES


def refuse_links(out: Path) -> None:
    """Refuses a dataset directory that holds a symbolic link anywhere inside it: Aaria never
    writes or deletes through one (a link planted there could point anywhere)."""
    for root, dirs, files in os.walk(out, followlinks=False):
        for name in dirs + files:
            path = Path(root) / name
            if path.is_symlink():
                raise DatasetError(
                    f"{path}: is a symbolic link; Aaria does not write through links inside a dataset directory (remove it, or use another directory)"
                )


def check_writable_here(out: Path) -> None:
    """Refuses an output directory that Aaria did not make: `out` may be missing, empty (but for
    a lock file), or hold an Aaria dataset, and holds no symbolic link; anything else is a
    :class:`DatasetError`, so that nothing Aaria did not write is ever changed or deleted."""
    if not out.exists():
        return
    if not out.is_dir():
        raise DatasetError(f"{out}: exists and is not a directory")
    refuse_links(out)
    entries = [p.name for p in out.iterdir() if p.name != LOCK_NAME]
    if entries and not is_dataset(out):
        shown = ", ".join(sorted(entries)[:3]) + (", ..." if len(entries) > 3 else "")
        raise DatasetError(f"{out}: holds files that are not an Aaria dataset ({shown}); write to a new or empty directory")


def clear_dataset(out: Path) -> None:
    """Deletes the files Aaria wrote into a dataset directory (after :func:`check_writable_here`),
    but not the lock of the run that replaces it; a file Aaria did not write there is a
    :class:`DatasetError` naming it, and nothing is deleted."""
    check_writable_here(out)
    own, foreign = [], []
    for entry in out.iterdir():
        if entry.name == LOCK_NAME:
            continue
        if entry.name == "shards" and entry.is_dir():
            for shard in entry.iterdir():
                (own if shard.is_file() and _is_own_file(shard.name, "shards") else foreign).append(shard)
            continue
        (own if entry.is_file() and _is_own_file(entry.name, "") else foreign).append(entry)
    if foreign:
        shown = ", ".join(str(p.relative_to(out)) for p in sorted(foreign)[:3]) + (", ..." if len(foreign) > 3 else "")
        raise DatasetError(f"{out}: holds files Aaria did not write ({shown}); move them out before --overwrite replaces the dataset")
    for path in own:
        path.unlink()
    if (out / "shards").is_dir():
        (out / "shards").rmdir()


@contextmanager
def locked(out: Path) -> Iterator[None]:
    """Holds the lock of output directory `out` (made if missing): a second run on the same
    directory fails at once with a :class:`DatasetError` naming the run that holds it."""
    lock = out / LOCK_NAME
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd = os.open(lock, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, file_mode())
    except OSError as exc:
        raise DatasetError(f"{out}: cannot write the dataset there ({exc.strerror or exc})") from exc
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
            raise DatasetError(f"{out}: another run (PID {holder}) is writing this dataset; wait for it or use another directory") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, str(os.getpid()).encode(), 0)
        try:
            yield
        finally:
            lock.unlink(missing_ok=True)  # still held: a run that opened it meanwhile fails as above
    finally:
        os.close(fd)
