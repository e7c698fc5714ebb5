"""``load``: a complete dataset directory opened as a :class:`Dataset` (memory maps; nothing is
read until used)."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from aaria._core import DatasetGenerator
from aaria._optional import require
from aaria.datasets.format import join_labels, read_manifest
from aaria.errors import ArgumentError, DatasetError, unknown_name


class Labels(dict[str, Any]):
    """A dataset's labels by name: a dict whose missing keys raise
    :class:`aaria.errors.UnknownNameError` naming the labels there are."""

    def __getitem__(self, name: str) -> Any:
        if not isinstance(name, str):  # also unhashable keys: a typed error, not dict's TypeError
            raise unknown_name("label", name, sorted(self))
        return super().__getitem__(name)

    def __missing__(self, name: str) -> Any:
        raise unknown_name("label", name, sorted(self))


@dataclass
class Dataset:
    """A complete dataset directory, opened by :func:`load`.

    ``data`` and ``clean`` are read-only memory maps (arrays for a dataset drawn into memory by
    :func:`aaria.datasets.draw`, whose ``path`` is ``None``) of shape ``(episodes, T, channels)``
    (``clean`` is ``data`` when the spec has no noise); ``labels`` maps names to arrays with a
    leading episode axis; ``manifest`` is the parsed ``manifest.json``.
    """

    path: Path | None
    manifest: dict[str, Any]
    data: np.memmap[Any, np.dtype[np.float32]] | npt.NDArray[np.float32]
    clean: np.memmap[Any, np.dtype[np.float32]] | npt.NDArray[np.float32]
    labels: dict[str, npt.NDArray[Any]]
    #: Each episode's robot JSON, for a dataset drawn into memory (``path`` None).
    robot_texts: list[str] | None = None
    channels: list[str] = field(init=False)
    units: dict[str, str] = field(init=False)

    def __post_init__(self) -> None:
        self.labels = Labels(self.labels)
        self.channels = [c["name"] for c in self.manifest["channels"]]
        self.units = {c["name"]: c["unit"] for c in self.manifest["channels"]}

    def __len__(self) -> int:
        return int(self.manifest["episodes"])

    @property
    def times(self) -> npt.NDArray[np.float64]:
        """Sample times, s (shape ``(T,)``)."""
        return np.arange(self.manifest["samples"]) / float(self.manifest["rate_hz"])

    def channel(self, name: str) -> int:
        """Index of a channel by name (e.g. ``"ramp.q0"``); an unknown name raises
        :class:`aaria.errors.UnknownNameError` with the nearest names."""
        if isinstance(name, str) and name in self.channels:
            return self.channels.index(name)
        raise unknown_name("channel", name, self.channels)

    def robots(self) -> list[str]:
        """Each episode's robot as concrete robot JSON (for ``aaria.Robot.from_json``)."""
        if self.path is None:
            return list(self.robot_texts or [])
        return (self.path / "robots.jsonl").read_text().splitlines()

    def measure(
        self,
        episodes: slice | npt.ArrayLike | None = None,
        *,
        sensing: dict[str, Any] | None = None,
        noise_seeds: npt.ArrayLike | None = None,
    ) -> npt.NDArray[np.float32]:
        """Measures the exact signals again, without simulating: with the stored noise seeds and
        the spec's sensing this equals ``data``; pass `sensing` (a ``sensing`` section) to change
        the sensors, `noise_seeds` (one per selected episode) for fresh noise."""
        index = selected_episodes(episodes, len(self))
        clean = np.ascontiguousarray(self.clean[index], dtype=np.float32)
        picked = {k: np.asarray(v[index]) for k, v in self.labels.items()}
        if noise_seeds is not None:
            picked["noise_seed"] = checked_noise_seeds(noise_seeds, picked["noise_seed"].shape[0])
        ints = join_labels(self.manifest["labels"], picked, len(clean))
        gen = DatasetGenerator(json.dumps(self.manifest["spec"]))
        return gen.measure(clean, ints, None if sensing is None else sensing_text(sensing))

    def torch(self, channels: list[str] | None = None, targets: list[str] | None = None, include_diverged: bool = False) -> Any:
        """A ``torch.utils.data.Dataset`` of ``(x, y)``: `x` float32 ``(len(channels), T)`` read
        from the memory map, `y` float32 of the `targets` labels (flattened), e.g.
        ``["length", "mass"]``. Episodes flagged ``diverged`` (their records end in zeros where
        the simulation stopped) are left out unless `include_diverged`; ``.episodes`` lists the
        episodes it holds."""
        require("torch", "Dataset.torch()")
        from aaria.datasets.torch_view import TorchDataset

        return TorchDataset(self, channels or self.channels, targets or [], include_diverged)


def selected_episodes(episodes: Any, count: int) -> slice | npt.NDArray[np.int64]:
    """`episodes` of a dataset of `count` as an index: None (all), a slice, an integer or an
    array of integers in ``[-count, count)`` or a boolean mask of length `count`; anything else
    is an :class:`aaria.ArgumentError` naming the argument."""
    if episodes is None:
        return slice(None)
    if isinstance(episodes, slice):
        return episodes
    if isinstance(episodes, (str, bytes, bool, np.bool_)):
        raise ArgumentError(f"episodes: expected an integer, a slice or an array of integers, got {episodes!r}")
    try:
        chosen = np.asarray(episodes)
    except (TypeError, ValueError):
        raise ArgumentError(f"episodes: expected an integer, a slice or an array of integers, got {episodes!r}") from None
    if chosen.dtype == np.bool_:
        if chosen.shape != (count,):
            raise ArgumentError(f"episodes: a boolean mask needs one entry per episode ({count}), got shape {chosen.shape}")
        return np.flatnonzero(chosen)
    if chosen.dtype.kind not in "iu" or chosen.ndim > 1:
        raise ArgumentError(f"episodes: expected an integer, a slice or a 1-D array of integers, got {chosen.dtype} of shape {chosen.shape}")
    chosen = chosen.reshape(-1).astype(np.int64)
    outside = chosen[(chosen < -count) | (chosen >= count)]
    if outside.size:
        raise ArgumentError(f"episodes: {int(outside[0])} is outside the dataset's {count} episodes")
    return chosen


def sensing_text(sensing: Any) -> str:
    """A ``sensing`` section (a dict) as JSON text; anything else is an ArgumentError."""
    if not isinstance(sensing, dict):
        raise ArgumentError(f"sensing: expected a dict (a spec's sensing section), got {type(sensing).__name__}")
    try:
        return json.dumps(sensing, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise ArgumentError(f"sensing: not a JSON section ({exc})") from None


def checked_noise_seeds(noise_seeds: Any, count: int) -> npt.NDArray[np.int64]:
    """`noise_seeds` as `count` int64 seeds in ``[0, 2**63)``; floats, text and a wrong count
    are an :class:`aaria.ArgumentError` (a float is never truncated into a seed)."""
    try:
        seeds = np.asarray(noise_seeds)
    except (TypeError, ValueError):
        raise ArgumentError(f"noise_seeds: expected integers, got {noise_seeds!r}") from None
    if seeds.dtype.kind not in "iu":
        raise ArgumentError(f"noise_seeds: expected integers, got {seeds.dtype}")
    seeds = seeds.reshape(-1)
    if seeds.shape[0] != count:
        raise ArgumentError(f"noise_seeds: need {count} seeds, got {seeds.shape[0]}")
    if seeds.size and (seeds.min() < 0 or (seeds.dtype.kind == "u" and seeds.max() >= 2**63)):
        raise ArgumentError("noise_seeds: every seed must be in [0, 2**63)")
    return seeds.astype(np.int64)


def load(path: str | Path) -> Dataset:
    """Opens a complete dataset directory (memory-mapped; nothing is read until used)."""
    if not isinstance(path, (str, os.PathLike)):
        raise ArgumentError(f"path: expected a dataset directory (str or path), got {type(path).__name__}")
    path = Path(path)
    if not (path / "manifest.json").is_file():
        raise DatasetError(f"{path}: no dataset here (no manifest.json)")
    manifest = read_manifest(path)
    if manifest.get("status") != "complete":
        raise DatasetError(f"{path}: the dataset is incomplete; run the same generate command again to resume it")
    data = _array(path, "data.npy", manifest)
    clean = _array(path, "clean.npy", manifest) if manifest.get("has_noise") else data
    labels_path = _inside(path, "labels.npz")
    try:
        with open(labels_path, "rb") as file, np.load(file, allow_pickle=False) as npz:
            labels = {k: npz[k] for k in npz.files}
    except Exception as exc:  # noqa: BLE001  (zip, pickle-free npz and OS errors alike)
        raise DatasetError(f"{labels_path}: cannot be read ({exc})") from exc
    expected = {entry["name"] for entry in manifest.get("labels", [])}
    if set(labels) != expected or any(len(v) != manifest["episodes"] for v in labels.values()):
        raise DatasetError(f"{labels_path}: does not hold the {manifest['episodes']} episodes' labels the manifest lists")
    _inside(path, "robots.jsonl")
    return Dataset(path=path, manifest=manifest, data=data, clean=clean, labels=labels)


def _inside(path: Path, name: str) -> Path:
    """File `name` of dataset `path`: a regular file within the directory (a symlink out of it
    is refused)."""
    file = path / name
    if not file.is_file():
        raise DatasetError(f"{file}: missing from the dataset")
    if not file.resolve().is_relative_to(path.resolve()):
        raise DatasetError(f"{file}: points outside the dataset directory")
    return file


def _array(path: Path, name: str, manifest: dict[str, Any]) -> np.memmap[Any, np.dtype[np.float32]]:
    """The memory map of the float32 record array `name`, of the shape the manifest states."""
    file = _inside(path, name)
    try:
        array = np.load(file, mmap_mode="r", allow_pickle=False)
    except Exception as exc:  # noqa: BLE001
        raise DatasetError(f"{file}: cannot be read as an array ({exc})") from exc
    shape = (manifest["episodes"], manifest["samples"], len(manifest["channels"]))
    if array.dtype != np.float32 or array.shape != shape:
        raise DatasetError(f"{file}: holds {array.dtype} {array.shape}, the manifest states float32 {shape}")
    return array
