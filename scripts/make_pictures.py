"""Makes the README's pictures: a gallery of random Aaria-v0 robots at one scale and one episode's
joint and IMU signals. Run: python scripts/make_pictures.py (writes docs/img/gallery.png,
docs/img/episode.png); tests/docs/test_pictures.py checks that the pictures in docs/img are current."""

from __future__ import annotations

from pathlib import Path

from aaria import pictures

IMG = Path(__file__).resolve().parents[1] / "docs" / "img"


def make(folder: Path = IMG) -> list[Path]:
    """Draws every picture this script owns into `folder`; returns their paths."""
    return [
        pictures.gallery("aaria-v0", seeds=[0, 1, 2, 3, 4, 5], out=folder / "gallery.png"),
        pictures.plot_episode("aaria-v0", seed=0, out=folder / "episode.png", imus=1),
    ]


if __name__ == "__main__":
    for path in make():
        print(path)
