"""Gymnasium wrappers of the Aaria environments."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from aaria.errors import ArgumentError


class ToolCamera(gymnasium.ObservationWrapper[dict[str, np.ndarray], np.ndarray, np.ndarray]):
    """Adds what a camera at the tool sees to the observation: ``{"state": obs, "camera":
    uint8 (height, width, 3)}``, rendered by the Rust core from a wrist camera 25 cm behind the
    tool along its z axis (the approach direction) and 8 cm along its x axis, looking 50 cm ahead
    of the tool, `fov_deg` wide: the tool is in view whichever way it points.

    >>> env = ToolCamera(gymnasium.make("AariaReach-v0"), width=64, height=64)   # doctest: +SKIP
    """

    def __init__(self, env: gymnasium.Env[np.ndarray, np.ndarray], width: int = 64, height: int = 64, fov_deg: float = 70.0) -> None:
        super().__init__(env)
        if not hasattr(env.unwrapped, "native"):
            raise ArgumentError("ToolCamera wraps an Aaria environment (aaria.AariaEnv)")
        for name, v in (("width", width), ("height", height)):
            if not isinstance(v, (int, np.integer)) or not 1 <= v <= 2048:
                raise ArgumentError(f"{name}: expected an integer in 1..2048, got {v!r}")
        self.width, self.height, self.fov_deg = int(width), int(height), float(fov_deg)
        self.observation_space = spaces.Dict({"state": env.observation_space, "camera": spaces.Box(0, 255, (self.height, self.width, 3), np.uint8)})

    def observation(self, observation: np.ndarray) -> dict[str, np.ndarray]:
        batch: Any = self.env.unwrapped.native  # type: ignore[attr-defined]
        camera = batch.tool_camera(0, self.fov_deg)
        image = batch.render(0, self.width, self.height, camera, False, False)
        return {"state": observation, "camera": image}
