"""Active identification on ``AariaActive-v0``: the agent chooses the torques, a learned estimator
reads the episode's record (the environment's own observations) at its end, and the reward is
how much better than the prior's middle it then identifies the robot.

- :func:`record`: episodes of the environment under a random excitation, into memory, as a
  :class:`~aaria.datasets.Dataset` that :func:`aaria.learn.fit` trains on (``draw=record``
  draws new robots every epoch the same way).
- :class:`ActiveReward`: a Gymnasium vector wrapper that keeps each sub-env's record and adds the
  estimator's reward on the step an episode ends.
- :func:`make_vec_env`: the wrapped environments as an SB3 ``VecEnv``.
- :func:`score`: a policy's errors on the leaderboard's held-out robots, as ``aaria.leaderboards.sysid.score``.

A record is the 500 observations an episode's steps return (t = 0.01 … 5 s at 100 Hz), each
sample the channels of :data:`RECORD_PARTS` in that order: the efforts the joints receive over
the action scale, the joint states, the accelerations, the 12 IMUs and the tool position.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from gymnasium.vector import AutoresetMode, VectorWrapper

from aaria.datasets.generation import is_integer
from aaria.datasets.loading import Dataset
from aaria.envs import AariaVectorEnv
from aaria.errors import ArgumentError
from aaria.leaderboards.sysid import GROUPS, HELD_OUT, HELD_OUT_SEED, group_errors
from aaria.specs import spec_text

ENV_ID, SPEC = "AariaActive-v0", "aaria-active-v0"
#: The observation parts a record holds, in channel order.
RECORD_PARTS = ("effort", "q", "qd", "qdd", "imu", "tool")
#: The labels an estimator of this task states: Aaria-v1's 13 estimates, in its order.
TARGETS = ("payload_mass", "mass", "length")
#: Episodes stepped at once while recording.
CHUNK = 4096
#: Entropy of the excitation stream of :func:`record` (episode ``s`` is drawn from ``[this, s]``).
EXCITATION_ENTROPY = 0x0AC7_1FE0

Policy = Callable[[np.ndarray], np.ndarray]
IMU_CHANNELS = ("gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z")


class RecordLayout:
    """Where a record's channels sit in the observation of `layout` (``{part: (start, end)}``)."""

    def __init__(self, layout: dict[str, tuple[int, int]]) -> None:
        missing = [p for p in RECORD_PARTS if p not in layout]
        if missing:
            raise ArgumentError(f"observation: a record needs the parts {list(RECORD_PARTS)}; this one lacks {missing}")
        self.columns = np.concatenate([np.arange(*layout[p]) for p in RECORD_PARTS])
        slots = layout["q"][1] - layout["q"][0]
        imus = (layout["imu"][1] - layout["imu"][0]) // 6
        joints = [f"{name}{k}" for name in ("tau", "q", "qd", "qdd") for k in range(slots)]
        self.channels = joints + [f"imu{i}.{c}" for i in range(imus) for c in IMU_CHANNELS] + ["tool_x", "tool_y", "tool_z"]
        self.slots, self.imus = slots, imus

    def rows(self, obs: np.ndarray) -> np.ndarray:
        """``(n, channels)`` float32: the record's sample in each row of `obs`."""
        return np.asarray(obs[:, self.columns], np.float32)


def episode_labels(venv: AariaVectorEnv, envs: Any, layout: RecordLayout) -> dict[str, np.ndarray]:
    """The labels of sub-envs `envs` now, as a dataset's: ``payload_mass``, ``mass`` and
    ``length`` per joint slot, ``joint_type`` (0 none, 1 revolute, 2 prismatic), ``imu_mask``,
    ``seed``, and the prior range ``prior_low``/``prior_high`` of the 13 quantities."""
    rows = [venv.labels(int(i)) for i in envs]
    n, slots = len(rows), layout.slots
    out = {k: np.zeros((n, slots)) for k in ("mass", "length")}
    out.update(payload_mass=np.zeros(n), joint_type=np.zeros((n, slots), np.int64), imu_mask=np.zeros((n, layout.imus), np.int64))
    out.update(prior_low=np.zeros((n, 1 + 2 * slots)), prior_high=np.zeros((n, 1 + 2 * slots)))
    for r, info in enumerate(rows):
        p = np.asarray(info["parameters"])
        out["payload_mass"][r], out["mass"][r], out["length"][r] = p[0], p[1 : 1 + slots], p[1 + slots :]
        kinds = [j.get("type") for j in json.loads(info["robot"])["joints"]]
        out["joint_type"][r, : len(kinds)] = [2 if k == "prismatic" else 1 for k in kinds]
        out["imu_mask"][r] = np.asarray(info["imu_mounts"]["body"]) >= 0
        out["prior_low"][r], out["prior_high"][r] = info["prior_low"], info["prior_high"]
    return out


def as_dataset(spec: dict[str, Any], layout: RecordLayout, data: np.ndarray, labels: dict[str, np.ndarray], seed: int = 0) -> Dataset:
    """Records `data` ``(n, T, channels)`` with their `labels` as an in-memory dataset of `spec`."""
    channels = [{"name": c, "unit": "1"} for c in layout.channels]
    entries = [{"name": k, "shape": list(v.shape[1:])} for k, v in labels.items()]
    manifest = {"format": 1, "spec": spec, "seed": seed, "episodes": len(data), "samples": data.shape[1], "rate_hz": 100.0}
    manifest.update(copies=["active"], channels=channels, labels=entries, has_noise=False, status="complete", source=ENV_ID)
    return Dataset(path=None, manifest=manifest, data=data, clean=data, labels=labels)


class RandomExcitation:
    """The excitation :func:`record` drives an episode with, each episode's from its own seed:
    per joint a band-limited random signal (16 sinusoids up to a bandwidth drawn log-uniformly in
    0.5-50 Hz, peak drawn in 0.3-1); on half the episodes white noise of a standard deviation
    drawn in 0-1 on top (what PPO's exploration adds); on half (drawn apart) linear feedback of
    the joint's position and velocity, gains drawn in ±2 (what a state-feedback policy adds);
    clipped to [-1, 1]. ``self(obs, t)`` is the actions of step `t` for the rows of `obs`, an
    observation of `layout` (``{part: (start, end)}``)."""

    def __init__(self, seeds: npt.ArrayLike, steps: int, layout: dict[str, tuple[int, int]]) -> None:
        seeds = np.atleast_1d(seeds)
        slots, t = layout["q"][1] - layout["q"][0], (np.arange(steps) * 0.01)[:, None, None]
        self.open_loop = np.empty((len(seeds), steps, slots), np.float32)
        self.gains = np.zeros((len(seeds), 2, slots))
        for e, s in enumerate(seeds):
            rng = np.random.default_rng([EXCITATION_ENTROPY, int(s)])
            bandwidth = np.exp(rng.uniform(np.log(0.5), np.log(50.0), (slots, 1)))
            freq, phase = rng.uniform(0, 1, (slots, 16)) * bandwidth, rng.uniform(0, 2 * np.pi, (slots, 16))
            weight = rng.uniform(0, 1, (slots, 16))
            weight *= rng.uniform(0.3, 1.0, (slots, 1)) / weight.sum(1, keepdims=True)
            noise = rng.uniform(0, 1, slots) * (rng.uniform() < 0.5)
            self.open_loop[e] = (weight * np.sin(2 * np.pi * freq * t + phase)).sum(-1) + noise * rng.standard_normal((steps, slots))
            self.gains[e] = rng.uniform(-2.0, 2.0, (2, slots)) * (rng.uniform() < 0.5)
        self.q, self.qd = slice(*layout["q"]), slice(*layout["qd"])

    def __call__(self, obs: np.ndarray, t: int) -> np.ndarray:
        feedback = self.gains[:, 0] * obs[:, self.q] + self.gains[:, 1] * obs[:, self.qd]
        return np.clip(self.open_loop[:, t] + feedback, -1.0, 1.0).astype(np.float32)


def record(spec: Any = SPEC, episodes: int = 1000, seed: int = 0, *, policy: Policy | None = None) -> Dataset:
    """`episodes` episodes of the environment (robots of env seeds ``seed, seed + 1, …``) under
    :class:`RandomExcitation` (or `policy`: observations → actions, batched), recorded into an
    in-memory dataset; a diverged episode is flagged (``diverged``) and its record zero after."""
    if not is_integer(episodes) or not 1 <= episodes <= 100_000:
        raise ArgumentError(f"episodes: an integer from 1 to 100000, got {episodes!r}")
    if not is_integer(seed) or not 0 <= seed < 2**63 - episodes:
        raise ArgumentError(f"seed: an integer in [0, 2**63 - episodes), got {seed!r}")
    text = spec_text(spec)
    spec_dict = json.loads(text)
    parts, labels = [], []
    for start in range(0, int(episodes), CHUNK):
        n = min(CHUNK, int(episodes) - start)
        data, chunk_labels, layout = _record_chunk(spec_dict, n, int(seed) + start, policy)
        parts.append(data)
        labels.append(chunk_labels)
    joined = {k: np.concatenate([lab[k] for lab in labels]) for k in labels[0]}
    return as_dataset(spec_dict, layout, np.concatenate(parts), joined, int(seed))


def _record_chunk(spec: dict[str, Any], n: int, seed: int, policy: Policy | None) -> tuple[np.ndarray, dict[str, np.ndarray], RecordLayout]:
    venv = AariaVectorEnv(num_envs=n, spec=spec, autoreset_mode=AutoresetMode.SAME_STEP)
    layout = RecordLayout(venv.layout)
    obs, _ = venv.reset(seed=seed)
    labels = episode_labels(venv, range(n), layout)
    steps = venv.native.episode_steps
    excite = RandomExcitation(np.arange(seed, seed + n), steps, venv.layout)
    data = np.zeros((n, steps, len(layout.channels)), np.float32)
    live = np.ones(n, dtype=bool)
    for t in range(steps):
        action = excite(obs, t) if policy is None else np.asarray(policy(obs), np.float32)
        obs, _, terminated, truncated, info = venv.step(action)
        ended = terminated | truncated
        last = _last_observations(obs, ended, info)
        data[live, t] = layout.rows(last[live])
        live &= ~(ended & (t < steps - 1))
    venv.close()
    labels["diverged"] = (~live).astype(np.int64)
    labels["seed"] = np.arange(seed, seed + n, dtype=np.int64)
    return data, labels, layout


def _last_observations(obs: np.ndarray, ended: np.ndarray, info: dict[str, Any]) -> np.ndarray:
    """Each sub-env's observation after the step: for an episode that ended on it (whose row of
    `obs` is already the next episode's first), its ``final_obs``."""
    if not ended.any():
        return obs
    last = obs.copy()
    for i in np.flatnonzero(ended):
        last[i] = info["final_obs"][i]
    return last


class ActiveReward(VectorWrapper):
    """Keeps each sub-env's record and, on the step its episode ends, adds ``e_prior − e`` to its
    reward (and sets ``info["reward_estimate"]``, 0 on every other step, to it): `e` is the
    overall normalised error (``aaria.leaderboards.sysid.group_errors``) of `estimator`'s estimates from the
    record, ``e_prior`` that of the prior's middle for the same robot; ``info["estimate_error"]``
    and ``info["prior_error"]`` carry both for the envs whose episode ends. An episode cut short
    by a divergence is scored on the record it has (zero after). The environment must be an
    :class:`~aaria.envs.AariaVectorEnv` of ``AariaActive-v0``'s task in ``SAME_STEP`` autoreset
    mode; a reset with ``options={"reset_mask": m}`` restarts the records of the envs in `m`."""

    def __init__(self, env: AariaVectorEnv, estimator: Any) -> None:
        super().__init__(env)
        if env.autoreset_mode != AutoresetMode.SAME_STEP:
            raise ArgumentError("ActiveReward needs an AariaVectorEnv in SAME_STEP autoreset mode")
        self.estimator = _loaded(estimator)
        self.layout = RecordLayout(env.layout)
        self.autoreset_mode = env.autoreset_mode
        self._spec = json.loads(env.spec_text)
        self._data = np.zeros((env.num_envs, env.native.episode_steps, len(self.layout.channels)), np.float32)
        self._t = np.zeros(env.num_envs, dtype=np.int64)
        self._envs = np.arange(env.num_envs)
        self._labels: dict[str, np.ndarray] = {}
        if hasattr(self.estimator, "check"):  # another spec's estimator: refused now, not 500 steps on
            self.estimator.check(as_dataset(self._spec, self.layout, self._data[:0], {}))

    @property
    def native(self) -> Any:
        return self.env.native

    def reset(self, *, seed: Any = None, options: Any = None) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        mask = (options or {}).get("reset_mask")
        if mask is None or not self._labels:
            self._labels = episode_labels(self.env, range(self.num_envs), self.layout)
            self._data[:], self._t[:] = 0.0, 0
        else:
            self._restart(np.flatnonzero(mask))
        return obs, info

    def _restart(self, envs: np.ndarray) -> None:
        """New records for `envs`, whose episodes have just begun: their labels read again."""
        for key, value in episode_labels(self.env, envs, self.layout).items():
            self._labels[key][envs] = value
        self._data[envs], self._t[envs] = 0.0, 0

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(actions)
        ended = terminated | truncated
        last = _last_observations(obs, ended, info)
        self._data[self._envs, self._t] = self.layout.rows(last)  # an episode ends on its last sample
        self._t += 1
        if ended.any():
            done = np.flatnonzero(ended)
            estimate, prior = self._errors(done)
            reward = reward.astype(np.float64, copy=True)
            reward[done] += prior - estimate
            info["reward_estimate"] = np.where(ended, 0.0, info["reward_estimate"])
            info["reward_estimate"][done] = prior - estimate
            for key, value in (("estimate_error", estimate), ("prior_error", prior)):
                info[key], info[f"_{key}"] = np.zeros(self.num_envs), ended
                info[key][done] = value
            self._restart(done)
        return obs, reward, terminated, truncated, info

    def _errors(self, envs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The overall normalised error of the estimator and of the prior's middle for `envs`."""
        labels = {k: v[envs] for k, v in self._labels.items()}
        errors = record_errors(self.estimator, as_dataset(self._spec, self.layout, self._data[envs], labels))
        return errors["overall"], errors["prior"]


def _truth(labels: dict[str, np.ndarray]) -> tuple[np.ndarray, ...]:
    truth = np.concatenate([labels["payload_mass"][:, None], labels["mass"], labels["length"]], axis=1)
    present = labels["joint_type"] != 0
    mask = np.concatenate([np.ones((len(truth), 1), bool), present, present], axis=1).astype(float)
    return truth, mask, labels["prior_low"], labels["prior_high"]


def _loaded(estimator: Any) -> Any:
    from aaria import learn

    if isinstance(estimator, (str, Path)):
        return learn.load(estimator)
    if not hasattr(estimator, "predict"):
        raise ArgumentError(f"estimator: an aaria.learn estimator or the path of one, got {estimator!r}")
    return estimator


def make_vec_env(estimator: Any, n_envs: int = 32, seed: int | None = None, monitor: bool = True, torch_threads: int | None = 1) -> Any:
    """``n_envs`` environments of ``AariaActive-v0`` behind :class:`ActiveReward` as an SB3
    ``VecEnv`` (``VecMonitor`` unless ``monitor=False``); `torch_threads` as for
    :func:`aaria.sb3.make_vec_env`."""
    from stable_baselines3.common.vec_env import VecMonitor

    from aaria import sb3

    sb3.set_torch_threads(torch_threads)
    venv = ActiveReward(AariaVectorEnv(num_envs=n_envs, spec=SPEC, autoreset_mode=AutoresetMode.SAME_STEP), estimator)
    env = sb3.AariaSB3VecEnv(venv)
    if seed is not None:
        env.seed(seed)
    return VecMonitor(env) if monitor else env


def score(policy: Policy, estimator: Any, seed: int = HELD_OUT_SEED, episodes: int = HELD_OUT) -> dict[str, np.ndarray]:
    """Per-robot group errors (``aaria.leaderboards.sysid.group_errors``) of `estimator` reading the record of
    one episode of `policy` on each robot ``seed, seed + 1, …`` (the leaderboard's held-out robots
    by default); ``"prior"`` holds the prior's middle's overall error on the same robots."""
    return record_errors(estimator, record(SPEC, episodes, seed, policy=policy))


def record_errors(estimator: Any, ds: Dataset) -> dict[str, np.ndarray]:
    """Per-record group errors of `estimator` on the records of `ds` (:func:`record`'s), and
    ``"prior"``: the prior's middle's overall error on the same robots."""
    truth, mask, low, high = _truth(ds.labels)
    errors = group_errors(_loaded(estimator).predict(ds), truth, mask, low, high)
    errors["prior"] = prior_errors(ds)["overall"]
    return errors


def prior_errors(ds: Dataset) -> dict[str, np.ndarray]:
    """Per-record group errors of the prior's middle on the robots of `ds` (:func:`record`'s)."""
    truth, mask, low, high = _truth(ds.labels)
    return group_errors(np.broadcast_to((low + high) / 2, truth.shape), truth, mask, low, high)


__all__ = [
    "ENV_ID",
    "GROUPS",
    "RECORD_PARTS",
    "TARGETS",
    "ActiveReward",
    "as_dataset",
    "RandomExcitation",
    "make_vec_env",
    "prior_errors",
    "record",
    "record_errors",
    "score",
]
