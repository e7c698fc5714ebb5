""":func:`fit`: a learned estimator trained on a dataset's records."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
import torch

from aaria.datasets.generation import is_integer
from aaria.datasets.memory import MAX_DRAWN
from aaria.errors import ArgumentError
from aaria.learn import records
from aaria.learn.estimator import Estimator
from aaria.learn.models import build
from aaria.learn.training import Recipe, Split, split, train
from aaria.learn.transforms import InputNorm, TargetTransform

if TYPE_CHECKING:
    from aaria.datasets import Dataset

#: Offset between the noise seeds of successive epochs when training on fresh sensor noise.
EPOCH_SEED_STEP = 7919


#: Seconds of training when neither `epochs` nor `budget` is given.
DEFAULT_BUDGET = 600.0
#: With ``fresh_robots=N``, draw d (epochs d·k … d·k + k − 1 for ``fresh_passes=k``) of a fit
#: seeded s holds the robots of seeds ``FRESH_SEED + ((s mod 4096)·65536 + d)·N`` onwards: far
#: from every seed the docs use.
FRESH_SEED = 2**40


def fit(
    dataset: Dataset,
    targets: list[str] | tuple[str, ...],
    *,
    seed: int = 0,
    model: str = "cnn",
    channels: list[str] | None = None,
    stride: int = 4,
    context: list[str] | None = None,
    episodes: Any = None,
    validation: float = 0.1,
    epochs: int | None = None,
    budget: float | None = None,
    batch_size: int = 64,
    lr: float = 2e-3,
    weight_decay: float = 1e-4,
    crop: float = 1.0,
    centre: str = "time",
    decorrelate: bool = True,
    sensing: dict[str, Any] | None = None,
    fresh_noise: bool | None = None,
    fresh_robots: int | None = None,
    fresh_passes: int = 1,
    draw: Callable[..., Any] | None = None,
    model_options: dict[str, Any] | None = None,
    progress: bool = True,
) -> Estimator:
    """Trains an estimator of the labels `targets` (e.g. ``["length", "mass"]``) from the records
    of the chosen `episodes` of `dataset` (default all; flagged or non-finite ones are left out).

    - `model`: ``"cnn"`` (records whose excitation is timed) or ``"in-context"`` (one model for
      every morphology; reads `context`, by default the structure labels the dataset has:
      ``joint_type``, ``motion_controlled``, ``imu_mask``).
    - `channels`: names or shell patterns (default every channel); every `stride` samples
      averaged into one.
    - `episodes`: a slice, range, indices or boolean mask.
    - `validation`: the fraction of the episodes held out (seeded) to pick the best epoch.
    - `epochs` and/or `budget` (seconds of training) bound the run (neither: a budget of
      :data:`DEFAULT_BUDGET` s); see :mod:`aaria.learn.training`.
    - `sensing`: a ``sensing`` section; the records are then measured again from the clean
      signals with it, with fresh noise every epoch (``Dataset.measure``); predict on records
      measured the same way.
    - `fresh_noise`: new sensor noise every epoch (default: with `sensing`, or when the spec's own
      sensing is noisy); the dataset's stored noise otherwise.
    - `fresh_robots`: every epoch trains on that many robots never seen, drawn from the dataset's
      spec into memory (:func:`aaria.datasets.draw`, seeded from :data:`FRESH_SEED` on); the
      dataset's own training episodes then set only the normalisation, its validation split still
      picks the best epoch. A learner that overfits a fixed set of robots stops doing so.
      `fresh_passes`: epochs each drawn set is trained on (a draw costs more than an epoch; with
      a budget, the first epoch's draw is timed as if every epoch drew, so the run ends early
      rather than late). `draw` (``draw(spec, episodes, seed=…)`` → a dataset) draws them
      instead of :func:`aaria.datasets.draw`, e.g. :func:`aaria.active.record` for the records
      an environment makes.
    - `centre` (``"time"`` or ``"channel"``) and `decorrelate`: :class:`~aaria.learn.transforms.InputNorm`.
    - `weight_decay` (AdamW's) and `crop`: each training batch reads a random window of that
      fraction of the record (for stationary excitations such as ``random``; a timed one, the
      thesis's ramp and step, needs the whole record and ``crop=1``).

    Deterministic given the seed, torch's thread count and the number of epochs run.
    """
    _check_arguments(seed, model, stride, validation, epochs, budget, batch_size, lr, centre)
    _check_regularisation(weight_decay, crop, fresh_robots, fresh_passes)
    if epochs is None and budget is None:
        budget = DEFAULT_BUDGET
    spec = records.InputSpec(records.select_channels(dataset, channels), stride, _context(dataset, model, context))
    columns = records.target_columns(dataset, targets)
    chosen, data = _usable_episodes(dataset, records.episode_indices(dataset, episodes), sensing)
    is_val = _validation_split(len(chosen), validation, seed)
    x, c = records.read_inputs(dataset, spec, chosen, data), records.read_context(dataset, spec, chosen)
    y, m = records.read_targets(dataset, targets, chosen)
    norm = InputNorm.fit(x[~is_val], centre=centre, decorrelate=decorrelate)
    transform = TargetTransform.fit(y[~is_val], m[~is_val])
    z, yz = norm.apply(x), transform.forward(y, m)
    del x
    torch.manual_seed(seed)
    options = dict(model_options or {})
    net = build(model, len(spec.channels), z.shape[2], c.shape[1], len(columns), **options)
    if fresh_noise is None:
        fresh_noise = sensing is not None or bool(dataset.manifest.get("has_noise"))
    fresh: Callable[[int], Any] | None = None
    if fresh_robots is not None:
        fresh = _fresh_robots(dataset, spec, targets, (fresh_robots, fresh_passes), seed, sensing, norm, transform, draw)
    elif fresh_noise:
        fresh = _fresh_inputs(dataset, spec, chosen[~is_val], sensing, norm)
    train_split, val_split = split(z[~is_val], c[~is_val], yz[~is_val], m[~is_val]), split(z[is_val], c[is_val], yz[is_val], m[is_val])
    with _progress(progress) as bar:
        history = train(
            net,
            train_split,
            val_split,
            Recipe(epochs=epochs, budget=budget, batch_size=batch_size, lr=lr, weight_decay=weight_decay, crop=crop),
            seed,
            fresh,
            bar,
        )
    history.update(threads=torch.get_num_threads(), train_episodes=int((~is_val).sum()), val_episodes=int(is_val.sum()))
    history.update(sensing=json.dumps(sensing), fresh_noise=bool(fresh_noise), fresh_robots=fresh_robots, fresh_passes=fresh_passes)
    net.eval()
    return Estimator(
        model=net,
        kind=model,
        options=options,
        inputs=spec,
        norm=norm,
        targets=tuple(targets),
        columns=tuple(columns),
        transform=transform,
        spec_hash=records.spec_hash(dataset),
        spec_name=records.spec_name(dataset),
        context_width=c.shape[1],
        history=history,
    )


def _usable_episodes(
    dataset: Dataset, chosen: npt.NDArray[np.int64], sensing: dict[str, Any] | None
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float32] | None]:
    """The chosen episodes fit to learn from, and their records measured with `sensing` (None:
    read from the dataset)."""
    data = _measure(dataset, chosen, sensing, 0) if sensing is not None else None
    keep = records.usable(dataset, chosen, data)
    if keep.sum() < 2:
        raise ArgumentError(f"episodes: need at least 2 usable episodes to train on, {int(keep.sum())} of {len(chosen)} chosen are")
    return chosen[keep], None if data is None else data[keep]


def _validation_split(n: int, validation: float, seed: int) -> npt.NDArray[np.bool_]:
    """Which of `n` episodes are held out: a seeded `validation` fraction, at least one left to
    train on."""
    is_val = np.zeros(n, bool)
    is_val[np.random.default_rng(seed).permutation(n)[: min(round(validation * n), n - 1)]] = True
    return is_val


def _check_arguments(seed: Any, model: str, stride: Any, validation: Any, epochs: Any, budget: Any, batch: Any, lr: Any, centre: str) -> None:
    def number(x: Any) -> bool:
        return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, bool) and math.isfinite(float(x))

    checks = [
        (isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0, f"seed: a non-negative integer, got {seed!r}"),
        (isinstance(stride, (int, np.integer)) and stride >= 1, f"stride: a positive integer, got {stride!r}"),
        (number(validation) and 0.0 <= validation < 1.0, f"validation: a fraction in [0, 1), got {validation!r}"),
        (epochs is None or (isinstance(epochs, (int, np.integer)) and epochs >= 1), f"epochs: a positive integer, got {epochs!r}"),
        (budget is None or (number(budget) and budget > 0), f"budget: finite seconds > 0, got {budget!r}"),
        (isinstance(batch, (int, np.integer)) and batch >= 1 and number(lr) and lr > 0, f"batch_size, lr: positive, got {batch!r}, {lr!r}"),
        (centre in ("time", "channel"), f"centre: 'time' or 'channel', got {centre!r}"),
        (model in ("cnn", "in-context"), f"model: 'cnn' or 'in-context', got {model!r}"),
    ]
    for ok, message in checks:
        if not ok:
            raise ArgumentError(message)


def _check_regularisation(weight_decay: Any, crop: Any, fresh_robots: Any, fresh_passes: Any) -> None:
    def fraction(x: Any, low_open: bool) -> bool:
        if not isinstance(x, (int, float, np.integer, np.floating)) or isinstance(x, bool) or not math.isfinite(float(x)):
            return False
        return (0.0 < x <= 1.0) if low_open else (0.0 <= x < 1.0)

    if not fraction(weight_decay, low_open=False):
        raise ArgumentError(f"weight_decay: a number in [0, 1), got {weight_decay!r}")
    if not fraction(crop, low_open=True):
        raise ArgumentError(f"crop: a fraction of the record in (0, 1], got {crop!r}")
    if fresh_robots is not None and not (is_integer(fresh_robots) and 2 <= fresh_robots <= MAX_DRAWN):
        raise ArgumentError(f"fresh_robots: robots per epoch, an integer from 2 to {MAX_DRAWN} (or None), got {fresh_robots!r}")
    if not (is_integer(fresh_passes) and fresh_passes >= 1):
        raise ArgumentError(f"fresh_passes: epochs per drawn set, a positive integer, got {fresh_passes!r}")


def _context(dataset: Dataset, model: str, context: list[str] | None) -> tuple[str, ...]:
    if context is not None:
        return tuple(context)
    return tuple(n for n in records.CONTEXT_LABELS if n in dataset.labels) if model == "in-context" else ()


def _measure(dataset: Dataset, episodes: npt.NDArray[np.int64], sensing: dict[str, Any] | None, epoch: int) -> npt.NDArray[np.float32]:
    """The records of `episodes` measured with `sensing` (None: the spec's) and the noise seeds of
    `epoch` (epoch 0: the stored seeds)."""
    seeds = np.asarray(dataset.labels["noise_seed"][episodes], np.int64) + EPOCH_SEED_STEP * epoch
    return dataset.measure(episodes, sensing=sensing, noise_seeds=seeds)


def _fresh_inputs(
    dataset: Dataset, spec: records.InputSpec, episodes: npt.NDArray[np.int64], sensing: dict[str, Any] | None, norm: InputNorm
) -> Callable[[int], torch.Tensor]:
    def fresh(epoch: int) -> torch.Tensor:
        data = _measure(dataset, episodes, sensing, epoch)
        return torch.from_numpy(norm.apply(records.read_inputs(dataset, spec, episodes, data)))

    return fresh


def _fresh_robots(
    dataset: Dataset,
    spec: records.InputSpec,
    targets: list[str] | tuple[str, ...],
    draws: tuple[int, int],
    seed: int,
    sensing: dict[str, Any] | None,
    norm: InputNorm,
    transform: TargetTransform,
    draw: Callable[..., Any] | None,
) -> Callable[[int], Split]:
    """Epoch → the normalised split of the robots drawn for it: ``draws = (count, passes)``, a
    new set of `count` every `passes` epochs (the usable ones), by `draw` (default
    :func:`aaria.datasets.draw`)."""
    if draw is None:
        from aaria.datasets import draw

    count, passes = draws
    held: dict[int, Split] = {}

    def fresh(epoch: int) -> Split:
        index = epoch // passes
        if index not in held:
            held.clear()
            drawn = draw(dataset.manifest["spec"], count, seed=FRESH_SEED + ((seed % 4096) * 65536 + index) * count)
            every = np.arange(count)
            data = drawn.measure(every, sensing=sensing) if sensing is not None else None
            keep = every[records.usable(drawn, every, data)]
            data = None if data is None else data[keep]
            y, m = records.read_targets(drawn, targets, keep)
            x = norm.apply(records.read_inputs(drawn, spec, keep, data))
            held[index] = split(x, records.read_context(drawn, spec, keep), transform.forward(y, m), m)
        return held[index]

    return fresh


class _progress:
    """A tqdm bar over epochs (or nothing)."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.bar: Any = None

    def __enter__(self) -> Any:
        if self.enabled:
            from tqdm.auto import tqdm

            self.bar = tqdm(desc="fit", unit="epoch")
        return self.bar

    def __exit__(self, *exc: object) -> None:
        if self.bar is not None:
            self.bar.close()
