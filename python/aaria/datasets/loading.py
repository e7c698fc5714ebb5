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

    def __missing__(self, name: str) -> Any:
        raise unknown_name("label", name, sorted(self))


@dataclass
class Dataset:
    """A complete dataset directory, opened by :func:`load`.

    ``data`` and ``clean`` are read-only memory maps of shape ``(episodes, T, channels)``
    (``clean`` is ``data`` when the spec has no noise); ``labels`` maps names to arrays with a
    leading episode axis; ``manifest`` is the parsed ``manifest.json``.
    """

    path: Path
    manifest: dict[str, Any]
    data: np.memmap[Any, np.dtype[np.float32]]
    clean: np.memmap[Any, np.dtype[np.float32]]
    labels: dict[str, npt.NDArray[Any]]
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
        try:
            return self.channels.index(name)
        except ValueError:
            raise unknown_name("channel", name, self.channels) from None

    def robots(self) -> list[str]:
        """Each episode's robot as concrete robot JSON (for ``aaria.Robot.from_json``)."""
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
        index = slice(None) if episodes is None else episodes
        if isinstance(index, (int, np.integer)):
            index = [int(index)]
        clean = np.ascontiguousarray(self.clean[index], dtype=np.float32)
        picked = {k: np.asarray(v[index]) for k, v in self.labels.items()}
        if noise_seeds is not None:
            seeds = np.asarray(noise_seeds, dtype=np.int64).reshape(-1)
            if seeds.shape != picked["noise_seed"].shape:
                raise ArgumentError(f"noise_seeds: need {picked['noise_seed'].shape[0]} seeds, got {seeds.shape[0]}")
            picked["noise_seed"] = seeds
        ints = join_labels(self.manifest["labels"], picked, len(clean))
        gen = DatasetGenerator(json.dumps(self.manifest["spec"]))
        return gen.measure(clean, ints, None if sensing is None else json.dumps(sensing))

    def torch(self, channels: list[str] | None = None, targets: list[str] | None = None, include_diverged: bool = False) -> Any:
        """A ``torch.utils.data.Dataset`` of ``(x, y)``: `x` float32 ``(len(channels), T)`` read
        from the memory map, `y` float32 of the `targets` labels (flattened), e.g.
        ``["length", "mass"]``. Episodes flagged ``diverged`` (their records end in zeros where
        the simulation stopped) are left out unless `include_diverged`; ``.episodes`` lists the
        episodes it holds."""
        require("torch", "Dataset.torch()")
        from aaria.datasets.torch_view import TorchDataset

        return TorchDataset(self, channels or self.channels, targets or [], include_diverged)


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
