"""A short version of the thesis experiment: least squares on the regressor is nearly exact, and
the realistic-sensing estimators work (the learned estimator's test is tests/learning/test_learn.py)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import aaria

pytest.importorskip("torch")
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples" / "thesis_swing"))
import experiment as ex  # noqa: E402


@pytest.fixture(scope="module")
def swing(tmp_path_factory: pytest.TempPathFactory) -> aaria.datasets.Dataset:
    spec = aaria.load_spec("thesis-swing")
    spec["simulation"]["duration"] = 7.0  # past the step's switch-off at 6 s
    out = tmp_path_factory.mktemp("swing") / "d"
    return aaria.datasets.load(aaria.datasets.generate(spec, 700, out, seed=1, progress=False))


def test_least_squares_is_nearly_exact_on_exact_signals(swing: aaria.datasets.Dataset) -> None:
    err = ex.relative_errors(ex.least_squares(swing, episodes=slice(0, 50)), ex.targets(swing)[:50])
    assert err.max() < 0.01, err.max()  # percent


def test_beam_moments_invert() -> None:
    for length, mass in [(0.2, 0.3), (0.55, 4.0), (1.0, 12.8)]:
        izz = mass * length**2 / 3 + mass * ex.SECTION**2 / 12
        got = ex.beam_from_moments(izz, mass * length / 2)
        np.testing.assert_allclose(got, (length, mass), rtol=1e-12)


def test_the_bayesian_beam_estimate_under_realistic_sensing(tmp_path: Path) -> None:
    """examples/thesis_swing/realistic.py at a small size: at 1 kHz its estimators run, the exact
    row is exact, and the Bayesian estimate under realistic sensing is within a few percent
    (docs/thesis-swing-realistic-results.md has the full run) and better than plain least
    squares at 100 Hz."""
    import realistic as rz

    fast = aaria.datasets.load(aaria.datasets.generate(rz.spec(1000), 24, tmp_path / "fast", seed=3, progress=False))
    slow = aaria.datasets.load(aaria.datasets.generate(rz.spec(100), 24, tmp_path / "slow", seed=3, progress=False))
    truth = ex.targets(fast)
    episodes = range(24)
    exact = rz.estimates(fast, "clean", episodes, "plain", 0)
    assert ex.relative_errors(exact, truth).max() < 1e-3
    bayes = ex.relative_errors(rz.estimates(fast, "data", episodes, "bayes", 71, 30.0), truth).mean()
    plain = ex.relative_errors(rz.estimates(slow, "data", episodes, "plain", 7), truth).mean()
    assert bayes < 6.0 and bayes < plain, (bayes, plain)
    structured = rz.estimates(fast, "data", episodes, "damping known", 71)
    assert np.all(np.isfinite(structured))
    # Row 6: the commanded waveform (read from beams 0-3) as the torque, on the other beams.
    rz._WAVES[str(fast.path)] = rz.commanded_waveforms(fast, range(4))
    held_out = range(4, 24)
    command = ex.relative_errors(rz.estimates(fast, "data", held_out, "bayes", 61, 10.0, "command"), truth[4:]).mean()
    sensors = ex.relative_errors(rz.estimates(fast, "data", held_out, "bayes", 61, 10.0), truth[4:]).mean()
    assert command < 3.0 and command < sensors, (command, sensors)
