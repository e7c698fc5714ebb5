"""The networks of :mod:`aaria.learn`, each built from the shape of its inputs and stored by name
and keyword arguments.

- ``"cnn"`` (:class:`TimedCNN`): a 1-D convolution stack whose features are pooled into a few
  time bins and kept in order, not averaged away: when the excitation is timed (the thesis's
  ramp, step and sine), *when* the record does something is evidence.
- ``"in-context"`` (:class:`InContextEncoder`): one model for every morphology. A residual
  stack of dilated temporal convolutions conditioned on the robot's structure (joint types,
  motion control, IMU presence, by feature-wise scale and shift in every block), pooled by
  attention over time, so records whose excitation is random are read alike wherever things
  happen.

Inputs ``x`` are ``(batch, channels, T)``, the context ``c`` ``(batch, K)``; outputs
``(batch, targets)`` in the standardised target space of :class:`~aaria.learn.transforms.TargetTransform`.
"""

from __future__ import annotations

from typing import Any

import torch
from torch import nn


class TimedCNN(nn.Module):  # type: ignore[misc]
    """Strided convolutions, average-pooled into `bins` time bins, flattened, with the context,
    through a two-layer head."""

    def __init__(self, channels: int, samples: int, context: int, outputs: int, width: int = 64, bins: int = 16, hidden: int = 256) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        c_in, length = channels, samples
        for kernel in (7, 5, 5, 5):
            layers += [nn.Conv1d(c_in, width, kernel, stride=2, padding=kernel // 2), nn.GELU()]
            c_in, length = width, (length + 1) // 2
        self.features = nn.Sequential(*layers, nn.AdaptiveAvgPool1d(min(bins, max(length, 1))), nn.Flatten())
        self.head = nn.Sequential(nn.Linear(width * min(bins, max(length, 1)) + context, hidden), nn.GELU(), nn.Linear(hidden, outputs))

    def forward(self, x: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        return self.head(torch.cat([self.features(x), c], dim=1))  # type: ignore[no-any-return]


class _ConditionedBlock(nn.Module):  # type: ignore[misc]
    """Residual: x + conv(gelu(film(conv(x)))), the scale and shift from the context."""

    def __init__(self, width: int, context: int, dilation: int) -> None:
        super().__init__()
        self.conv1 = nn.Conv1d(width, width, 5, padding=2 * dilation, dilation=dilation)
        self.conv2 = nn.Conv1d(width, width, 1)
        self.film = nn.Linear(context, 2 * width) if context else None

    def forward(self, x: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        h = self.conv1(x)
        if self.film is not None:
            scale, shift = self.film(c).unsqueeze(-1).chunk(2, dim=1)
            h = h * (1 + scale) + shift
        return x + self.conv2(nn.functional.gelu(h))  # type: ignore[no-any-return]


class _SecondMoments(nn.Module):  # type: ignore[misc]
    """Per sample, `m` features of the input and its neighbours (a two-layer convolution whose
    hidden layer the context scales and shifts); over the record, the upper triangle of their
    second-moment matrix, each entry as sign·√|·| and the whole layer-normalised:
    ``(batch, m(m+1)/2)``."""

    def __init__(self, channels: int, context: int, m: int, hidden: int = 128) -> None:
        super().__init__()
        self.inner = nn.Conv1d(channels, hidden, 3, padding=1)
        self.film = nn.Linear(context, 2 * hidden) if context else None
        self.outer = nn.Conv1d(hidden, m, 1)
        self.register_buffer("upper", torch.triu_indices(m, m), persistent=False)
        self.norm = nn.LayerNorm(m * (m + 1) // 2)

    def forward(self, x: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        h = self.inner(x)
        if self.film is not None:
            scale, shift = self.film(c).unsqueeze(-1).chunk(2, dim=1)
            h = h * (1 + scale) + shift
        p = self.outer(nn.functional.gelu(h))
        g = torch.einsum("bit,bjt->bij", p, p)[:, self.upper[0], self.upper[1]] / p.shape[-1]
        return self.norm(torch.sign(g) * torch.sqrt(g.abs() + 1e-8))  # type: ignore[no-any-return]


class InContextEncoder(nn.Module):  # type: ignore[misc]
    """Stem (stride `stem_stride`), `depth` conditioned residual blocks (dilations 1, 2, 4 in
    turn, halving the time axis after every second block), attention pooling with `heads` heads plus
    the mean, with `moments` > 0 the pooled second moments of as many per-sample features
    (:class:`_SecondMoments`), and a head that also reads the context."""

    def __init__(
        self, channels: int, samples: int, context: int, outputs: int, width: int = 96, depth: int = 6, heads: int = 4, stem_stride: int = 2, moments: int = 0
    ) -> None:
        super().__init__()
        self.stem = nn.Conv1d(channels, width, 5, stride=stem_stride, padding=2)
        self.blocks = nn.ModuleList(_ConditionedBlock(width, context, 2 ** (k % 3)) for k in range(depth))
        self.score = nn.Conv1d(width, heads, 1)
        self.moments = _SecondMoments(channels, context, moments) if moments else None
        pooled = width * (heads + 1) + (moments * (moments + 1) // 2 if moments else 0)
        self.head = nn.Sequential(nn.Linear(pooled + context, 2 * width), nn.GELU(), nn.Linear(2 * width, outputs))

    def forward(self, x: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        h = self.stem(x)
        for k, block in enumerate(self.blocks):
            h = block(h, c)
            if k % 2 == 1 and h.shape[-1] > 8:
                h = nn.functional.avg_pool1d(h, 2, ceil_mode=True)
        weights = torch.softmax(self.score(h), dim=-1)  # (batch, heads, T)
        pooled = [torch.einsum("bht,bwt->bhw", weights, h).flatten(1), h.mean(-1)]
        if self.moments is not None:
            pooled.append(self.moments(x, c))
        return self.head(torch.cat([*pooled, c], dim=1))  # type: ignore[no-any-return]


MODELS: dict[str, type[nn.Module]] = {"cnn": TimedCNN, "in-context": InContextEncoder}


def build(kind: str, channels: int, samples: int, context: int, outputs: int, **kwargs: Any) -> nn.Module:
    """The network `kind` (a key of :data:`MODELS`) for inputs of that shape."""
    from aaria.errors import ArgumentError

    if kind not in MODELS:
        raise ArgumentError(f"model: {kind!r} is not one of {sorted(MODELS)}")
    bad = {k: v for k, v in kwargs.items() if not (isinstance(v, int) and not isinstance(v, bool) and v >= 1)}
    if bad:
        raise ArgumentError(f"model_options: sizes are positive integers, got {bad}")
    try:
        return MODELS[kind](channels, samples, context, outputs, **kwargs)
    except (TypeError, ValueError, RuntimeError) as exc:
        raise ArgumentError(f"model_options: {exc}") from None
