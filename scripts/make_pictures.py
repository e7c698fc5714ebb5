"""Makes the README's pictures: a gallery of random Aaria-v0 robots and one episode's joint and
IMU signals. Run: python scripts/make_pictures.py (writes docs/img/gallery.png, docs/img/episode.png)."""

from __future__ import annotations

from pathlib import Path

from aaria import pictures

IMG = Path(__file__).resolve().parents[1] / "docs" / "img"

if __name__ == "__main__":
    print(pictures.gallery("aaria-v0", seeds=[0, 1, 2, 3, 4, 5], out=IMG / "gallery.png"))
    print(pictures.plot_episode("aaria-v0", seed=0, out=IMG / "episode.png", imus=1))
