"""Scoring identification agents the way the leaderboard does (docs/envs.md, *Identification
leaderboard*): one episode on each held-out robot (env seeds 50 000–50 255), the estimates of the
last step, the mean normalised error |estimate − truth| / (prior range) per group.

>>> errors = aaria.leaderboards.sysid.score(aaria.leaderboards.sysid.prior_middle)         # doctest: +SKIP
>>> errors["overall"].mean()                                      # doctest: +SKIP
0.269...
"""

from __future__ import annotations

from collections.abc import Callable

import gymnasium
import numpy as np

from aaria.envs import AariaVectorEnv
from aaria.errors import ArgumentError

#: The first held-out robot and how many there are: env seeds 50 000 … 50 255.
HELD_OUT_SEED, HELD_OUT = 50_000, 256

#: The estimate entries of each group, as indices into ``info["parameters"]``.
GROUPS = {"payload": slice(0, 1), "link masses": slice(1, 7), "link lengths": slice(7, 13)}

#: Excitation efforts before the estimates in an action.
EXCITATION = 6

Policy = Callable[[np.ndarray], np.ndarray]


def group_errors(estimates: np.ndarray, truth: np.ndarray, mask: np.ndarray, low: np.ndarray, high: np.ndarray) -> dict[str, np.ndarray]:
    """Per robot (rows): the mean normalised error of each group of :data:`GROUPS` and of all its
    quantities (``"overall"``); `mask` marks the quantities a robot has, `low` and `high` are the
    prior range of each quantity."""
    err = np.abs(estimates - truth) / (high - low) * mask
    out = {name: err[:, s].sum(1) / np.maximum(mask[:, s].sum(1), 1) for name, s in GROUPS.items()}
    out["overall"] = err.sum(1) / mask.sum(1)
    return out


def decode(actions: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """The estimates the estimate entries of `actions` (rows) state: ``lo + (a + 1)/2 · (hi − lo)``."""
    a = np.clip(actions[:, EXCITATION:], -1.0, 1.0)
    return low + 0.5 * (a + 1.0) * (high - low)


def estimates(action: np.ndarray, info: dict) -> dict[str, float | np.ndarray]:
    """What one `Aaria-v0`/`Aaria-v1` action estimates, in physical units, for the robot of the
    reset `info` (its ``prior_low``, ``prior_high`` and ``parameters_mask``): ``payload_mass`` (kg),
    ``link_masses`` (kg) and ``link_lengths`` (m), one entry per link the robot has, base first
    (:func:`truth` gives the true values in the same layout)."""
    value = decode(np.asarray(action, dtype=np.float64).reshape(1, -1), np.asarray(info["prior_low"]), np.asarray(info["prior_high"]))[0]
    return _named(value, info)


def truth(info: dict) -> dict[str, float | np.ndarray]:
    """The reset `info`'s true values in the layout of :func:`estimates` (kg, kg, m)."""
    return _named(np.asarray(info["parameters"], dtype=np.float64), info)


def _named(value: np.ndarray, info: dict) -> dict[str, float | np.ndarray]:
    mask = np.asarray(info["parameters_mask"], dtype=bool)
    named: dict[str, float | np.ndarray] = {"payload_mass": float(value[GROUPS["payload"]][0])}
    for key, group in (("link_masses", "link masses"), ("link_lengths", "link lengths")):
        named[key] = value[GROUPS[group]][mask[GROUPS[group]]]
    return named


def score(policy: Policy, env_id: str = "Aaria-v1", seed: int = HELD_OUT_SEED, episodes: int = HELD_OUT) -> dict[str, np.ndarray]:
    """Runs `policy` (a batch of observations → a batch of actions) for one episode on each robot
    ``seed, seed + 1, …`` of `env_id` and returns the per-robot errors of its last step's
    estimates (:func:`group_errors`)."""
    spec = gymnasium.spec(env_id)
    if spec.kwargs.get("spec") not in ("aaria-v0", "aaria-v1"):
        raise ArgumentError(f"env_id: {env_id!r} is not an identification id (Aaria-v0, Aaria-v1)")
    venv = AariaVectorEnv(num_envs=episodes, autoreset_mode="Disabled", **spec.kwargs)
    obs, _ = venv.reset(seed=seed)
    labels = [venv.labels(i) for i in range(episodes)]
    done = np.zeros(episodes, dtype=bool)
    while not done.all():
        actions = np.asarray(policy(obs), dtype=np.float32)
        obs, _, terminated, truncated, _ = venv.step(actions)
        done = terminated | truncated
    venv.close()
    truth = np.array([lab["parameters"] for lab in labels])
    mask = np.array([lab["parameters_mask"] for lab in labels], dtype=float)
    low, high = np.asarray(labels[0]["prior_low"]), np.asarray(labels[0]["prior_high"])
    return group_errors(decode(actions, low, high), truth, mask, low, high)


def prior_middle(obs: np.ndarray) -> np.ndarray:
    """The trivial baseline: no excitation, every estimate at the middle of its prior range."""
    return np.zeros((obs.shape[0], EXCITATION + 13), np.float32)


def random_policy(seed: int = 0) -> Policy:
    """Every action entry (excitation and estimates) uniform in [-1, 1], seeded."""
    rng = np.random.default_rng(seed)
    return lambda obs: rng.uniform(-1.0, 1.0, (obs.shape[0], EXCITATION + 13)).astype(np.float32)
