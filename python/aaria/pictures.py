"""Pictures of robots and their signals: a gallery of random robots, one episode's joint and
IMU signals (matplotlib, imported only here), and single frames."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from aaria import _core
from aaria._optional import require
from aaria.specs import spec_text


def _at_rest(spec: Any, seed: int) -> Any:
    """A one-env batch holding the robot of `seed` drawn from `spec`, at its first state."""
    batch = _core.Batch(spec_text(spec), 1, 0)
    batch.reset(0, seed)
    return batch


def _joint_types(batch: Any) -> str:
    """The batch's robot's joint types, base first: ``"R R P"`` (F for fixed)."""
    return " ".join(j["type"][0].upper() for j in json.loads(batch.labels(0)["robot"])["joints"])


def robot_frame(spec: Any, seed: int, width: int = 480, height: int = 480, frames: bool = False, imus: bool = False) -> np.ndarray:
    """The robot of `seed` drawn from `spec`, at rest at its first state: ``(height, width, 3)`` uint8."""
    batch = _at_rest(spec, seed)
    return batch.render(0, width, height, batch.default_camera(0), frames, imus)


def _camera(spec: Any, seed: int) -> dict[str, Any]:
    """The camera framing the robot of `seed` at rest (eye, target, up in m, world frame; fov_deg)."""
    return json.loads(_at_rest(spec, seed).default_camera(0))


def common_camera(spec: Any, seeds: list[int]) -> dict[str, Any]:
    """One camera for every robot of `seeds`: the framing of the largest (the farthest eye), so
    all are drawn at one scale."""
    cameras = [_camera(spec, s) for s in seeds]
    return max(cameras, key=lambda c: float(np.linalg.norm(np.subtract(c["eye"], c["target"]))))


def robot_view(spec: Any, seed: int, out: str | Path, camera: dict[str, Any] | None = None, frames: bool = False, imus: bool = False, size: int = 480) -> Path:
    """The robot of `seed` drawn from `spec` at rest, saved as a PNG with its seed, joint types,
    payload and a scale bar (true at the camera's target). `camera` defaults to the robot's own
    framing (:func:`common_camera` draws several at one scale)."""
    plt = _pyplot()
    batch = _at_rest(spec, seed)
    camera = camera or json.loads(batch.default_camera(0))
    image = batch.render(0, size, size, json.dumps(camera), frames, imus)
    robot = json.loads(batch.labels(0)["robot"])
    kinds = _joint_types(batch)
    payload = robot.get("payload", {}).get("mass", 0.0)
    fig, ax = plt.subplots(figsize=(size / 100, size / 100))
    fig.subplots_adjust(0, 0, 1, 1)
    ax.imshow(image)
    ax.axis("off")
    ax.text(8, 8, f"seed {seed}: {len(robot['joints'])} joints {kinds}\npayload {payload:.1f} kg", va="top", fontsize=9)
    _scale_bar(ax, camera, size)
    return _save(fig, out)


def _scale_bar(ax: Any, camera: dict[str, Any], size: int) -> None:
    """A bar of a round length at the bottom left: its pixels per metre are the camera's at its
    target's distance."""
    distance = float(np.linalg.norm(np.subtract(camera["eye"], camera["target"])))
    per_metre = 0.5 * size / np.tan(np.radians(camera["fov_deg"]) / 2) / distance
    metres = max((m for m in (0.05, 0.1, 0.2, 0.5, 1.0, 2.0) if m * per_metre <= 0.3 * size), default=0.05)
    x0, y0 = 12, size - 16
    ax.plot([x0, x0 + metres * per_metre], [y0, y0], color="black", lw=3, solid_capstyle="butt")
    ax.text(x0, y0 - 6, f"{metres:g} m", fontsize=8, va="bottom")


def gallery(spec: Any, seeds: list[int], out: str | Path, columns: int = 3, size: int = 320) -> Path:
    """A grid of the robots of `seeds` at one scale (:func:`common_camera`), each with its seed,
    joint types and a scale bar, saved as a PNG."""
    plt = _pyplot()

    camera = common_camera(spec, seeds)
    rows = -(-len(seeds) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(3 * columns, 3 * rows), squeeze=False)
    for ax, seed in zip(axes.flat, seeds):
        batch = _at_rest(spec, seed)
        ax.imshow(batch.render(0, size, size, json.dumps(camera), False, True))
        kinds = _joint_types(batch)
        ax.set_title(f"seed {seed}: {len(kinds.split())} joints {kinds}", fontsize=9)
        _scale_bar(ax, camera, size)
    for ax in axes.flat:
        ax.axis("off")
    fig.tight_layout()
    return _save(fig, out)


def plot_episode(spec: Any, seed: int, out: str | Path, imus: int = 2) -> Path:
    """Joint torques, angles and velocities, and the first `imus` IMUs' gyro and accelerometer
    signals of one dataset episode (the spec's first excitation copy), saved as a PNG."""
    plt = _pyplot()

    gen = _core.DatasetGenerator(spec_text(spec))
    clean, ints, _, _ = gen.generate(seed, 0, 1)
    data = gen.measure(clean, ints)[0] if gen.has_noise else clean[0]
    names = [n for n, _ in gen.channels]
    units = dict(gen.channels)
    copy = gen.copies[0]
    dof = int(ints[0, [lab[4] for lab in gen.labels if lab[0] == "dof"][0]])
    t = np.arange(gen.samples) / gen.rate_hz
    panels = [("tau", "effort"), ("q", "position"), ("qd", "velocity")]
    all_slots = sorted({n.split(".")[1] for n in names if ".imu" in n}, key=lambda s: int(s[3:]))
    joint_rows = sum(1 for n in names if n.startswith(f"{copy}.q") and n[len(copy) + 2 :].isdigit())
    per_link = max(len(all_slots) // max(joint_rows, 1), 1)  # slot = body · per_link + index on it
    imu_slots = all_slots[:imus]
    fig, axes = plt.subplots(len(panels) + 2 * len(imu_slots), 1, figsize=(8, 2.0 * (len(panels) + 2 * len(imu_slots))), sharex=True)
    for ax, (quantity, label) in zip(axes, panels):
        for k in range(dof):
            ax.plot(t, data[:, names.index(f"{copy}.{quantity}{k}")], lw=0.9, label=f"joint {k + 1}")
        ax.set_ylabel(f"{label}\n[{units[f'{copy}.{quantity}0']}]", fontsize=8)
    axes[0].legend(fontsize=7, ncol=min(dof, 6), loc="upper left")
    for j, slot in enumerate(imu_slots):
        for part, ax in zip(("gyro", "accel"), axes[len(panels) + 2 * j :]):
            for axis in "xyz":
                ax.plot(t, data[:, names.index(f"{copy}.{slot}.{part}_{axis}")], lw=0.7, label=axis)
            link = int(slot[3:]) // per_link + 1
            ax.set_ylabel(f"{slot} on link {link}\n{part} [{units[f'{copy}.{slot}.{part}_x']}]", fontsize=8)
            ax.legend(fontsize=7, ncol=3, loc="upper left")
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"{Path(str(spec)).stem if not isinstance(spec, dict) else spec.get('name', 'spec')}, seed {seed}, copy {copy!r}", fontsize=10)
    fig.tight_layout()
    return _save(fig, out)


def _pyplot() -> Any:
    """matplotlib's pyplot on the Agg backend (no display needed)."""
    matplotlib = require("matplotlib", "plotting (aaria plot, aaria.pictures)")
    matplotlib.use("Agg")
    return require("matplotlib.pyplot", "plotting (aaria plot, aaria.pictures)")


def _save(fig: Any, out: str | Path) -> Path:
    plt = _pyplot()

    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
