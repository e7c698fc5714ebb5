"""Stable-Baselines3 over the native batch: an SB3 ``VecEnv`` with no subprocesses.

>>> from stable_baselines3 import PPO                       # doctest: +SKIP
>>> PPO("MlpPolicy", aaria.sb3.make_vec_env("AariaReach-v0", n_envs=64)).learn(100_000)
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode

from aaria._optional import require

require("stable_baselines3", "aaria.sb3")
from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize  # noqa: E402

from aaria.envs import AariaVectorEnv  # noqa: E402
from aaria.errors import ArgumentError  # noqa: E402


class AariaSB3VecEnv(VecEnv):
    """An SB3 ``VecEnv`` over :class:`AariaVectorEnv` in SAME_STEP mode: on the step an episode
    ends, ``infos[i]["terminal_observation"]`` holds its last observation and the returned row is
    already the next episode's; ``infos[i]["TimeLimit.truncated"]`` marks time-limit ends."""

    def __init__(self, venv: AariaVectorEnv) -> None:
        if venv.autoreset_mode != AutoresetMode.SAME_STEP:
            raise ValueError("AariaSB3VecEnv needs an AariaVectorEnv in SAME_STEP autoreset mode")
        self.venv = venv
        self._actions: np.ndarray | None = None
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)

    def reset(self) -> np.ndarray:
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        obs, _ = self.venv.reset(seed=seeds)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.float32)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        assert self._actions is not None, "step_async first"
        obs, reward, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        infos = _per_env_infos(info, self.num_envs)
        for i in range(self.num_envs):
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = info["final_obs"][i]
        return obs, reward.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def _indices(self, indices: None | int | Sequence[int]) -> list[int]:
        return list(self._get_indices(indices))

    def get_attr(self, attr_name: str, indices: None | int | Sequence[int] = None) -> list[Any]:
        return [getattr(self.venv, attr_name, None) for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: None | int | Sequence[int] = None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *args: Any, indices: None | int | Sequence[int] = None, **kwargs: Any) -> list[Any]:
        method = getattr(self.venv, method_name)
        return [method(*args, **kwargs) for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gymnasium.Wrapper], indices: None | int | Sequence[int] = None) -> list[bool]:
        return [False for _ in self._indices(indices)]


_EPISODE_END_KEYS = ("final_obs", "final_info")


def _per_env_infos(info: dict[str, Any], num_envs: int) -> list[dict[str, Any]]:
    """Gymnasium's vector info (an array per key, ``_key`` marking the sub-envs that have it) as
    one dict per sub-env, as SB3 hands ``infos[i]`` to ``VecMonitor``, callbacks and loggers
    (reward terms, ``estimate_error``); the episode-end entries are handed on separately."""
    infos: list[dict[str, Any]] = [{} for _ in range(num_envs)]
    for key, values in info.items():
        if key.startswith("_") or key in _EPISODE_END_KEYS:
            continue
        present = info.get(f"_{key}", np.ones(num_envs, dtype=bool))
        for i in np.flatnonzero(present):
            value = values[i]
            infos[i][key] = value.item() if isinstance(value, np.generic) else value
    return infos


def _same_step_venv(env_id: str, num_envs: int, env_kwargs: dict[str, Any]) -> AariaVectorEnv:
    """The native vector env of a registered id in SAME_STEP mode; ``env_kwargs`` override the
    registered kwargs."""
    kwargs = {**gymnasium.spec(env_id).kwargs, **env_kwargs}
    return AariaVectorEnv(num_envs=num_envs, autoreset_mode=AutoresetMode.SAME_STEP, **kwargs)


def make_vec_env(
    env_id: str = "AariaReach-v0",
    n_envs: int = 8,
    seed: int | None = None,
    monitor: bool = True,
    torch_threads: int | None = 1,
    **env_kwargs: Any,
) -> VecEnv:
    """``n_envs`` native environments as an SB3 ``VecEnv`` (with ``VecMonitor`` for episode
    statistics unless ``monitor=False``); ``env_kwargs`` (``spec``, ``observation``) override the
    registered ones.

    ``torch_threads`` sets torch's intra-op threads (``torch.set_num_threads``, process-wide) for
    the policy that will train on it: 1 by default, because the env steps on every core between
    the policy's small matrix products, and while other work shares the cores torch's waiting
    threads and the env's starve each other (PPO on ``AariaReach-v0`` on a loaded 2-core machine:
    390 steps/s with torch's default two threads, 2 680 with one; on a quiet one the same either
    way). ``None`` leaves torch as it is."""
    set_torch_threads(torch_threads)
    venv = _same_step_venv(env_id, n_envs, env_kwargs)
    env: VecEnv = AariaSB3VecEnv(venv)
    if seed is not None:
        env.seed(seed)
    return VecMonitor(env) if monitor else env


def set_torch_threads(torch_threads: int | None) -> None:
    """``torch.set_num_threads(torch_threads)`` (process-wide) after checking it; ``None`` leaves
    torch as it is (see :func:`make_vec_env`)."""
    if torch_threads is None:
        return
    if isinstance(torch_threads, bool) or not isinstance(torch_threads, int) or torch_threads < 1:
        raise ArgumentError(f"torch_threads: must be an integer >= 1 or None, got {torch_threads!r}")
    import torch

    torch.set_num_threads(torch_threads)


def random_policy(action_dim: int, seed: int = 0) -> Callable[[np.ndarray], np.ndarray]:
    """A policy drawing every action uniformly from [-1, 1] (seeded), for baselines."""
    rng = np.random.default_rng(seed)
    return lambda obs: rng.uniform(-1.0, 1.0, (obs.shape[0], action_dim)).astype(np.float32)


def model_policy(model: Any) -> Callable[[np.ndarray], np.ndarray]:
    """The deterministic policy of an SB3 model; observations go through its ``VecNormalize``
    statistics if it was trained under one."""
    venv = model.get_env()

    def act(obs: np.ndarray) -> np.ndarray:
        if isinstance(venv, VecNormalize):
            obs = venv.normalize_obs(obs)
        return np.asarray(model.predict(obs, deterministic=True)[0], dtype=np.float32)

    return act


def episode_returns(
    policy: Callable[[np.ndarray], np.ndarray], env_id: str = "AariaReach-v0", episodes: int = 64, seed: int = 10_000, **env_kwargs: Any
) -> np.ndarray:
    """Undiscounted return of one episode per robot ``seed, seed + 1, …`` under ``policy``
    (observations → actions, batched), run natively in parallel. Two policies evaluated with the
    same ``seed`` meet the same robots, so their returns can be compared robot by robot."""
    venv = _same_step_venv(env_id, episodes, env_kwargs)
    obs, _ = venv.reset(seed=seed)
    totals = np.zeros(episodes)
    done = np.zeros(episodes, dtype=bool)
    while not done.all():
        obs, reward, terminated, truncated, _ = venv.step(policy(obs))
        totals += np.where(done, 0.0, reward)
        done |= terminated | truncated
    return totals
