"""The training loop of :func:`aaria.learn.fit`: AdamW, a linear warm-up into a cosine decay
to zero over the run, masked mean-squared error in the standardised target space, the best
validation epoch kept. With ``crop`` < 1, every training batch reads a window of that fraction of
the record at a random offset (validation and prediction read whole records): for records whose
excitation is stationary, each window is another record of the same robot.

A run is bounded by `epochs`, by a wall-clock `budget` (seconds), or both. With a budget, the
first epoch is timed and the number of epochs set from it, so that the schedule still anneals to
zero within the budget (at least the warm-up and one epoch more run, however long they take);
the run is then deterministic given the seed, the thread count and that number
(``history["epochs"]``), which ``epochs=`` reproduces exactly.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import torch
from torch import nn


@dataclass
class Recipe:
    """How to train: `epochs` and/or `budget` (s) bound the run; `batch_size`, peak learning rate
    `lr`, `weight_decay`, the linear warm-up in epochs and the fraction `crop` of the record a
    training batch reads."""

    epochs: int | None = None
    budget: float | None = None
    batch_size: int = 64
    lr: float = 2e-3
    weight_decay: float = 1e-4
    warmup: float = 1.0
    crop: float = 1.0


@dataclass
class Split:
    """Normalised tensors of one split: inputs, context, targets and their mask."""

    x: torch.Tensor
    c: torch.Tensor
    y: torch.Tensor
    m: torch.Tensor


def split(x: npt.NDArray[np.float32], c: npt.NDArray[np.float32], y: npt.NDArray[np.float32], m: npt.NDArray[np.bool_]) -> Split:
    return Split(torch.from_numpy(x), torch.from_numpy(c), torch.from_numpy(y), torch.from_numpy(m.astype(np.float32)))


def masked_mse(pred: torch.Tensor, y: torch.Tensor, m: torch.Tensor) -> torch.Tensor:
    """Mean of the squared errors of the entries the robot has."""
    return ((pred - y) ** 2 * m).sum() / m.sum().clamp(min=1.0)


def predict_batches(model: nn.Module, x: torch.Tensor, c: torch.Tensor, batch: int = 512) -> torch.Tensor:
    """The model's outputs for every row, in batches, without gradients."""
    model.eval()
    with torch.no_grad():
        return torch.cat([model(x[i : i + batch], c[i : i + batch]) for i in range(0, len(x), batch)]) if len(x) else torch.zeros(0)


def validation_loss(model: nn.Module, val: Split) -> float:
    return float(masked_mse(predict_batches(model, val.x, val.c), val.y, val.m))


def _schedule(optimiser: torch.optim.Optimizer, recipe: Recipe, per_epoch: int, total: list[int]) -> torch.optim.lr_scheduler.LambdaLR:
    """Linear warm-up over ``recipe.warmup`` epochs, then cosine to zero at ``total[0]`` steps (a
    list: set after the first epoch when the run is bounded by a budget; the warm-up does not
    depend on it, so a budget run and an ``epochs=`` run of as many epochs take the same steps)."""
    warm = max(1, int(recipe.warmup * per_epoch))

    def factor(step: int) -> float:
        if step < warm:
            return (step + 1) / warm
        return 0.5 * (1 + math.cos(math.pi * min(1.0, (step - warm) / max(1, total[0] - warm))))

    return torch.optim.lr_scheduler.LambdaLR(optimiser, factor)


def train(
    model: nn.Module,
    train_split: Split,
    val: Split,
    recipe: Recipe,
    seed: int,
    fresh_inputs: Callable[[int], torch.Tensor | Split] | None = None,
    progress: Any = None,
) -> dict[str, Any]:
    """Trains `model` in place, leaving it at its best validation epoch; returns the history
    (per-epoch train and validation loss, epochs run, seconds). `fresh_inputs(epoch)`, if given,
    returns new training inputs for the same episodes (a tensor: fresh sensor noise every epoch;
    epoch 0's are the stored ones) or a whole new split (fresh robots every epoch)."""
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    start = time.perf_counter()
    first = None if fresh_inputs is None else fresh_inputs(0)  # timed with epoch 0, as every draw
    rows = len(first.x) if isinstance(first, Split) else len(train_split.x)  # a fresh set's, whatever its size
    per_epoch = max(1, math.ceil(rows / recipe.batch_size))
    planned = recipe.epochs if recipe.epochs is not None else 10_000
    total = [planned * per_epoch]
    optimiser = torch.optim.AdamW(model.parameters(), lr=recipe.lr, weight_decay=recipe.weight_decay)
    scheduler = _schedule(optimiser, recipe, per_epoch, total)
    history: dict[str, Any] = {"train_loss": [], "val_loss": [], "lr": [], "best_epoch": 0, "seconds": 0.0}
    best, best_state = math.inf, None
    epoch = 0
    while epoch < planned:
        fresh = first if epoch == 0 or fresh_inputs is None else fresh_inputs(epoch)
        data = fresh if isinstance(fresh, Split) else train_split
        x = fresh if isinstance(fresh, torch.Tensor) else data.x
        history["train_loss"].append(_one_epoch(model, x, data, optimiser, scheduler, recipe, rng))
        history["val_loss"].append(validation_loss(model, val) if len(val.x) else history["train_loss"][-1])
        history["lr"].append(float(optimiser.param_groups[0]["lr"]))
        if epoch == 0 and recipe.budget is not None:
            fits = max(math.ceil(recipe.warmup) + 1, int(recipe.budget / max(time.perf_counter() - start, 1e-6)))
            planned = min(planned, fits)
            total[0] = planned * per_epoch
        if history["val_loss"][-1] < best:
            best, best_state = history["val_loss"][-1], {k: v.clone() for k, v in model.state_dict().items()}
            history["best_epoch"] = epoch
        epoch += 1
        if progress is not None:
            progress.total = planned
            progress.set_postfix(train=f"{history['train_loss'][-1]:.2e}", val=f"{history['val_loss'][-1]:.2e}", refresh=False)
            progress.update(1)
    if best_state is not None:
        model.load_state_dict(best_state)
    history["epochs"] = epoch
    history["planned_epochs"] = planned
    history["seconds"] = time.perf_counter() - start
    return history


def _one_epoch(
    model: nn.Module,
    x: torch.Tensor,
    data: Split,
    optimiser: torch.optim.Optimizer,
    scheduler: torch.optim.lr_scheduler.LambdaLR,
    recipe: Recipe,
    rng: np.random.Generator,
) -> float:
    """One pass over the training rows in a fresh random order (each batch a window of
    ``recipe.crop`` of the samples at a random offset); returns the mean batch loss."""
    model.train()
    losses = []
    samples = x.shape[-1]
    window = max(1, min(samples, round(recipe.crop * samples)))
    for idx in np.array_split(rng.permutation(len(x)), max(1, math.ceil(len(x) / recipe.batch_size))):
        i = torch.from_numpy(idx)
        start = int(rng.integers(0, samples - window + 1)) if window < samples else 0  # whole records draw nothing
        loss = masked_mse(model(x[i][..., start : start + window], data.c[i]), data.y[i], data.m[i])
        optimiser.zero_grad(set_to_none=True)
        loss.backward()
        optimiser.step()
        scheduler.step()
        losses.append(float(loss.detach()))
    return float(np.mean(losses))
