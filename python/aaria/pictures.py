"""Pictures of robots and their signals: a gallery of random robots, one episode's joint and
IMU signals (matplotlib, imported only here), and single frames."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from aaria import _core
from aaria._optional import require
from aaria.specs import spec_text


def robot_frame(spec: Any, seed: int, width: int = 480, height: int = 480, frames: bool = False, imus: bool = False) -> np.ndarray:
    """The robot of `seed` drawn from `spec`, at rest at its first state: ``(height, width, 3)`` uint8."""
    batch = _core.Batch(spec_text(spec), 1, 0)
    batch.reset(0, seed)
    return batch.render(0, width, height, batch.default_camera(0), frames, imus)


def gallery(spec: Any, seeds: list[int], out: str | Path, columns: int = 3, size: int = 320) -> Path:
    """A grid of the robots of `seeds`, each with its seed and joint count, saved as a PNG."""
    plt = _pyplot()

    rows = -(-len(seeds) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(3 * columns, 3 * rows), squeeze=False)
    for ax, seed in zip(axes.flat, seeds):
        batch = _core.Batch(spec_text(spec), 1, 0)
        batch.reset(0, seed)
        ax.imshow(batch.render(0, size, size, batch.default_camera(0), False, True))
        ax.set_title(f"seed {seed}: {batch.labels(0)['dof']} joints", fontsize=9)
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
    imu_slots = sorted({n.split(".")[1] for n in names if ".imu" in n}, key=lambda s: int(s[3:]))[:imus]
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
            ax.set_ylabel(f"{slot} {part}\n[{units[f'{copy}.{slot}.{part}_x']}]", fontsize=8)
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
