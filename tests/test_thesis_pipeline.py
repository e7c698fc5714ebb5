"""A short version of the thesis experiment (issue 5): the dataset → CNN pipeline learns (error
well below predicting the mean) and least squares on the regressor is nearly exact."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import aaria

pytest.importorskip("torch")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples" / "thesis_swing"))
import experiment as ex  # noqa: E402


@pytest.fixture(scope="module")
def swing(tmp_path_factory: pytest.TempPathFactory) -> aaria.datasets.Dataset:
    spec = aaria.load_spec("thesis-swing")
    spec["simulation"]["duration"] = 7.0  # past the step's switch-off at 6 s
    out = tmp_path_factory.mktemp("swing") / "d"
    return aaria.datasets.load(aaria.datasets.generate(spec, 700, out, seed=1, progress=False))


def test_cnn_learns_length_and_mass(swing: aaria.datasets.Dataset) -> None:
    x, y = ex.inputs(swing), ex.targets(swing)
    train, test = slice(0, 600), slice(600, 700)
    trained = ex.train_cnn(x[train], y[train], epochs=12, seed=0)
    err = ex.relative_errors(trained.predict(x[test]), y[test]).mean(axis=0)
    baseline = ex.relative_errors(np.broadcast_to(y[train].mean(0), y[test].shape), y[test]).mean(axis=0)
    assert (err < 0.5 * baseline).all(), (err, baseline)


def test_least_squares_is_nearly_exact_on_exact_signals(swing: aaria.datasets.Dataset) -> None:
    err = ex.relative_errors(ex.least_squares(swing, episodes=slice(0, 50)), ex.targets(swing)[:50])
    assert err.max() < 0.01, err.max()  # percent


def test_beam_moments_invert() -> None:
    for length, mass in [(0.2, 0.3), (0.55, 4.0), (1.0, 12.8)]:
        izz = mass * length**2 / 3 + mass * ex.SECTION**2 / 12
        got = ex.beam_from_moments(izz, mass * length / 2)
        np.testing.assert_allclose(got, (length, mass), rtol=1e-12)
