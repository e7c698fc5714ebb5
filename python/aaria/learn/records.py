"""What a learned estimator reads from a dataset: the chosen channels of each record (every
`stride`-th sample), the robot's structure as context, and the targets with the mask of the
entries a robot has.

Channel names may be shell patterns (``"*.q?"``, ``"ramp.*"``); a per-joint label (one entry
per joint slot, e.g. ``length`` of ``aaria-v0``) counts only for the slots whose joint exists
(``joint_type`` ≠ 0). Episodes flagged ``diverged`` and records holding a non-finite value are
left out of training and evaluation (:func:`usable`).
"""

from __future__ import annotations

import fnmatch
import hashlib
import json
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from aaria.errors import ArgumentError, unknown_name

if TYPE_CHECKING:
    from aaria.datasets import Dataset

#: Labels that describe the robot's structure, not its parameters: the context an in-context
#: model reads beside the record (one-hot joint types, motion control, IMU presence).
CONTEXT_LABELS = ("joint_type", "motion_controlled", "imu_mask")
#: Labels with one entry (or block) per joint slot: they count only where the joint exists.
PER_JOINT = ("alpha", "a", "theta", "d", "length", "mass", "com", "inertia", "axis_inertia", "density", "damping", "friction")
#: Labels with one entry (or block) per IMU slot: they count only where ``imu_mask`` is set.
PER_IMU = ("imu_position",)
#: Joint types of the ``joint_type`` label: 0 none, 1 revolute, 2 prismatic, 3 fixed.
JOINT_TYPES = 4
#: Episodes read from the memory map at a time.
CHUNK = 1000


@dataclass(frozen=True)
class InputSpec:
    """The inputs of an estimator: channel names, the sample stride and the context labels."""

    channels: tuple[str, ...]
    stride: int
    context: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {"channels": list(self.channels), "stride": self.stride, "context": list(self.context)}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> InputSpec:
        return cls(tuple(d["channels"]), int(d["stride"]), tuple(d["context"]))


def spec_hash(dataset: Dataset) -> str:
    """SHA-256 of the dataset's spec (canonical JSON): what an estimator is bound to."""
    text = json.dumps(dataset.manifest["spec"], sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def spec_name(dataset: Dataset) -> str:
    """The spec's ``name`` field, or ``"unnamed"``."""
    return str(dataset.manifest["spec"].get("name", "unnamed"))


def select_channels(dataset: Dataset, patterns: list[str] | tuple[str, ...] | None) -> tuple[str, ...]:
    """The dataset's channels matching any of `patterns` (shell patterns; ``None``: every
    channel), in the dataset's order."""
    if patterns is None:
        return tuple(dataset.channels)
    if isinstance(patterns, str) or len(patterns) == 0:
        raise ArgumentError("channels: a non-empty list of names or patterns, not one string")
    for p in patterns:
        if not any(fnmatch.fnmatchcase(c, p) for c in dataset.channels):
            raise ArgumentError(f"channels: {p!r} matches no channel of the dataset; channels are e.g. {dataset.channels[:4]}")
    return tuple(c for c in dataset.channels if any(fnmatch.fnmatchcase(c, p) for p in patterns))


def episode_indices(dataset: Dataset, episodes: slice | range | npt.ArrayLike | None) -> npt.NDArray[np.int64]:
    """The chosen episodes as indices: ``None`` (all), a slice, a range, integer indices or a
    boolean mask over the episodes."""
    n = len(dataset)
    if episodes is None:
        return np.arange(n)
    try:
        if isinstance(episodes, slice):
            return np.arange(n)[episodes]
        given = np.asarray(episodes).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ArgumentError(f"episodes: a slice, a range, indices or a boolean mask ({exc})") from None
    if given.dtype == bool:
        if given.size != n:
            raise ArgumentError(f"episodes: a boolean mask needs {n} entries, got {given.size}")
        return np.flatnonzero(given)
    if given.size and not np.issubdtype(given.dtype, np.integer):
        raise ArgumentError(f"episodes: integer indices, got {given.dtype}")
    idx = given.astype(np.int64)
    if idx.size and (idx.min() < 0 or idx.max() >= n):
        raise ArgumentError(f"episodes: indices must be in 0..{n - 1}")
    return idx


def read_inputs(dataset: Dataset, spec: InputSpec, episodes: npt.NDArray[np.int64], data: Any = None) -> npt.NDArray[np.float32]:
    """``(len(episodes), len(channels), ⌈T / stride⌉)`` float32: the chosen channels of the chosen
    episodes, each block of `stride` samples averaged (a box filter before decimation: measured
    noise averages down instead of aliasing), from the memory map or from `data` (one record per
    chosen episode, in order, e.g. ``dataset.measure(episodes, …)``); a non-finite value is read
    as 0."""
    columns = np.array([dataset.channel(c) for c in spec.channels])
    samples = dataset.data.shape[1]  # `data` has as many (checked by _records)
    starts = np.arange(0, samples, spec.stride)
    counts = np.diff(np.append(starts, samples)).astype(np.float64)
    out = np.empty((len(episodes), len(columns), len(starts)), np.float32)
    for start, block in _blocks(dataset, episodes, data):
        picked = np.nan_to_num(np.asarray(block[:, :, columns], np.float64), nan=0.0, posinf=0.0, neginf=0.0)
        means = np.add.reduceat(picked, starts, axis=1) / counts[:, None]
        out[start : start + len(block)] = means.transpose(0, 2, 1)
    return out


def _records(dataset: Dataset, episodes: npt.NDArray[np.int64], data: Any) -> Any:
    """The record array to read: the memory map, or `data` (row k is episode ``episodes[k]``)."""
    if data is None:
        return dataset.data
    expected = (len(episodes), dataset.data.shape[1], len(dataset.channels))
    if np.shape(data) != expected:
        raise ArgumentError(f"data: need {expected}: one record per chosen episode, like the dataset's, got {np.shape(data)}")
    return data


def _blocks(dataset: Dataset, episodes: npt.NDArray[np.int64], data: Any) -> Any:
    """``(start, records)`` of the chosen episodes, a thousand at a time, in their order."""
    source = _records(dataset, episodes, data)
    for start in range(0, len(episodes), CHUNK):
        if data is not None:
            yield start, np.asarray(source[start : start + CHUNK])
            continue
        rows = episodes[start : start + CHUNK]
        order = np.argsort(rows, kind="stable")  # a memory map reads fastest in order
        block = np.empty((len(rows),) + source.shape[1:], source.dtype)
        block[order] = source[rows[order]]
        yield start, block


def read_context(dataset: Dataset, spec: InputSpec, episodes: npt.NDArray[np.int64]) -> npt.NDArray[np.float32]:
    """``(len(episodes), K)`` float32: the context labels, ``joint_type`` one-hot per slot, the
    others as they are (0/1)."""
    parts = []
    for name in spec.context:
        if name not in dataset.labels:
            raise ArgumentError(f"context: {unknown_name('label', name, sorted(dataset.labels))}")
        value = np.asarray(dataset.labels[name][episodes])
        if name == "joint_type":
            value = np.eye(JOINT_TYPES, dtype=np.float32)[np.clip(value, 0, JOINT_TYPES - 1)]
        parts.append(value.reshape(len(episodes), -1).astype(np.float32))
    return np.concatenate(parts, axis=1) if parts else np.zeros((len(episodes), 0), np.float32)


def target_columns(dataset: Dataset, targets: list[str] | tuple[str, ...]) -> list[str]:
    """Names of the output columns: ``length`` for a label of one entry per episode,
    ``length[0]``, ``length[1]``, … for one of several."""
    if isinstance(targets, str) or not targets:
        raise ArgumentError("targets: a non-empty list of label names, e.g. ['length', 'mass']")
    names = []
    for t in targets:
        if t not in dataset.labels:
            raise ArgumentError(f"targets: {unknown_name('label', t, sorted(dataset.labels))}")
        if t in CONTEXT_LABELS or t in ("seed", "noise_seed", "diverged"):
            raise ArgumentError(f"targets: {t!r} is not a physical quantity to estimate")
        size = int(np.prod(dataset.labels[t].shape[1:]))
        names += [t] if size == 1 else [f"{t}[{k}]" for k in range(size)]
    return names


def read_targets(
    dataset: Dataset, targets: list[str] | tuple[str, ...], episodes: npt.NDArray[np.int64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """``(values, mask)``, both ``(len(episodes), columns)``: the targets' entries and which of
    them the robot has (a per-joint entry of a slot without a joint does not count)."""
    values, masks = [], []
    for t in targets:
        label = np.asarray(dataset.labels[t][episodes], np.float64)
        present = _slots_present(dataset, t, episodes)
        if present is None:
            mask = np.ones(label.shape, bool)
        else:
            mask = np.broadcast_to(present.reshape(present.shape + (1,) * (label.ndim - 2)), label.shape)
        values.append(label.reshape(len(episodes), -1))
        masks.append(mask.reshape(len(episodes), -1))
    v, m = np.concatenate(values, axis=1), np.concatenate(masks, axis=1)
    return v, m & np.isfinite(v)


def _slots_present(dataset: Dataset, label: str, episodes: npt.NDArray[np.int64]) -> npt.NDArray[np.bool_] | None:
    """Per episode and slot, whether the slot of a per-joint or per-IMU label is filled (None for
    a label of neither kind)."""
    if label in PER_JOINT and "joint_type" in dataset.labels:
        return np.asarray(dataset.labels["joint_type"][episodes]) != 0
    if label in PER_IMU and "imu_mask" in dataset.labels:
        return np.asarray(dataset.labels["imu_mask"][episodes]) != 0
    return None


def usable(dataset: Dataset, episodes: npt.NDArray[np.int64], data: Any = None) -> npt.NDArray[np.bool_]:
    """Per chosen episode, whether it is fit to learn from or score: not flagged ``diverged`` and
    with every value of the record finite (`data`: as in :func:`read_inputs`)."""
    keep = np.ones(len(episodes), bool)
    if "diverged" in dataset.labels:
        keep &= dataset.labels["diverged"][episodes] == 0
    for start, block in _blocks(dataset, episodes, data):
        keep[start : start + len(block)] &= np.isfinite(block).all(axis=(1, 2))
    return keep
