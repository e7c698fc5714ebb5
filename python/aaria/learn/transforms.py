"""Normalisations fitted on the training records and targets, stored with an estimator.

- :class:`InputNorm`: every channel clipped to a wide robust range (:func:`clip_bounds`),
  centred (on its mean at each sample time, or over the whole
  record) and the channels decorrelated by ZCA whitening (``z = W (x − μ)``, W = U·diag(1/√(λ +
  ε))·Uᵀ of the channels' covariance). Whitening brings out what two nearly collinear channels
  differ by — a torque and the damping force it mostly drives are such a pair — which a network
  would otherwise have to find by cancelling large weights to five digits.
- :class:`TargetTransform`: each target column in logarithms when all its training values are
  positive (relative error is what counts), then standardised.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

#: Eigenvalues of the channel covariance below this fraction of the largest are raised to it.
WHITEN_FLOOR = 1e-9


@dataclass
class InputNorm:
    """``z = W (clip(x) − μ)`` per sample: `low`, `high` ``(C,)`` the clip bounds, `mean` ``(C,
    T)`` (one column repeated when centred per channel), `whiten` ``(C, C)``."""

    low: npt.NDArray[np.float64]
    high: npt.NDArray[np.float64]
    mean: npt.NDArray[np.float64]
    whiten: npt.NDArray[np.float64]

    @classmethod
    def fit(cls, x: npt.NDArray[np.float32], centre: str = "time", decorrelate: bool = True) -> InputNorm:
        """Fits on training inputs `x` ``(n, C, T)``; `centre` ``"time"`` (the mean at each sample
        time) or ``"channel"``; `decorrelate` False scales each channel to unit variance only."""
        n, c, t = x.shape
        low, high = clip_bounds(x)
        mean = np.zeros((c, t))
        for block in _blocks(x, low, high):
            mean += block.sum(0)
        mean /= n
        if centre == "channel":
            mean[:] = mean.mean(axis=1, keepdims=True)
        cov = np.zeros((c, c))
        for block in _blocks(x, low, high):
            d = block - mean
            cov += np.einsum("nct,ndt->cd", d, d)
        cov /= n * t
        return cls(low, high, mean, _whitening(cov) if decorrelate else _scaling(cov))

    def apply(self, x: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]:
        """Normalised copy of `x` ``(n, C, T)``, float32 (computed in float64)."""
        out = np.empty(x.shape, np.float32)
        for start, block in zip(range(0, len(x), BLOCK), _blocks(x, self.low, self.high)):
            out[start : start + BLOCK] = np.einsum("cd,ndt->nct", self.whiten, block - self.mean)
        return out

    def to_dict(self) -> dict[str, Any]:
        return {"low": self.low, "high": self.high, "mean": self.mean, "whiten": self.whiten}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> InputNorm:
        return cls(*(np.asarray(d[k], np.float64) for k in ("low", "high", "mean", "whiten")))


def _scaling(cov: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Diagonal: each channel to unit variance; a channel whose variance is below
    :data:`WHITEN_FLOOR` of the largest gets gain 0 (it was constant in training)."""
    var = np.diag(cov)
    keep = var > WHITEN_FLOOR * max(var.max(), 1e-300)
    return np.diag(np.where(keep, 1.0 / np.sqrt(np.where(keep, var, 1.0)), 0.0))


def _whitening(cov: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """ZCA: U·diag(g)·Uᵀ with g = 1/√λ; a direction whose eigenvalue is below
    :data:`WHITEN_FLOOR` of the largest gets g = 0 (the training data never moved along it, and
    noise there at prediction must not be amplified)."""
    lam, u = np.linalg.eigh(cov)
    keep = lam > WHITEN_FLOOR * max(lam.max(), 1e-300)
    g = np.where(keep, 1.0 / np.sqrt(np.where(keep, lam, 1.0)), 0.0)
    return (u * g) @ u.T


#: Records per block when normalising.
BLOCK = 2048
#: Clip bounds: this many robust standard deviations (from the 1st and 99th percentiles) beyond them.
CLIP_WIDTH = 10.0


def clip_bounds(x: npt.NDArray[np.float32], records: int = 2000) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Per channel, the bounds inputs are clipped to before normalising: the 1st and 99th
    percentiles over (up to) `records` evenly spaced records, widened by :data:`CLIP_WIDTH` times
    their spread's robust standard deviation. A few records of runaway motion (a light link spun
    up to 1e5 rad/s²) would otherwise set a channel's scale and flatten every other record. A
    channel constant over 98 % of the samples takes its percentiles from its other samples; a
    channel constant throughout is not clipped."""
    sample = np.asarray(x[:: max(1, len(x) // records)], np.float64).transpose(1, 0, 2).reshape(x.shape[1], -1)
    low, high = np.full(len(sample), -np.inf), np.full(len(sample), np.inf)
    for c, values in enumerate(sample):
        p1, p99 = np.percentile(values, [1, 99])
        if p99 - p1 <= 1e-12 * max(abs(p1), abs(p99)):  # mostly constant: spread from the rest
            middle = np.median(values)
            moving = values[values != middle]
            if moving.size == 0:
                continue
            p1, p99 = min(middle, np.percentile(moving, 1)), max(middle, np.percentile(moving, 99))
        sigma = (p99 - p1) / (2 * 2.326)
        low[c], high[c] = p1 - CLIP_WIDTH * sigma, p99 + CLIP_WIDTH * sigma
    return low, high


def _blocks(x: npt.NDArray[np.float32], low: npt.NDArray[np.float64], high: npt.NDArray[np.float64]) -> Any:
    """`x` in float64 blocks of :data:`BLOCK` records, clipped per channel to [low, high]."""
    for start in range(0, len(x), BLOCK):
        yield np.clip(np.asarray(x[start : start + BLOCK], np.float64), low[:, None], high[:, None])


@dataclass
class TargetTransform:
    """Per column: ``y' = (f(y) − mean) / std`` with f = log where `log` is set; values below
    `floor` (a tenth of the smallest training value) are read as the floor, so a zero the
    training set lacked cannot become −∞."""

    log: npt.NDArray[np.bool_]
    mean: npt.NDArray[np.float64]
    std: npt.NDArray[np.float64]
    floor: npt.NDArray[np.float64]

    @classmethod
    def fit(cls, y: npt.NDArray[np.float64], mask: npt.NDArray[np.bool_]) -> TargetTransform:
        """Fits on the training targets `y` ``(n, k)``, counting only entries where `mask`."""
        k = y.shape[1]
        log, mean, std, floor = np.zeros(k, bool), np.zeros(k), np.ones(k), np.ones(k)
        for j in range(k):
            v = y[mask[:, j], j]
            if v.size == 0:
                continue
            log[j] = bool((v > 0).all())
            floor[j] = v.min() / 10 if log[j] else 1.0
            f = np.log(v) if log[j] else v
            mean[j] = f.mean()
            std[j] = f.std() if f.std() > 1e-12 * max(1.0, abs(f.mean())) else 1.0
        return cls(log, mean, std, floor)

    def forward(self, y: npt.NDArray[np.float64], mask: npt.NDArray[np.bool_]) -> npt.NDArray[np.float32]:
        """Transformed targets, 0 where not `mask`."""
        safe = np.where(mask, y, np.where(self.log, 1.0, 0.0))
        f = np.where(self.log, np.log(np.where(self.log, np.maximum(safe, self.floor), 1.0)), safe)
        return np.where(mask, (f - self.mean) / self.std, 0.0).astype(np.float32)

    def inverse(self, z: npt.NDArray[Any]) -> npt.NDArray[np.float64]:
        """Physical values of network outputs `z` ``(n, k)``."""
        f = np.asarray(z, np.float64) * self.std + self.mean
        return np.where(self.log, np.exp(np.minimum(f, 700.0)), f)

    def to_dict(self) -> dict[str, Any]:
        return {"log": self.log, "mean": self.mean, "std": self.std, "floor": self.floor}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> TargetTransform:
        return cls(np.asarray(d["log"], bool), *(np.asarray(d[k], np.float64) for k in ("mean", "std", "floor")))
