"""The :class:`Estimator` :func:`~aaria.learn.fit` returns, and its file format.

An estimator file (``torch.save``, read back with ``weights_only=True``: tensors, numbers,
strings, lists and dicts, nothing executable) holds the network's weights and kind, the input
spec, the input normalisation, the target transform, the names of the output columns, the
spec's hash and name, and the training history.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
import torch
from torch import nn

from aaria.errors import ArgumentError, DatasetError
from aaria.learn import records
from aaria.learn.models import build
from aaria.learn.training import predict_batches
from aaria.learn.transforms import InputNorm, TargetTransform

if TYPE_CHECKING:
    from aaria.datasets import Dataset

FORMAT = "aaria.learn/1"


class SpecMismatchError(ArgumentError):
    """An estimator was asked to read records of a spec other than the one it was trained on."""


@dataclass
class Estimator:
    """A trained network with everything needed to read new records: ``predict`` gives
    ``(n, len(columns))`` in the labels' physical units (``columns`` names them: ``length``, or
    ``length[0]`` … for per-joint labels)."""

    model: nn.Module
    kind: str
    options: dict[str, Any]
    inputs: records.InputSpec
    norm: InputNorm
    targets: tuple[str, ...]
    columns: tuple[str, ...]
    transform: TargetTransform
    spec_hash: str
    spec_name: str
    context_width: int = 0
    history: dict[str, Any] = field(default_factory=dict)

    def predict(self, source: Dataset | npt.ArrayLike, episodes: Any = None, data: Any = None, context: Any = None) -> npt.NDArray[np.float64]:
        """Estimates for each chosen episode of a dataset (its records, or `data` shaped like
        them, e.g. ``dataset.measure(...)``), or for `source` given as inputs already read:
        ``(n, channels, T')`` in the estimator's channel order and stride, with `context`
        ``(n, K)`` where the model reads context."""
        x, c = self._inputs(source, episodes, data, context)
        if len(x) == 0:
            return np.zeros((0, len(self.columns)))
        z = predict_batches(self.model, torch.from_numpy(self.norm.apply(x)), torch.from_numpy(c))
        return self.transform.inverse(z.numpy())

    def _inputs(self, source: Any, episodes: Any, data: Any, context: Any) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
        if hasattr(source, "manifest"):
            self.check(source)
            idx = records.episode_indices(source, episodes)
            return records.read_inputs(source, self.inputs, idx, data), records.read_context(source, self.inputs, idx)
        x = np.nan_to_num(np.asarray(source, np.float32), nan=0.0, posinf=0.0, neginf=0.0)
        expected = (len(self.inputs.channels), self.norm.mean.shape[1])
        if x.ndim != 3 or x.shape[1:] != expected:
            names = ", ".join(self.inputs.channels[:3])
            raise ArgumentError(f"records: need (n, {expected[0]}, {expected[1]}) inputs ({names}, …, {self.inputs.stride} samples averaged), got {x.shape}")
        c = np.zeros((len(x), 0), np.float32) if context is None else np.asarray(context, np.float32)
        if c.shape != (len(x), self.context_width):
            raise ArgumentError(f"context: this estimator reads {self.context_width} context values per record ({list(self.inputs.context)}), got {c.shape[1]}")
        return x, c

    def check(self, dataset: Dataset) -> None:
        """Raises :class:`SpecMismatchError` unless `dataset` is of the spec trained on."""
        if records.spec_hash(dataset) != self.spec_hash:
            raise SpecMismatchError(
                f"this estimator was trained on records of spec {self.spec_name!r} (hash {self.spec_hash[:12]}); "
                f"{dataset.path or 'the dataset drawn into memory'} holds spec {records.spec_name(dataset)!r} (hash {records.spec_hash(dataset)[:12]}): "
                "train one on this spec, or pass the records as arrays to skip the check"
            )

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "kind": self.kind,
            "options": self.options,
            "state": self.model.state_dict(),
            "inputs": self.inputs.to_dict(),
            "norm": {k: torch.from_numpy(v) for k, v in self.norm.to_dict().items()},
            "targets": list(self.targets),
            "columns": list(self.columns),
            "transform": {k: torch.from_numpy(np.asarray(v)) for k, v in self.transform.to_dict().items()},
            "spec_hash": self.spec_hash,
            "spec_name": self.spec_name,
            "history": self.history,
            "shape": [len(self.inputs.channels), int(self.norm.mean.shape[1]), self.context_width, len(self.columns)],
        }


def save(estimator: Estimator, path: str | Path) -> Path:
    """Writes `estimator` to `path` (a new file beside it, renamed into place); a path that
    cannot be written raises :class:`~aaria.DatasetError` and leaves nothing behind."""
    path = Path(path)
    tmp = path.with_name(path.name + ".partial")
    try:
        with open(tmp, "wb") as file:
            torch.save(estimator.to_dict(), file)
        tmp.replace(path)
    except (OSError, RuntimeError) as exc:
        tmp.unlink(missing_ok=True)
        raise DatasetError(f"{path}: cannot write the estimator ({exc})") from exc
    return path


def check_writable(path: str | Path) -> None:
    """Raises :class:`~aaria.DatasetError` unless an estimator file can be written at `path`
    (its folder exists and takes a file): checked before a long training."""
    folder = Path(path).resolve().parent
    if not folder.is_dir():
        raise DatasetError(f"{path}: the folder {folder} does not exist")
    probe = folder / (Path(path).name + ".partial")  # the file save() writes first
    try:
        probe.touch()
        probe.unlink()
    except OSError as exc:
        raise DatasetError(f"{path}: cannot write here ({exc})") from exc


def load(path: str | Path) -> Estimator:
    """Reads an estimator written by :func:`save`."""
    try:
        d = torch.load(Path(path), weights_only=True, map_location="cpu")
    except FileNotFoundError:
        raise DatasetError(f"{path}: no such estimator file") from None
    except Exception as exc:  # noqa: BLE001  (pickle, zip and OS errors alike)
        raise DatasetError(f"{path}: not an estimator file ({exc})") from exc
    if not isinstance(d, dict) or d.get("format") != FORMAT:
        raise DatasetError(f"{path}: not an estimator file of format {FORMAT}")
    channels, samples, context, outputs = d["shape"]
    model = build(d["kind"], channels, samples, context, outputs, **d["options"])
    model.load_state_dict(d["state"])
    model.eval()
    return Estimator(
        model=model,
        kind=d["kind"],
        options=d["options"],
        inputs=records.InputSpec.from_dict(d["inputs"]),
        norm=InputNorm.from_dict({k: v.numpy() for k, v in d["norm"].items()}),
        targets=tuple(d["targets"]),
        columns=tuple(d["columns"]),
        transform=TargetTransform.from_dict({k: v.numpy() for k, v in d["transform"].items()}),
        spec_hash=d["spec_hash"],
        spec_name=d["spec_name"],
        context_width=context,
        history=d["history"],
    )
