"""``AariaEnv``: one environment over a native batch of one."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium
import numpy as np

from aaria import _core
from aaria._render import RENDER_MODES, RenderSettings, available_render_modes
from aaria.envs import docs
from aaria.envs.native import checked_actions, checked_flag, checked_options, checked_seed, control_fps, draw_seed, spaces_of, spec_name
from aaria.envs.options import start_options
from aaria.errors import ArgumentError
from aaria.specs import spec_text


class AariaEnv(gymnasium.Env[np.ndarray, np.ndarray]):
    __doc__ = docs.AARIA_ENV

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
        step_labels: bool = False,
        robot: Any = None,
    ) -> None:
        self._render = RenderSettings(render_mode, render_width, render_height, camera, render_frames, render_imus)
        self.render_mode = render_mode
        self._spec_name = spec_name(spec)
        self._spec = spec_text(spec, observation, robot)
        self._batch = _core.Batch(self._spec, 1, 0)
        self._task_term, self._ctrl_term = self._batch.reward_term_names
        #: Whether `step`'s info holds the episode's labels too (they are in `reset`'s always).
        self.step_labels = checked_flag(step_labels, "step_labels")
        self._estimates = bool(self._batch.estimates)
        self.observation_space, self.action_space = spaces_of(self._batch)
        self._action_shape = self.action_space.shape
        self.layout = self._batch.layout()
        self._needs_reset = True
        self._robot_json = ""  # the episode's robot (JSON text), from the reset's labels
        # The class lists every mode (so gym.make passes "human" on, and a headless machine gets a
        # clear NoDisplayError); an instance lists the modes that work here.
        self.metadata = {**self.metadata, "render_modes": available_render_modes(), "render_fps": control_fps(self._batch)}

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
        self._needs_reset = True

    def __repr__(self) -> str:
        dof = self._batch.labels(0, False)["dof"]
        return f"{type(self).__name__}(spec={self._spec_name!r}, dof={dof}, obs={self.observation_space.shape}, action={self.action_space.shape})"

    def _info(self) -> dict[str, Any]:
        """The episode's labels; its robot (drawn again natively, ~30 µs) kept for the steps'."""
        labels = self._batch.labels(0)
        self._robot_json = labels["robot"]
        return labels

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Starts an episode: a new robot drawn with `seed` (or the next seed of the env's
        generator), or the exact robot, parameters and initial state `options` give (see the
        class docstring); returns the first observation and the labels."""
        seed, options = checked_seed(seed), checked_options(options)
        if "reset_mask" in options:
            raise ArgumentError("options['reset_mask'] is for the vector env")
        super().reset(seed=seed)
        env_seed = seed if seed is not None else draw_seed(self.np_random)
        self._batch.reset(0, env_seed, **start_options(options))
        self._render.new_episode(0)
        self._needs_reset = False
        if self.render_mode == "human":
            self.render()
        return self._batch.observations()[0], self._info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._needs_reset:
            raise ArgumentError("step() before reset(): call reset() first (and again after close())")
        a = checked_actions(action, self._action_shape, "action")
        step = self._batch.step_one(a, self.step_labels)
        if step.labels is not None:
            info = step.labels
            info["robot"] = self._robot_json
        else:
            info = {"estimate_error": step.estimate_error} if self._estimates else {}
        info["diverged"] = step.diverged
        info[self._task_term], info[self._ctrl_term] = step.reward_task, step.reward_ctrl
        if self.render_mode == "human":
            self.render()
        return step.obs, step.reward, step.terminated, step.truncated, info
