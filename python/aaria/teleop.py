"""Driving a robot by hand, and replaying what was done.

A :class:`Teleop` session turns input rates in [-1, 1] per joint (keyboard keys or gamepad
axes and buttons) into the position targets of the motion-controlled joints of an environment:
each target moves at up to ``rate`` (action units per second) and stays within [-1, 1] (the
joint's target range, so within its limits). Every input is recorded; :func:`replay` runs a
recording again and reproduces the observations bit for bit, and can save the run as an
episode file (observations, actions, rewards, the robot).

The interactive loop (:func:`run_interactive`, ``aaria teleop SPEC``) reads the keyboard and the
first gamepad with pygame, as the thesis did: gamepad axes drive the first joints (with a dead
zone), buttons the last ones.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import aaria
from aaria.errors import ArgumentError

FORMAT = 1
# Keyboard: one key pair per joint (increase, decrease).
KEYS = ["q", "a", "w", "s", "e", "d", "r", "f", "t", "g", "y", "h"]
DEAD_ZONE = 0.15


@dataclass
class Teleop:
    """An environment driven by input rates; `spec` should have motion-controlled joints with
    absolute targets (as ``aaria-reach-v0``)."""

    spec: Any = "aaria-reach-v0"
    seed: int = 0
    rate: float = 1.0
    render_mode: str | None = None
    inputs: list[list[float]] = field(default_factory=list)

    def __post_init__(self) -> None:
        if isinstance(self.rate, bool) or not isinstance(self.rate, (int, float, np.integer, np.floating)) or not (math.isfinite(self.rate) and self.rate > 0):
            raise ArgumentError(f"rate: must be finite and > 0, got {self.rate!r}")
        self.env = aaria.AariaEnv(self.spec, render_mode=self.render_mode, step_labels=True)
        self.dt = float(self.env.native.control_dt)
        self.observation, self.info = self.env.reset(seed=self.seed)
        self.target = np.zeros(self.env.action_space.shape, np.float32)
        self.dof = int(self.info["dof"])

    def step(self, rates: Any) -> tuple[np.ndarray, float, bool]:
        """Moves the targets by `rates` (one per joint, clipped to [-1, 1]) over one control step
        and steps the environment; returns ``(observation, reward, episode_over)``."""
        try:
            r = np.asarray(rates, np.float64).reshape(-1)
        except (TypeError, ValueError):
            raise ArgumentError(f"rates: expected {self.target.shape[0]} numbers, got {rates!r}") from None
        if r.shape[0] != self.target.shape[0] or not np.isfinite(r).all():
            raise ArgumentError(f"rates: expected {self.target.shape[0]} finite values, got {r.tolist()}")
        r = np.clip(r, -1.0, 1.0)
        self.inputs.append(r.tolist())
        self.target = np.clip(self.target + (self.rate * self.dt * r).astype(np.float32), -1.0, 1.0)
        self.observation, reward, terminated, truncated, self.info = self.env.step(self.target)
        return self.observation, reward, terminated or truncated

    def save(self, path: str | Path) -> Path:
        """Writes the recording: a JSON header line, then one line of input rates per step."""
        path = Path(path)
        header = {"format": FORMAT, "aaria": aaria.__version__, "spec": json.loads(self.env.spec_text), "seed": self.seed, "rate": self.rate}
        path.write_text("\n".join([json.dumps(header), *(json.dumps(r) for r in self.inputs)]) + "\n")
        return path


def replay(path: str | Path, episode_out: str | Path | None = None, overwrite: bool = False) -> dict[str, np.ndarray]:
    """Runs a recording again: returns ``observations`` (steps + 1, obs), ``actions`` and
    ``rewards``; with `episode_out`, also writes the run as a one-episode dataset directory
    (``aaria.datasets.load(episode_out)``: channels are the observation parts, then the actions
    and the reward, one sample per step after the reset). `episode_out` must be new or empty,
    or (with `overwrite`) an Aaria dataset, which is then replaced whole."""
    if episode_out is not None:
        _check_episode_out(Path(episode_out), overwrite)
    header, inputs = read_recording(path)
    session = Teleop(header["spec"], seed=header["seed"], rate=header["rate"])
    observations, actions, rewards = [session.observation], [], []
    for number, rates in inputs:
        try:
            obs, reward, _ = session.step(rates)
        except ArgumentError as exc:
            raise ArgumentError(f"{path}, line {number}: {exc}") from None
        observations.append(obs)
        actions.append(session.target.copy())
        rewards.append(reward)
    run = {
        "observations": np.array(observations, np.float32),
        "actions": np.array(actions, np.float32).reshape(len(actions), -1),
        "rewards": np.array(rewards, np.float64),
    }
    if episode_out is not None:
        _write_episode(Path(episode_out), session, header, run)
    return run


def read_recording(path: str | Path) -> tuple[dict[str, Any], list[tuple[int, Any]]]:
    """A recording's header (``format``, ``spec``, ``seed``, ``rate``) and its input lines as
    ``(line number, rates)``; a file that is not one (unreadable, not UTF-8 JSON lines, a header
    without those fields) is an :class:`aaria.ArgumentError` naming the file and the line."""
    try:
        lines = Path(path).read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise ArgumentError(f"{path}: cannot read the recording ({exc})") from None
    if not lines:
        raise ArgumentError(f"{path}: empty recording")
    parsed = []
    for number, line in enumerate(lines, start=1):
        try:
            parsed.append((number, json.loads(line)))
        except ValueError as exc:
            raise ArgumentError(f"{path}, line {number}: not JSON ({exc})") from None
    header = parsed[0][1]
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        found = header.get("format") if isinstance(header, dict) else type(header).__name__
        raise ArgumentError(f"{path}: not an aaria teleop recording (format {found!r})")
    missing = [key for key in ("spec", "seed", "rate") if key not in header]
    if missing:
        raise ArgumentError(f"{path}: the recording's header lacks {', '.join(missing)}")
    return header, parsed[1:]


def _check_episode_out(out: Path, overwrite: bool) -> None:
    """Refuses to write the episode over anything but a new or empty directory, or an Aaria
    dataset when `overwrite`."""
    from aaria.datasets.format import check_writable_here

    check_writable_here(out)
    if out.exists() and any(out.iterdir()) and not overwrite:
        raise ArgumentError(f"{out}: holds a dataset already; pass overwrite=True (--overwrite) to replace it")


def _write_episode(out: Path, session: Teleop, header: dict[str, Any], run: dict[str, np.ndarray]) -> None:
    """The replayed run as a dataset directory of one episode (see aaria.datasets), replacing
    whatever dataset was there (no file of it is left behind)."""
    from aaria.datasets.format import atomic_write, clear_dataset, locked

    obs, actions, rewards = run["observations"][1:], run["actions"], run["rewards"]
    names = [f"{part}{k}" for part, (start, end) in session.env.layout.items() for k in range(end - start)]
    names += [f"action{k}" for k in range(actions.shape[1])] + ["reward"]
    data = np.concatenate([obs, actions, rewards[:, None].astype(np.float32)], axis=1)[None].astype(np.float32)
    labels = {"seed": np.array([header["seed"]], np.int64), "dof": np.array([session.dof], np.int64)}
    manifest = {
        "format": 1,
        "spec": header["spec"],
        "seed": header["seed"],
        "episodes": 1,
        "shard_episodes": 1,
        "samples": int(data.shape[1]),
        "rate_hz": 1.0 / session.dt,
        "copies": ["teleop"],
        "channels": [{"name": n, "unit": ""} for n in names],
        "labels": [{"name": k, "shape": [], "dtype": "int64", "unit": "", "offset": i} for i, k in enumerate(labels)],
        "has_noise": False,
        "status": "complete",
        "source": "aaria replay",
        "versions": {"aaria": aaria.__version__},
    }
    with locked(out):
        clear_dataset(out)
        atomic_write(out / "data.npy", lambda f: np.save(f, data))
        atomic_write(out / "labels.npz", lambda f: np.savez(f, **labels))
        atomic_write(out / "robots.jsonl", lambda f: f.write(session.info["robot"] + "\n"), mode="w")
        atomic_write(out / "manifest.json", lambda f: f.write(json.dumps(manifest, indent=1)), mode="w")


def keyboard_rates(pressed: Any, joints: int) -> np.ndarray:
    """Rates from the keyboard: key pair ``KEYS[2k], KEYS[2k+1]`` moves joint ``k`` up/down;
    `pressed` maps a key name to whether it is down."""
    rates = np.zeros(joints)
    for k in range(min(joints, len(KEYS) // 2)):
        rates[k] = float(bool(pressed(KEYS[2 * k]))) - float(bool(pressed(KEYS[2 * k + 1])))
    return rates


def gamepad_rates(axes: list[float], buttons: list[bool], joints: int) -> np.ndarray:
    """Rates from a gamepad: axes (dead zone removed, rescaled) drive the first joints; button
    pairs (+, −) drive the joints after them, as the thesis mapped its joystick."""
    rates = np.zeros(joints)
    k = 0
    for a in axes[:joints]:
        rates[k] = 0.0 if abs(a) < DEAD_ZONE else np.sign(a) * (abs(a) - DEAD_ZONE) / (1 - DEAD_ZONE)
        k += 1
    for i in range(0, len(buttons) - 1, 2):
        if k >= joints:
            break
        rates[k] = float(buttons[i]) - float(buttons[i + 1])
        k += 1
    return rates


def run_interactive(spec: Any, seed: int, record: str | Path, rate: float = 1.0) -> Path:
    """Drives the robot of `seed` with the keyboard (and the first gamepad, if any) in a pygame
    window until the episode ends or the window closes; records the inputs to `record`."""
    import pygame

    session = Teleop(spec, seed=seed, rate=rate, render_mode="human")
    pygame.joystick.init()
    pad = pygame.joystick.Joystick(0) if pygame.joystick.get_count() else None
    joints = session.target.shape[0]
    while True:
        if any(e.type == pygame.QUIT for e in pygame.event.get()):
            break
        keys = pygame.key.get_pressed()
        rates = keyboard_rates(lambda name, keys=keys: keys[pygame.key.key_code(name)], joints)
        if pad is not None:
            axes = [pad.get_axis(i) for i in range(pad.get_numaxes())]
            buttons = [bool(pad.get_button(i)) for i in range(pad.get_numbuttons())]
            rates = np.clip(rates + gamepad_rates(axes, buttons, joints), -1, 1)
        if session.step(rates)[2]:
            break
    session.env.close()
    return session.save(record)
