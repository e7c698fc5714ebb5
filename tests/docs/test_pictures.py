"""The pictures in docs/img that scripts/make_pictures.py draws are current: a fresh drawing
differs from the committed one in almost no pixel (fonts and anti-aliasing may move a few)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
#: A pixel differs when a channel moves by more than this (of 255); a picture is stale when more
#: than `STALE` of its pixels differ.
PIXEL, STALE = 48, 0.005


def test_docs_pictures_are_what_the_script_draws(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    iio = pytest.importorskip("imageio.v3")
    spec = importlib.util.spec_from_file_location("make_pictures", ROOT / "scripts" / "make_pictures.py")
    assert spec is not None and spec.loader is not None
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    for fresh in script.make(tmp_path):
        committed = ROOT / "docs" / "img" / fresh.name
        new, old = iio.imread(fresh)[..., :3].astype(int), iio.imread(committed)[..., :3].astype(int)
        assert new.shape == old.shape, f"{committed.name}: {old.shape} committed, {new.shape} drawn: run python scripts/make_pictures.py"
        differ = float((np.abs(new - old).max(axis=-1) > PIXEL).mean())
        assert differ < STALE, f"{committed.name}: {differ:.1%} of the pixels differ from a fresh drawing: run python scripts/make_pictures.py"
