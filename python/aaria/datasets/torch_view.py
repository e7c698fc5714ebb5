"""The PyTorch view of a dataset (imported only when asked for: torch is optional)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import torch
from torch.utils.data import Dataset as _TorchBase

if TYPE_CHECKING:
    from aaria.datasets import Dataset


class TorchDataset(_TorchBase):  # type: ignore[misc]
    """Item ``i`` is episode ``episodes[i]`` as ``(x, y)``: `x` float32 ``(channels, T)`` read from
    the memory map, `y` float32, the chosen labels of the episode flattened and concatenated.
    ``episodes`` leaves out the episodes flagged ``diverged`` unless `include_diverged`."""

    def __init__(self, dataset: Dataset, channels: list[str], targets: list[str], include_diverged: bool = False) -> None:
        self.dataset = dataset
        self.columns = np.array([dataset.channel(c) for c in channels])
        flagged = dataset.labels["diverged"] != 0 if "diverged" in dataset.labels and not include_diverged else np.zeros(len(dataset), bool)
        self.episodes = np.flatnonzero(~flagged)
        self.targets = (
            np.concatenate([dataset.labels[t].reshape(len(dataset), -1) for t in targets], axis=1).astype(np.float32)
            if targets
            else np.zeros((len(dataset), 0), np.float32)
        )

    def __len__(self) -> int:
        return len(self.episodes)

    def __getitem__(self, i: int) -> tuple[Any, Any]:
        episode = self.episodes[i]
        x = np.ascontiguousarray(self.dataset.data[episode][:, self.columns].T, dtype=np.float32)
        return torch.from_numpy(x), torch.from_numpy(self.targets[episode])
