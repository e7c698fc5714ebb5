"""Normalisations fitted on the training records and targets, stored with an estimator.

- :class:`InputNorm`: every channel centred (on its mean at each sample time, or over the whole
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
    """``z = W (x − μ)`` per sample: `mean` ``(C, T)`` (one column repeated when centred per
    channel), `whiten` ``(C, C)``."""

    mean: npt.NDArray[np.float64]
    whiten: npt.NDArray[np.float64]

    @classmethod
    def fit(cls, x: npt.NDArray[np.float32], centre: str = "time", decorrelate: bool = True) -> InputNorm:
        """Fits on training inputs `x` ``(n, C, T)``; `centre` ``"time"`` (the mean at each sample
        time) or ``"channel"``; `decorrelate` False scales each channel to unit variance only."""
        n, c, t = x.shape
        mean = np.zeros((c, t))
        for start in range(0, n, 2048):
            mean += np.asarray(x[start : start + 2048], np.float64).sum(0)
        mean /= n
        if centre == "channel":
            mean[:] = mean.mean(axis=1, keepdims=True)
        cov = np.zeros((c, c))
        for start in range(0, n, 2048):
            d = np.asarray(x[start : start + 2048], np.float64) - mean
            cov += np.einsum("nct,ndt->cd", d, d)
        cov /= n * t
        if not decorrelate:
            return cls(mean, np.diag(1.0 / np.sqrt(np.maximum(np.diag(cov), 1e-30))))
        lam, u = np.linalg.eigh(cov)
        lam = np.maximum(lam, WHITEN_FLOOR * max(lam.max(), 1e-30))
        return cls(mean, (u / np.sqrt(lam)) @ u.T)

    def apply(self, x: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]:
        """Normalised copy of `x` ``(n, C, T)``, float32 (computed in float64)."""
        out = np.empty(x.shape, np.float32)
        for start in range(0, len(x), 2048):
            d = np.asarray(x[start : start + 2048], np.float64) - self.mean
            out[start : start + 2048] = np.einsum("cd,ndt->nct", self.whiten, d)
        return out

    def to_dict(self) -> dict[str, Any]:
        return {"mean": self.mean, "whiten": self.whiten}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> InputNorm:
        return cls(np.asarray(d["mean"], np.float64), np.asarray(d["whiten"], np.float64))


@dataclass
class TargetTransform:
    """Per column: ``y' = (f(y) − mean) / std`` with f = log where `log` is set."""

    log: npt.NDArray[np.bool_]
    mean: npt.NDArray[np.float64]
    std: npt.NDArray[np.float64]

    @classmethod
    def fit(cls, y: npt.NDArray[np.float64], mask: npt.NDArray[np.bool_]) -> TargetTransform:
        """Fits on the training targets `y` ``(n, k)``, counting only entries where `mask`."""
        k = y.shape[1]
        log, mean, std = np.zeros(k, bool), np.zeros(k), np.ones(k)
        for j in range(k):
            v = y[mask[:, j], j]
            if v.size == 0:
                continue
            log[j] = bool((v > 0).all())
            f = np.log(v) if log[j] else v
            mean[j] = f.mean()
            std[j] = f.std() if f.std() > 1e-12 * max(1.0, abs(f.mean())) else 1.0
        return cls(log, mean, std)

    def forward(self, y: npt.NDArray[np.float64], mask: npt.NDArray[np.bool_]) -> npt.NDArray[np.float32]:
        """Transformed targets, 0 where not `mask`."""
        safe = np.where(mask, y, np.where(self.log, 1.0, 0.0))
        f = np.where(self.log, np.log(np.where(self.log, np.maximum(safe, 1e-300), 1.0)), safe)
        return np.where(mask, (f - self.mean) / self.std, 0.0).astype(np.float32)

    def inverse(self, z: npt.NDArray[Any]) -> npt.NDArray[np.float64]:
        """Physical values of network outputs `z` ``(n, k)``."""
        f = np.asarray(z, np.float64) * self.std + self.mean
        return np.where(self.log, np.exp(np.minimum(f, 700.0)), f)

    def to_dict(self) -> dict[str, Any]:
        return {"log": self.log, "mean": self.mean, "std": self.std}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> TargetTransform:
        return cls(np.asarray(d["log"], bool), np.asarray(d["mean"], np.float64), np.asarray(d["std"], np.float64))
