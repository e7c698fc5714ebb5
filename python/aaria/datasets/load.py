"""``load``: a complete dataset directory opened as a :class:`Dataset` (memory maps; nothing is
read until used)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from aaria._core import DatasetGenerator
from aaria._optional import require
from aaria.datasets.format import join_labels
from aaria.errors import ArgumentError, DatasetError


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
        self.channels = [c["name"] for c in self.manifest["channels"]]
        self.units = {c["name"]: c["unit"] for c in self.manifest["channels"]}

    def __len__(self) -> int:
        return int(self.manifest["episodes"])

    @property
    def times(self) -> npt.NDArray[np.float64]:
        """Sample times, s (shape ``(T,)``)."""
        return np.arange(self.manifest["samples"]) / float(self.manifest["rate_hz"])

    def channel(self, name: str) -> int:
        """Index of a channel by name (e.g. ``"ramp.q0"``)."""
        try:
            return self.channels.index(name)
        except ValueError:
            raise ArgumentError(f"no channel {name!r}; channels are e.g. {self.channels[:4]}") from None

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

    def torch(self, channels: list[str] | None = None, targets: list[str] | None = None) -> Any:
        """A ``torch.utils.data.Dataset`` of ``(x, y)``: `x` float32 ``(len(channels), T)`` read
        from the memory map, `y` float32 of the `targets` labels (flattened), e.g.
        ``["length", "mass"]``."""
        require("torch", "Dataset.torch()")
        from aaria.datasets.torch_view import TorchDataset

        return TorchDataset(self, channels or self.channels, targets or [])


def load(path: str | Path) -> Dataset:
    """Opens a complete dataset directory (memory-mapped; nothing is read until used)."""
    path = Path(path)
    manifest_path = path / "manifest.json"
    if not manifest_path.is_file():
        raise DatasetError(f"{path}: no dataset here (no manifest.json)")
    manifest = json.loads(manifest_path.read_text())
    if manifest.get("status") != "complete":
        raise DatasetError(f"{path}: the dataset is incomplete; run the same generate command again to resume it")
    data = np.load(path / "data.npy", mmap_mode="r")
    clean = np.load(path / "clean.npy", mmap_mode="r") if manifest["has_noise"] else data
    with np.load(path / "labels.npz") as npz:
        labels = {k: npz[k] for k in npz.files}
    return Dataset(path=path, manifest=manifest, data=data, clean=clean, labels=labels)
