"""Rendering of the environments: frames drawn by the Rust core (``rgb_array``) and a pygame
window (``human``)."""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from aaria import _core
from aaria._json import dumps
from aaria.errors import ArgumentError, NoDisplayError, SpecError

RENDER_MODES = ["rgb_array", "human"]


@dataclass
class RenderSettings:
    """How an environment draws itself. `camera` is a dict with ``eye``, ``target``, ``up``
    (world frame, m) and ``fov_deg``; by default the camera frames the episode's robot."""

    mode: str | None = None
    width: int = 480
    height: int = 480
    camera: dict[str, Any] | None = None
    frames: bool = False
    imus: bool = False
    _window: Any = field(default=None, repr=False)
    _cameras: dict[int, str] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        if self.mode is not None and (not isinstance(self.mode, str) or self.mode not in RENDER_MODES):
            raise ArgumentError(f"render_mode: expected one of {RENDER_MODES} or None, got {self.mode!r}")
        for name in ("width", "height"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 1 <= value <= 8192:
                raise ArgumentError(f"render_{name}: expected an integer in 1..8192, got {value!r}")
        for name in ("frames", "imus"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ArgumentError(f"render_{name}: expected True or False, got {getattr(self, name)!r}")
        if self.camera is not None and not isinstance(self.camera, dict):
            raise ArgumentError(f"camera: expected a dict with eye, target, up, fov_deg, got {type(self.camera).__name__}")
        if self.mode == "human":
            require_display()

    def __getstate__(self) -> dict[str, Any]:
        """Pickled without the window: a copy opens its own when it first shows a frame."""
        return {**self.__dict__, "_window": None}

    def frame(self, batch: _core.Batch, i: int) -> np.ndarray:
        """Environment `i` of `batch` as a ``(height, width, 3)`` uint8 picture. Without a camera
        the view frames the robot as it is at the first picture of the episode, and stays."""
        if self.camera is not None:
            try:
                camera = dumps(self.camera)
            except SpecError as exc:
                raise ArgumentError(f"camera: {exc}") from None
        else:
            if i not in self._cameras:
                self._cameras[i] = batch.default_camera(i)
            camera = self._cameras[i]
        return batch.render(i, int(self.width), int(self.height), camera, self.frames, self.imus)

    def new_episode(self, i: int) -> None:
        """Forgets the framing of environment `i` (its robot changed)."""
        self._cameras.pop(i, None)

    def show(self, frame: np.ndarray, fps: float) -> None:
        """Shows `frame` in the pygame window (made on first use), at most `fps` times a second."""
        import pygame

        if self._window is None:
            pygame.init()
            pygame.display.set_caption("Aaria")
            self._window = (pygame.display.set_mode((frame.shape[1], frame.shape[0])), pygame.time.Clock())
        screen, clock = self._window
        pygame.event.pump()
        screen.blit(pygame.surfarray.make_surface(np.ascontiguousarray(frame.transpose(1, 0, 2))), (0, 0))
        pygame.display.flip()
        clock.tick(fps)

    def close(self) -> None:
        if self._window is not None:
            import pygame

            pygame.display.quit()
            self._window = None


def available_render_modes() -> list[str]:
    """The render modes that work here: ``human`` only where a window can open."""
    try:
        require_display()
    except NoDisplayError:
        return ["rgb_array"]
    return list(RENDER_MODES)


def require_display() -> None:
    """Raises :class:`NoDisplayError` when a window cannot be opened here."""
    try:
        import pygame  # noqa: F401
    except ImportError as exc:
        raise NoDisplayError('render_mode="human" needs pygame (pip install "aaria[render]"); render_mode="rgb_array" needs nothing') from exc
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        if os.environ.get("SDL_VIDEODRIVER") not in ("dummy", "offscreen"):
            raise NoDisplayError('render_mode="human" needs a display and there is none (no DISPLAY); use render_mode="rgb_array" for frames as arrays')
