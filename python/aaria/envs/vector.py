"""``AariaVectorEnv``: many environments stepped together in native code."""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from aaria import _core
from aaria._render import RenderSettings
from aaria.envs import docs
from aaria.envs.native import checked_actions, checked_options, checked_seed, control_fps, spaces_of, spec_name
from aaria.envs.options import start_options
from aaria.envs.seeds import SeedStreams, batched_box
from aaria.errors import ArgumentError
from aaria.specs import spec_text


class AariaVectorEnv(VectorEnv[np.ndarray, np.ndarray, np.ndarray]):
    __doc__ = docs.AARIA_VECTOR_ENV

    def __init__(
        self,
        num_envs: int = 1,
        spec: Any = "aaria-reach-v0",
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        observation: Sequence[str] | dict[str, Any] | None = None,
        robot: Any = None,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ArgumentError(f"render_mode: the vector env renders 'rgb_array' (a tuple of frames) or nothing, got {render_mode!r}")
        self._render = RenderSettings(render_mode)
        self.autoreset_mode = AutoresetMode(autoreset_mode)
        self.render_mode = render_mode
        if isinstance(num_envs, bool) or not isinstance(num_envs, numbers.Integral) or not 1 <= int(num_envs) <= 2**16:
            raise ArgumentError(f"num_envs: must be an integer from 1 to 2**16, got {num_envs!r}")
        self.num_envs = int(num_envs)
        self._spec_name = spec_name(spec)
        self._spec = spec_text(spec, observation, robot)
        self._batch = _core.Batch(self._spec, self.num_envs, 0)
        self._reward_terms = tuple(self._batch.reward_term_names)
        self.metadata = {"render_modes": ["rgb_array"], "render_fps": control_fps(self._batch), "autoreset_mode": self.autoreset_mode}
        if max_episode_steps is not None and max_episode_steps != self._batch.episode_steps:
            raise ArgumentError(f"max_episode_steps: the spec's episodes are {self._batch.episode_steps} steps")
        self.single_observation_space, self.single_action_space = spaces_of(self._batch)
        self.layout = self._batch.layout()
        self.observation_space = batched_box(self.single_observation_space, self.num_envs)
        self.action_space = batched_box(self.single_action_space, self.num_envs)
        self._seeds = SeedStreams(self.num_envs)
        self._done = np.zeros(self.num_envs, dtype=bool)
        self._needs_reset = True

    @property
    def native(self) -> _core.Batch:
        """The native batch the sub-envs live in: control rate, episode length, labels, layout."""
        return self._batch

    @property
    def spec_text(self) -> str:
        """The spec this vector env was made from, as JSON text (the `observation` argument applied)."""
        return self._spec

    def render(self) -> tuple[np.ndarray, ...] | None:
        """With ``render_mode="rgb_array"``: one frame per sub-env."""
        if self.render_mode is None:
            return None
        return tuple(self._render.frame(self._batch, i) for i in range(self.num_envs))

    def __repr__(self) -> str:
        mode = self.autoreset_mode.name
        return f"{type(self).__name__}(num_envs={self.num_envs}, spec={self._spec_name!r}, autoreset_mode={mode}, obs={self.single_observation_space.shape}, action={self.single_action_space.shape})"

    def labels(self, i: int) -> dict[str, Any]:
        """Labels of sub-env `i` now, as the single env's ``info``: its robot (JSON text), ``dof``,
        ``target``, and for the identification task ``parameters``, ``parameters_mask``,
        ``prior_low``, ``prior_high``, ``estimate_error``."""
        if not 0 <= int(i) < self.num_envs:
            raise ArgumentError(f"i: expected a sub-env index in [0, {self.num_envs}), got {i}")
        return self._batch.labels(int(i))

    def estimator(self, i: int) -> dict[str, Any] | None:
        """The least-squares estimate of sub-env `i` now, for the excitation task (``None`` for
        other tasks): as :meth:`AariaExciteEnv.estimator`."""
        if not 0 <= int(i) < self.num_envs:
            raise ArgumentError(f"i: expected a sub-env index in [0, {self.num_envs}), got {i}")
        return self._batch.estimator(int(i))

    def __enter__(self) -> AariaVectorEnv:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _reset_one(self, i: int, seed: int | None, options: dict[str, Any] | None = None) -> None:
        self._render.new_episode(i)
        if seed is not None:
            self._seeds.seed(i, seed)
        else:
            seed = self._seeds.draw(i)
        self._batch.reset(i, seed, **start_options(options))
        self._done[i] = False

    def _autoreset(self, envs: np.ndarray) -> None:
        """Resets the sub-envs `envs` that ended, each with the next seed of its stream, in one
        native call."""
        envs = [int(i) for i in envs]
        for i in envs:
            self._render.new_episode(i)
        self._batch.reset_many(envs, [self._seeds.draw(i) for i in envs])
        self._done[envs] = False

    def _reward_infos(self, stepped: np.ndarray, step: dict[str, np.ndarray]) -> dict[str, Any]:
        """Whether each sub-env diverged, the reward terms (task, ctrl) and estimate errors of the
        native `step` as Gymnasium's vector envs report infos: an array per name and a ``_name``
        mask of the sub-envs that stepped."""
        infos: dict[str, Any] = {"diverged": np.asarray(step["diverged"], dtype=bool) & stepped, "_diverged": stepped.copy()}
        errors = step["estimate_error"]
        for name, term in zip(self._reward_terms, (step["reward_task"], step["reward_ctrl"])):
            infos[name] = np.where(stepped, term, 0.0)
            infos[f"_{name}"] = stepped.copy()
        if self._batch.estimates:  # identification and excitation: the normalised estimate error
            infos["estimate_error"] = np.where(stepped, errors, 0.0)
            infos["_estimate_error"] = stepped.copy()
        return infos

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        options = checked_options(options)
        if seed is None or isinstance(seed, numbers.Integral):
            first = checked_seed(seed)
            if first is not None:
                checked_seed(first + self.num_envs - 1, "seed + num_envs - 1")
            super().reset(seed=first)
            seeds: list[int | None] = [None if first is None else first + i for i in range(self.num_envs)]
        elif isinstance(seed, (list, tuple, np.ndarray)):
            seeds = [checked_seed(s, f"seed[{i}]") for i, s in enumerate(seed)]
            if len(seeds) != self.num_envs:
                raise ArgumentError(f"seed: expected {self.num_envs} seeds, got {len(seeds)}")
        else:
            raise ArgumentError(f"seed: expected an integer, a list of {self.num_envs} seeds or None, got {seed!r}")
        mask = options.get("reset_mask")
        if mask is None:
            mask = np.ones(self.num_envs, dtype=bool)
        elif not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_ and mask.shape == (self.num_envs,)):
            raise ArgumentError(f"options['reset_mask']: expected a bool array of shape ({self.num_envs},)")
        elif not mask.any():
            raise ArgumentError("options['reset_mask']: resets nothing (all False)")
        start_options(options)  # bad options fail before any env is reset
        for i in np.flatnonzero(mask):
            self._reset_one(int(i), seeds[i], options)
        self._needs_reset = False
        return self._batch.observations(), {}

    def close_extras(self, **kwargs: Any) -> None:
        """After ``close()`` the envs must be reset before they step again."""
        self._needs_reset = True

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if self._needs_reset:
            raise ArgumentError("step() before reset(): call reset() first (and again after close())")
        a = checked_actions(actions, self.action_space.shape, "actions")
        if self.autoreset_mode == AutoresetMode.DISABLED and self._done.any():
            raise ArgumentError(f"envs {np.flatnonzero(self._done).tolist()} are done: reset them with options={{'reset_mask': ...}}")
        if self.autoreset_mode == AutoresetMode.NEXT_STEP and self._done.any():
            return self._step_next_step(a)
        step = self._batch.step(a)
        obs, reward, terminated, truncated = step["obs"], step["reward"], step["terminated"], step["truncated"]
        done = terminated | truncated
        infos = self._reward_infos(np.ones(self.num_envs, dtype=bool), step)
        if self.autoreset_mode == AutoresetMode.SAME_STEP and done.any():
            final_obs = np.array([None] * self.num_envs, dtype=object)
            for i in np.flatnonzero(done):
                final_obs[i] = obs[i].copy()
            self._autoreset(np.flatnonzero(done))
            final_info = {k: (v & done if v.dtype == bool else np.where(done, v, 0.0)) if not k.startswith("_") else done.copy() for k, v in infos.items()}
            infos.update({"final_obs": final_obs, "_final_obs": done.copy(), "final_info": final_info, "_final_info": done.copy()})
            obs = self._batch.observations()
        else:
            self._done = done
        return obs, reward, terminated, truncated, infos

    def _step_next_step(self, a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        ended = self._done.copy()
        self._autoreset(np.flatnonzero(ended))
        step = self._batch.step(a, (~ended).tolist())
        obs, reward, terminated, truncated = step["obs"], step["reward"], step["terminated"], step["truncated"]
        reward[ended], terminated[ended], truncated[ended] = 0.0, False, False
        self._done = terminated | truncated
        return obs, reward, terminated, truncated, self._reward_infos(~ended, step)
