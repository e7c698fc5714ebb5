"""Scoring an estimator on held-out episodes: :func:`evaluate` returns an :class:`Evaluation`
with the mean relative error (%), the mean absolute error, R² and the error normalised by the
range the truth spans, per output column, overall and by quartile of a label."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from aaria.errors import ArgumentError
from aaria.learn import records

if TYPE_CHECKING:
    from aaria.datasets import Dataset
    from aaria.learn.estimator import Estimator


@dataclass
class Evaluation:
    """Estimates against the truth on `episodes` (rows), one column per output; `mask` marks
    the entries the robots have; `key` is the per-episode value the quartiles are taken of."""

    columns: tuple[str, ...]
    episodes: npt.NDArray[np.int64]
    estimate: npt.NDArray[np.float64]
    truth: npt.NDArray[np.float64]
    mask: npt.NDArray[np.bool_]
    key_name: str
    key: npt.NDArray[np.float64]

    def relative_error(self) -> npt.NDArray[np.float64]:
        """``|estimate − truth| / |truth|`` in %, per entry (NaN where not masked, 100 % where the
        estimate is not finite, NaN where the truth is 0)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            err = np.abs(self.estimate - self.truth) / np.abs(self.truth) * 100
        err = np.where(np.isfinite(self.estimate), err, 100.0)
        return np.where(self.mask & (self.truth != 0), err, np.nan)

    def mean_relative_error(self, rows: npt.NDArray[np.bool_] | None = None) -> npt.NDArray[np.float64]:
        """Per column, the mean relative error in % over `rows` (all by default)."""
        err = self.relative_error() if rows is None else self.relative_error()[rows]
        return _column_means(err)

    def absolute_error(self) -> npt.NDArray[np.float64]:
        """Per column, the mean absolute error in the label's unit."""
        return _column_means(np.where(self.mask, np.abs(self.estimate - self.truth), np.nan))

    def normalised_error(self) -> npt.NDArray[np.float64]:
        """Per column, the mean absolute error over the range the truth spans (min to max over
        these episodes): Aaria-v1's normalised error when the episodes span the prior."""
        span = np.array([np.ptp(self.truth[self.mask[:, j], j]) if self.mask[:, j].any() else np.nan for j in range(len(self.columns))])
        return self.absolute_error() / np.where(span > 0, span, np.nan)

    def r2(self) -> npt.NDArray[np.float64]:
        """Per column, the coefficient of determination."""
        out = np.full(len(self.columns), np.nan)
        for j in range(len(self.columns)):
            t, e = self.truth[self.mask[:, j], j], self.estimate[self.mask[:, j], j]
            if t.size > 1 and np.var(t) > 0:
                out[j] = 1 - np.mean((e - t) ** 2) / np.var(t)
        return out

    def quartiles(self) -> npt.NDArray[np.int64]:
        """Each episode's quartile (0 … 3) of :attr:`key`, Q1 (0) the smallest."""
        edges = np.quantile(self.key, [0.25, 0.5, 0.75])
        return np.searchsorted(edges, self.key, side="right").astype(np.int64)

    def table(self) -> str:
        """A Markdown table: per column, mean relative error overall and per quartile of the key,
        mean absolute error, normalised error and R²."""
        q = self.quartiles()
        head = f"| column | error, all | Q1 | Q2 | Q3 | Q4 (by {self.key_name}) | abs. error | normalised | R² |"
        lines = [head, "|---" * 9 + "|"]
        per_q = [self.mean_relative_error(q == k) for k in range(4)]
        overall, mae, norm, r2 = self.mean_relative_error(), self.absolute_error(), self.normalised_error(), self.r2()
        for j, name in enumerate(self.columns):
            cells = [f"{overall[j]:.3g} %"] + [f"{per_q[k][j]:.3g} %" for k in range(4)] + [f"{mae[j]:.3g}", f"{norm[j]:.3g}", f"{r2[j]:.6f}"]
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
        return "\n".join(lines)


def _column_means(err: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    counts = np.isfinite(err).sum(0)
    return np.where(counts > 0, np.nansum(err, 0) / np.maximum(counts, 1), np.nan)


def evaluate(estimator: Estimator, dataset: Dataset, episodes: Any = None, data: Any = None, by: str | None = None) -> Evaluation:
    """Scores `estimator` on the chosen episodes of `dataset` (or on `data`, records shaped like
    them, e.g. ``dataset.measure(...)`` of those episodes), leaving out flagged or non-finite
    ones; quartiles by label `by` (its first entry; default: the first target)."""
    estimator.check(dataset)
    key_name = by or estimator.targets[0]
    if key_name not in dataset.labels:
        raise ArgumentError(f"by: the dataset has no label {key_name!r}")
    idx = records.episode_indices(dataset, episodes)
    if len(idx) == 0:
        raise ArgumentError(f"episodes: the selection holds no episode (the dataset has {len(dataset)})")
    keep = records.usable(dataset, idx, data)
    if not keep.any():
        raise ArgumentError("episodes: none of the chosen episodes is usable (all diverged or non-finite)")
    chosen = idx[keep]
    estimate = estimator.predict(dataset, chosen, None if data is None else np.asarray(data)[keep])
    truth, mask = records.read_targets(dataset, estimator.targets, chosen)
    key = np.asarray(dataset.labels[key_name][chosen], np.float64).reshape(len(chosen), -1)[:, 0]
    return Evaluation(estimator.columns, chosen, estimate, truth, mask, key_name, key)
