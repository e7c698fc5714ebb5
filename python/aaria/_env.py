"""Gymnasium environments over the native batch: ``AariaEnv`` (one robot) and
``AariaVectorEnv`` (many, stepped in parallel in Rust)."""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from aaria import _core, _docs, _docs_excite, _docs_sysid
from aaria._json import json_text
from aaria._render import RENDER_MODES, RenderSettings, available_render_modes
from aaria.errors import ArgumentError, ShapeError
from aaria.specs import spec_text

_SEED_BOUND = 2**63


def _spaces(batch: _core.Batch) -> tuple[spaces.Box, spaces.Box]:
    """The observation and action spaces, from the native layout's bounds."""
    low, high = batch.observation_bounds()
    obs = spaces.Box(low, high, dtype=np.float32)
    act = spaces.Box(np.float32(-1.0), np.float32(1.0), (batch.action_dim,), dtype=np.float32)
    return obs, act


def _fps(batch: _core.Batch) -> int:
    """Control steps per second: real-time playback of the frames."""
    return max(1, round(1.0 / float(batch.control_dt)))


def _env_seed(rng: np.random.Generator) -> int:
    return int(rng.integers(0, _SEED_BOUND))


_RESET_OPTIONS = ("robot", "parameters", "q", "qd", "reset_mask")


def _spec_name(spec: Any) -> str:
    """A short name of a spec for ``repr``: the shipped name, a path, or the spec's ``name``."""
    if isinstance(spec, dict):
        return str(spec.get("name", "<dict>"))
    if isinstance(spec, str) and spec.lstrip().startswith("{"):
        return str(json.loads(spec).get("name", "<json>"))
    return str(spec)


def _set_field(robot: dict[str, Any], path: str, value: Any) -> None:
    """Sets the field at `path` (``joints[1].a``, ``payload.mass``: a path in the concrete robot
    JSON, as ``info["robot"]`` shows it) of `robot` to `value`; every part of the path but the
    last must exist."""
    node: Any = robot
    parts = path.replace("[", ".[").split(".")
    for k, part in enumerate(parts):
        last = k == len(parts) - 1
        key: Any = int(part[1:-1]) if part.startswith("[") and part.endswith("]") else part
        if isinstance(key, int):
            if not isinstance(node, list) or not -len(node) <= key < len(node):
                raise ArgumentError(f"options['parameters']: {path!r}: the spec's robot has no {part} there")
        elif not isinstance(node, dict) or not key or (not last and key not in node):
            raise ArgumentError(f"options['parameters']: {path!r}: the spec's robot has no field {part!r} there")
        if last:
            node[key] = value
        else:
            node = node[key]


def _start_options(spec: str, options: dict[str, Any] | None, seed: int | None) -> dict[str, Any]:
    """The keyword arguments of ``Batch.reset`` that `options` asks for: ``robot`` (a robot spec
    as JSON text) from ``options["robot"]``, or the robot `seed` draws from `spec` with the fields
    of ``options["parameters"]`` set (every other value stays as drawn), and the initial state
    ``q``, ``qd`` (a missing one is zeros)."""
    options = options or {}
    if not isinstance(options, dict):
        raise ArgumentError(f"options: expected a dict, got {type(options).__name__}")
    unknown = sorted(set(options) - set(_RESET_OPTIONS))
    if unknown:
        raise ArgumentError(f"options: unknown keys {unknown}, expected some of {list(_RESET_OPTIONS)}")
    out: dict[str, Any] = {}
    if "robot" in options and "parameters" in options:
        raise ArgumentError("options: give 'robot' or 'parameters', not both")
    if "robot" in options:
        robot = options["robot"]
        out["robot"] = robot.to_json() if isinstance(robot, _core.Robot) else json_text(robot)
    if "parameters" in options:
        parameters = options["parameters"]
        if not isinstance(parameters, dict):
            raise ArgumentError("options['parameters']: expected a dict of field path -> value")
        if seed is None:
            raise ArgumentError("options['parameters']: needs the episode's seed (the robot it draws is changed)")
        robot = json.loads(_core.Robot.sample(spec, seed=seed).to_json())
        for path, value in parameters.items():
            _set_field(robot, str(path), value)
        out["robot"] = json.dumps(robot)
    if "q" in options or "qd" in options:
        given = [np.asarray(options[k], dtype=np.float64).ravel() for k in ("q", "qd") if k in options]
        size = given[0].size
        out["q"] = [float(v) for v in np.asarray(options.get("q", np.zeros(size)), dtype=np.float64).ravel()]
        out["qd"] = [float(v) for v in np.asarray(options.get("qd", np.zeros(size)), dtype=np.float64).ravel()]
    return out


class AariaEnv(gymnasium.Env[np.ndarray, np.ndarray]):
    __doc__ = _docs.AARIA_ENV

    metadata: dict[str, Any] = {"render_modes": RENDER_MODES, "render_fps": 100}

    def __init__(
        self,
        spec: Any = "aaria-reach-v0",
        render_mode: str | None = None,
        observation: Sequence[str] | dict[str, Any] | None = None,
        render_width: int = 480,
        render_height: int = 480,
        camera: dict[str, Any] | None = None,
        render_frames: bool = False,
        render_imus: bool = False,
    ) -> None:
        self._render = RenderSettings(render_mode, render_width, render_height, camera, render_frames, render_imus)
        self.render_mode = render_mode
        self._spec_name = _spec_name(spec)
        self._spec = spec_text(spec, observation)
        self._batch = _core.Batch(self._spec, 1, 0)
        self._reward_terms = tuple(self._batch.reward_term_names)
        self.observation_space, self.action_space = _spaces(self._batch)
        self.layout = self._batch.layout()
        # The class lists every mode (so gym.make passes "human" on, and a headless machine gets a
        # clear NoDisplayError); an instance lists the modes that work here.
        self.metadata = {**self.metadata, "render_modes": available_render_modes(), "render_fps": _fps(self._batch)}

    @property
    def native(self) -> _core.Batch:
        """The native batch (of one environment) this env steps: control rate, labels, layout."""
        return self._batch

    @property
    def spec_text(self) -> str:
        """The spec this env was made from, as JSON text (the `observation` argument applied)."""
        return self._spec

    def render(self) -> np.ndarray | None:
        """``rgb_array``: the robot now as a ``(height, width, 3)`` uint8 array; ``human``: shows it."""
        if self.render_mode is None:
            gymnasium.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' to gym.make")
            return None
        frame = self._render.frame(self._batch, 0)
        if self.render_mode == "human":
            self._render.show(frame, self.metadata["render_fps"])
            return None
        return frame

    def close(self) -> None:
        self._render.close()

    def __repr__(self) -> str:
        dof = self._batch.labels(0)["dof"]
        return f"{type(self).__name__}(spec={self._spec_name!r}, dof={dof}, obs={self.observation_space.shape}, action={self.action_space.shape})"

    def _info(self) -> dict[str, Any]:
        return self._batch.labels(0)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Starts an episode: a new robot drawn with `seed` (or the next seed of the env's
        generator), or the exact robot, parameters and initial state `options` give (see the
        class docstring); returns the first observation and the labels."""
        if "reset_mask" in (options or {}):
            raise ArgumentError("options['reset_mask'] is for the vector env")
        super().reset(seed=seed)
        env_seed = seed if seed is not None else _env_seed(self.np_random)
        self._batch.reset(0, env_seed, **_start_options(self._spec, options, env_seed))
        self._render.new_episode(0)
        if self.render_mode == "human":
            self.render()
        return self._batch.observations()[0], self._info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = np.asarray(action, dtype=np.float32)
        if a.shape != self.action_space.shape:
            raise ShapeError(f"action: expected shape {self.action_space.shape}, got {a.shape}")
        self._batch.step(np.ascontiguousarray(a[None, :]))
        reward, terminated, truncated, diverged = self._batch.outcomes()
        info = self._info()
        info["diverged"] = bool(diverged[0])
        for name, term in zip(self._reward_terms, self._batch.reward_terms()):
            info[name] = float(term[0])
        if self.render_mode == "human":
            self.render()
        return self._batch.observations()[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), info


class AariaVectorEnv(VectorEnv[np.ndarray, np.ndarray, np.ndarray]):
    __doc__ = _docs.AARIA_VECTOR_ENV

    def __init__(
        self,
        num_envs: int = 1,
        spec: Any = "aaria-reach-v0",
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        observation: Sequence[str] | dict[str, Any] | None = None,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ArgumentError(f"render_mode: the vector env renders 'rgb_array' (a tuple of frames) or nothing, got {render_mode!r}")
        self._render = RenderSettings(render_mode)
        self.autoreset_mode = AutoresetMode(autoreset_mode)
        self.render_mode = render_mode
        self.num_envs = int(num_envs)
        self._spec_name = _spec_name(spec)
        self._spec = spec_text(spec, observation)
        self._batch = _core.Batch(self._spec, self.num_envs, 0)
        self._reward_terms = tuple(self._batch.reward_term_names)
        self.metadata = {"render_modes": ["rgb_array"], "render_fps": _fps(self._batch), "autoreset_mode": self.autoreset_mode}
        if max_episode_steps is not None and max_episode_steps != self._batch.episode_steps:
            raise ArgumentError(f"max_episode_steps: the spec's episodes are {self._batch.episode_steps} steps")
        self.single_observation_space, self.single_action_space = _spaces(self._batch)
        self.layout = self._batch.layout()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._rngs = [seeding.np_random(None)[0] for _ in range(self.num_envs)]
        self._done = np.zeros(self.num_envs, dtype=bool)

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
            self._rngs[i] = seeding.np_random(seed)[0]
        else:
            seed = _env_seed(self._rngs[i])
        self._batch.reset(i, seed, **_start_options(self._spec, options, seed))
        self._done[i] = False

    def _reward_infos(self, stepped: np.ndarray) -> dict[str, Any]:
        """The reward terms of the last step as Gymnasium's vector envs report infos: an array
        per name and a ``_name`` mask of the sub-envs that stepped."""
        infos: dict[str, Any] = {}
        for name, term in zip(self._reward_terms, self._batch.reward_terms()):
            infos[name] = np.where(stepped, term, 0.0)
            infos[f"_{name}"] = stepped.copy()
        if "reward_estimate" in infos:  # identification and excitation: the normalised estimate error
            infos["estimate_error"] = np.where(stepped, self._batch.estimate_errors(), 0.0)
            infos["_estimate_error"] = stepped.copy()
        return infos

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is None or isinstance(seed, int):
            super().reset(seed=seed)
            seeds: list[int | None] = [None if seed is None else seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ArgumentError(f"seed: expected {self.num_envs} seeds, got {len(seeds)}")
        mask = (options or {}).get("reset_mask")
        if mask is None:
            mask = np.ones(self.num_envs, dtype=bool)
        elif not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_ and mask.shape == (self.num_envs,)):
            raise ArgumentError(f"options['reset_mask']: expected a bool array of shape ({self.num_envs},)")
        elif not mask.any():
            raise ArgumentError("options['reset_mask']: resets nothing (all False)")
        _start_options(self._spec, options, 0)  # bad options fail before any env is reset
        for i in np.flatnonzero(mask):
            self._reset_one(int(i), seeds[i], options)
        return self._batch.observations(), {}

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        a = np.ascontiguousarray(actions, dtype=np.float32)
        if a.shape != self.action_space.shape:
            raise ShapeError(f"actions: expected shape {self.action_space.shape}, got {a.shape}")
        if self.autoreset_mode == AutoresetMode.DISABLED and self._done.any():
            raise ArgumentError(f"envs {np.flatnonzero(self._done).tolist()} are done: reset them with options={{'reset_mask': ...}}")
        if self.autoreset_mode == AutoresetMode.NEXT_STEP and self._done.any():
            return self._step_next_step(a)
        self._batch.step(a)
        obs = self._batch.observations()
        reward, terminated, truncated, _ = self._batch.outcomes()
        done = terminated | truncated
        infos = self._reward_infos(np.ones(self.num_envs, dtype=bool))
        if self.autoreset_mode == AutoresetMode.SAME_STEP and done.any():
            final_obs = np.array([None] * self.num_envs, dtype=object)
            for i in np.flatnonzero(done):
                final_obs[i] = obs[i].copy()
                self._reset_one(int(i), None)
            final_info = {k: np.where(done, v, 0.0) if not k.startswith("_") else done.copy() for k, v in infos.items()}
            infos.update({"final_obs": final_obs, "_final_obs": done.copy(), "final_info": final_info, "_final_info": done.copy()})
            obs = self._batch.observations()
        else:
            self._done = done
        return obs, reward, terminated, truncated, infos

    def _step_next_step(self, a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        ended = self._done.copy()
        for i in np.flatnonzero(ended):
            self._reset_one(int(i), None)
        self._batch.step(a, (~ended).tolist())
        obs = self._batch.observations()
        reward, terminated, truncated, _ = self._batch.outcomes()
        reward[ended], terminated[ended], truncated[ended] = 0.0, False, False
        self._done = terminated | truncated
        return obs, reward, terminated, truncated, self._reward_infos(~ended)


class AariaSysidEnv(AariaEnv):
    __doc__ = _docs_sysid.AARIA_V0

    def __init__(self, spec: Any = "aaria-v0", **kwargs: Any) -> None:
        super().__init__(spec, **kwargs)


class AariaSysidV1Env(AariaEnv):
    __doc__ = _docs_sysid.AARIA_V1

    def __init__(self, spec: Any = "aaria-v1", **kwargs: Any) -> None:
        super().__init__(spec, **kwargs)


class AariaExciteEnv(AariaEnv):
    __doc__ = _docs_excite.AARIA_EXCITE_V0

    def __init__(self, spec: Any = "aaria-excite-v0", **kwargs: Any) -> None:
        super().__init__(spec, **kwargs)

    def estimator(self) -> dict[str, Any]:
        """The environment's least-squares estimate now: ``estimate``, ``truth``, ``prior_mean``
        (``(n,)``: 10 inertial parameters per body, then one damping per joint), ``information``
        and ``validation_gram`` (``(n, n)``), ``n_bodies``, ``dof``, ``samples``, ``error``."""
        found = self._batch.estimator(0)
        if found is None:
            raise ArgumentError("estimator(): the spec's task is not 'excite'")
        return found


class AariaReachEnv(AariaEnv):
    __doc__ = _docs.AARIA_REACH_V0

    def __init__(self, spec: Any = "aaria-reach-v0", **kwargs: Any) -> None:
        super().__init__(spec, **kwargs)
