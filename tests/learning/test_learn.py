"""aaria.learn: fit / predict / evaluate / save / load, their errors, the normalisations, the
command line, and learning tests of the thesis recipe and of the in-context model on small splits."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import aaria

torch = pytest.importorskip("torch")
import aaria.learn  # noqa: E402
from aaria.learn import records  # noqa: E402
from aaria.learn.evaluation import Evaluation  # noqa: E402
from aaria.learn.transforms import InputNorm, TargetTransform  # noqa: E402


@pytest.fixture(scope="module")
def beams(tmp_path_factory: pytest.TempPathFactory) -> aaria.datasets.Dataset:
    spec = aaria.load_spec("thesis-swing")
    spec["simulation"]["duration"] = 7.0  # past the step's switch-off at 6 s
    out = tmp_path_factory.mktemp("beams") / "d"
    return aaria.datasets.load(aaria.datasets.generate(spec, 160, out, seed=4, progress=False))


@pytest.fixture(scope="module")
def robots(tmp_path_factory: pytest.TempPathFactory) -> aaria.datasets.Dataset:
    spec = aaria.load_spec("aaria-v0")
    spec["simulation"]["duration"] = 1.0
    out = tmp_path_factory.mktemp("robots") / "d"
    return aaria.datasets.load(aaria.datasets.generate(spec, 48, out, seed=2, progress=False))


def quick(ds: aaria.datasets.Dataset, **kwargs: Any) -> aaria.learn.Estimator:
    options: dict[str, Any] = {"episodes": slice(0, 120), "epochs": 2, "budget": None, "progress": False, "seed": 0}
    options.update(kwargs)
    return aaria.learn.fit(ds, ["length", "mass"], **options)


def test_predict_gives_physical_units_per_target(beams: aaria.datasets.Dataset) -> None:
    est = quick(beams)
    pred = est.predict(beams, episodes=slice(120, 160))
    assert pred.shape == (40, 2) and est.columns == ("length", "mass")
    assert np.all(pred > 0) and np.all(np.isfinite(pred))
    # The log-target transform puts an untrained-ish net near the training geometric mean, in metres and kilograms.
    assert 0.1 < np.median(pred[:, 0]) < 1.5 and 0.1 < np.median(pred[:, 1]) < 60


def test_inputs_read_as_arrays_give_the_same_estimates(beams: aaria.datasets.Dataset) -> None:
    est = quick(beams)
    idx = np.arange(120, 130)
    x = records.read_inputs(beams, est.inputs, idx)
    np.testing.assert_array_equal(est.predict(x), est.predict(beams, episodes=idx))
    with pytest.raises(aaria.ArgumentError, match="records: need"):
        est.predict(x[:, :3])


def test_save_and_load_give_the_same_estimates(beams: aaria.datasets.Dataset, tmp_path: Path) -> None:
    est = quick(beams)
    path = aaria.learn.save(est, tmp_path / "beam.pt")
    back = aaria.learn.load(path)
    np.testing.assert_array_equal(back.predict(beams, slice(120, 160)), est.predict(beams, slice(120, 160)))
    assert back.columns == est.columns and back.spec_hash == est.spec_hash and back.history["epochs"] == 2
    assert not (tmp_path / "beam.pt.partial").exists()


def test_an_estimator_refuses_records_of_another_spec(beams: aaria.datasets.Dataset, robots: aaria.datasets.Dataset) -> None:
    est = quick(beams)
    with pytest.raises(aaria.learn.SpecMismatchError, match="trained on records of spec 'thesis-swing'") as info:
        est.predict(robots)
    assert isinstance(info.value, ValueError) and isinstance(info.value, aaria.AariaError)


def test_not_an_estimator_file_is_a_typed_error(tmp_path: Path) -> None:
    (tmp_path / "x.pt").write_bytes(b"not a torch file")
    with pytest.raises(aaria.DatasetError, match="not an estimator file"):
        aaria.learn.load(tmp_path / "x.pt")
    with pytest.raises(aaria.DatasetError, match="no such estimator file"):
        aaria.learn.load(tmp_path / "missing.pt")


def test_an_unwritable_path_is_a_typed_error_that_leaves_nothing(beams: aaria.datasets.Dataset, tmp_path: Path) -> None:
    est = quick(beams, epochs=1)
    with pytest.raises(aaria.DatasetError, match="cannot write the estimator"):
        aaria.learn.save(est, tmp_path / "missing" / "m.pt")
    with pytest.raises(aaria.DatasetError, match="does not exist"):
        aaria.learn.check_writable(tmp_path / "missing" / "m.pt")
    assert list(tmp_path.iterdir()) == []


def test_same_seed_same_estimator_other_seed_another(beams: aaria.datasets.Dataset) -> None:
    a, b, c = quick(beams), quick(beams), quick(beams, seed=1)
    np.testing.assert_array_equal(a.predict(beams, slice(120, 160)), b.predict(beams, slice(120, 160)))
    assert not np.array_equal(a.predict(beams, slice(120, 160)), c.predict(beams, slice(120, 160)))


def test_a_budget_run_is_the_epochs_run_of_as_many_epochs(beams: aaria.datasets.Dataset) -> None:
    timed = quick(beams, epochs=None, budget=1.5)
    n = timed.history["epochs"]
    assert n == timed.history["planned_epochs"]
    counted = quick(beams, epochs=n)
    np.testing.assert_array_equal(timed.predict(beams, slice(120, 160)), counted.predict(beams, slice(120, 160)))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"targets": ["lenght"]}, "no label 'lenght'"),
        ({"targets": "length"}, "non-empty list"),
        ({"targets": ["joint_type"]}, "not a physical quantity"),
        ({"channels": ["*.nothing"]}, "matches no channel"),
        ({"stride": 0}, "stride"),
        ({"validation": 1.0}, "validation"),
        ({"model": "lstm"}, "model"),
        ({"episodes": [0]}, "at least 2 usable"),
        ({"episodes": [10_000]}, "indices must be in"),
        ({"episodes": [0.5, 1.5]}, "integer indices"),
        ({"episodes": [True, False]}, "boolean mask needs"),
        ({"channels": []}, "non-empty list"),
        ({"seed": -1}, "seed"),
        ({"budget": float("inf"), "epochs": None}, "finite seconds"),
        ({"lr": float("nan")}, "lr"),
        ({"model_options": {"widht": 3}}, "model_options"),
        ({"model_options": {"width": 0}}, "positive integers"),
        ({"crop": 0.0}, "crop"),
        ({"crop": 1.5}, "crop"),
        ({"weight_decay": -1e-3}, "weight_decay"),
        ({"weight_decay": True}, "weight_decay"),
    ],
)
def test_bad_arguments_raise_typed_errors(beams: aaria.datasets.Dataset, kwargs: dict[str, Any], match: str) -> None:
    targets = kwargs.pop("targets", ["length", "mass"])
    options: dict[str, Any] = {"epochs": 1, "budget": None, "progress": False, "episodes": slice(0, 20)}
    options.update(kwargs)
    with pytest.raises(aaria.ArgumentError, match=match):
        aaria.learn.fit(beams, targets, **options)


def test_episodes_by_mask_and_empty_or_misshapen_inputs(beams: aaria.datasets.Dataset) -> None:
    mask = np.zeros(len(beams), bool)
    mask[:100] = True
    est = quick(beams, episodes=mask, epochs=1)
    assert est.history["train_episodes"] + est.history["val_episodes"] == 100
    assert est.predict(beams, episodes=[]).shape == (0, 2)
    with pytest.raises(aaria.ArgumentError, match="one record per chosen episode"):
        est.predict(beams, episodes=[0, 1], data=np.zeros((2, 10, len(beams.channels)), np.float32))
    with pytest.raises(aaria.ArgumentError, match="holds no episode"):
        aaria.learn.evaluate(est, beams, slice(500, None))


def test_flagged_and_non_finite_records_are_left_out(beams: aaria.datasets.Dataset, tmp_path: Path) -> None:
    idx = np.arange(10)
    data = np.array(beams.data[:10])
    data[3, 50, 2] = np.inf
    data[7, 10, 0] = np.nan
    np.testing.assert_array_equal(np.flatnonzero(records.usable(beams, idx, data)), [0, 1, 2, 4, 5, 6, 8, 9])
    est = quick(beams)
    ev = aaria.learn.evaluate(est, beams, idx, data=data)
    np.testing.assert_array_equal(ev.episodes, [0, 1, 2, 4, 5, 6, 8, 9])
    # Robot 15 337 of aaria-v0 driven by ideal torque sources (no motor line) runs away and is
    # flagged: neither trained on nor scored.
    ideal = aaria.load_spec("aaria-v0")
    del ideal["excitation"]["no_load_speed"]
    runaway = aaria.datasets.load(aaria.datasets.generate(ideal, 3, tmp_path / "r", seed=15_336, progress=False))
    assert runaway.labels["diverged"].tolist() == [0, 1, 0]
    fitted = aaria.learn.fit(runaway, ["mass"], validation=0.0, epochs=1, stride=10, progress=False)
    assert fitted.history["train_episodes"] == 2
    assert aaria.learn.evaluate(fitted, runaway).episodes.tolist() == [0, 2]


def test_per_joint_labels_count_only_the_joints_a_robot_has(robots: aaria.datasets.Dataset) -> None:
    idx = np.arange(len(robots))
    values, mask = records.read_targets(robots, ["length", "payload_mass"], idx)
    assert values.shape == (len(robots), 7)
    np.testing.assert_array_equal(mask[:, :6], robots.labels["joint_type"] != 0)
    assert mask[:, 6].all()
    _, imu_mask = records.read_targets(robots, ["imu_position"], idx)
    np.testing.assert_array_equal(imu_mask, np.repeat(robots.labels["imu_mask"] != 0, 3, axis=1))
    _, com_mask = records.read_targets(robots, ["payload_com"], idx)
    assert com_mask.all()  # three entries, but not per joint or per IMU
    est = aaria.learn.fit(robots, ["mass", "payload_mass"], model="in-context", epochs=1, budget=None, stride=5, progress=False)
    assert est.inputs.context == ("joint_type", "motion_controlled", "imu_mask")
    assert est.predict(robots, slice(0, 5)).shape == (5, 7)
    assert est.columns[0] == "mass[0]" and est.columns[-1] == "payload_mass"


def test_an_in_context_estimator_saves_loads_and_keeps_its_spec(robots: aaria.datasets.Dataset, beams: aaria.datasets.Dataset, tmp_path: Path) -> None:
    options = {"width": 16, "depth": 2, "moments": 4}
    est = aaria.learn.fit(robots, ["length"], model="in-context", epochs=2, stride=5, crop=0.5, progress=False, model_options=options)
    again = aaria.learn.fit(robots, ["length"], model="in-context", epochs=2, stride=5, crop=0.5, progress=False, model_options=options)
    np.testing.assert_array_equal(again.predict(robots), est.predict(robots))  # the crops are seeded
    back = aaria.learn.load(aaria.learn.save(est, tmp_path / "r.pt"))
    np.testing.assert_array_equal(back.predict(robots), est.predict(robots))
    with pytest.raises(aaria.learn.SpecMismatchError, match="Aaria-v0"):
        back.predict(beams)


def test_the_schedule_anneals_over_the_fresh_sets_whatever_their_size(robots: aaria.datasets.Dataset) -> None:
    """With more fresh robots than the dataset's training split (48 episodes, 43 of them for
    training), the learning rate reaches zero at the last step, not before it."""
    options: dict[str, Any] = {"model": "in-context", "epochs": 4, "stride": 10, "batch_size": 8, "progress": False}
    est = aaria.learn.fit(robots, ["mass"], fresh_robots=96, model_options={"width": 4, "depth": 1}, **options)
    lr = est.history["lr"]
    assert len(lr) == 4 and min(lr[:-1]) > 1e-5 and lr[-1] == pytest.approx(0.0, abs=1e-12)


def test_fresh_robots_train_on_new_robots_every_epoch(robots: aaria.datasets.Dataset, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every epoch draws new robots of the dataset's spec, seeded by the fit's seed and the epoch,
    and the run is deterministic; the dataset's validation split still picks the epoch."""
    import aaria.datasets

    seeds: list[int] = []
    real_draw = aaria.datasets.draw

    def recording_draw(spec: Any, episodes: int, seed: int = 0, **kw: Any) -> aaria.datasets.Dataset:
        seeds.append(seed)
        return real_draw(spec, episodes, seed=seed, **kw)

    monkeypatch.setattr(aaria.datasets, "draw", recording_draw)
    options: dict[str, Any] = {
        "model": "in-context",
        "epochs": 3,
        "stride": 5,
        "progress": False,
        "fresh_robots": 12,
        "model_options": {"width": 8, "depth": 2},
    }
    est = aaria.learn.fit(robots, ["mass"], **options)
    first = aaria.learn.fitting.FRESH_SEED
    assert seeds == [first, first + 12, first + 24] and est.history["fresh_robots"] == 12
    again = aaria.learn.fit(robots, ["mass"], **options)
    np.testing.assert_array_equal(again.predict(robots), est.predict(robots))
    other = aaria.learn.fit(robots, ["mass"], **{**options, "seed": 1})
    assert seeds[-1] == first + (65536 + 2) * 12 and not np.array_equal(other.predict(robots), est.predict(robots))
    with pytest.raises(aaria.ArgumentError, match="fresh_robots"):
        aaria.learn.fit(robots, ["mass"], **{**options, "fresh_robots": 1})
    seeds.clear()
    aaria.learn.fit(robots, ["mass"], **{**options, "fresh_passes": 2})
    assert seeds == [first, first + 12]  # epochs 0 and 1 train on one draw, epoch 2 on the next
    with pytest.raises(aaria.ArgumentError, match="fresh_passes"):
        aaria.learn.fit(robots, ["mass"], **{**options, "fresh_passes": 0})


def test_whitening_decorrelates_nearly_collinear_channels() -> None:
    rng = np.random.default_rng(0)
    base = rng.normal(size=(200, 1, 50))
    x = np.concatenate([base * 50, base * 50 + 1e-2 * rng.normal(size=base.shape), rng.normal(size=base.shape)], axis=1).astype(np.float32)
    z = InputNorm.fit(x, centre="channel").apply(x).astype(np.float64)
    cov = np.einsum("nct,ndt->cd", z, z) / (z.shape[0] * z.shape[2])
    np.testing.assert_allclose(cov, np.eye(3), atol=0.05)


def test_targets_in_logs_when_positive_and_back() -> None:
    y = np.array([[0.2, -1.0], [0.5, 2.0], [1.0, 3.0]])
    mask = np.ones_like(y, bool)
    t = TargetTransform.fit(y, mask)
    assert t.log.tolist() == [True, False]
    np.testing.assert_allclose(t.inverse(t.forward(y, mask)), y, rtol=1e-6)


def test_the_evaluation_tables_its_numbers() -> None:
    truth = np.array([[1.0], [2.0], [4.0], [8.0]])
    est = truth * np.array([[1.1], [1.0], [0.9], [1.0]])
    ev = Evaluation(("m",), np.arange(4), est, truth, np.ones((4, 1), bool), "m", truth[:, 0])
    np.testing.assert_allclose(ev.mean_relative_error(), [5.0])
    np.testing.assert_allclose(ev.absolute_error(), [(0.1 + 0.4) / 4])
    np.testing.assert_allclose(ev.r2(), [1 - np.mean((est - truth) ** 2) / np.var(truth)])
    assert ev.quartiles().tolist() == [0, 1, 2, 3]
    assert "| m | 5 % | 10 % | 0 % | 10 % | 0 % |" in ev.table()


def test_the_fit_and_evaluate_commands(beams: aaria.datasets.Dataset, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from aaria.cli import main

    model = tmp_path / "m.pt"
    args = ["fit", str(beams.path), "--targets", "length", "mass", "--out", str(model), "--episodes", "0:120", "--epochs", "1", "--quiet"]
    assert main(args) == 0
    assert "cnn estimator of length, mass" in capsys.readouterr().out
    assert main(["evaluate", str(model), str(beams.path), "--episodes", "120:", "--by", "axis_inertia"]) == 0
    out = capsys.readouterr().out
    assert "40 episodes" in out and "| length |" in out and "by axis_inertia" in out
    assert main(["evaluate", str(model), str(beams.path), "--episodes", "12x"]) == 2
    assert "--episodes: a range" in capsys.readouterr().err
    missing = str(tmp_path / "no" / "m.pt")
    assert main(["fit", str(beams.path), "--targets", "mass", "--out", missing, "--epochs", "1", "--quiet"]) == 2
    assert "does not exist" in capsys.readouterr().err
    fresh = ["fit", str(beams.path), "--targets", "length", "--out", str(model), "--episodes", "0:20", "--epochs", "2", "--quiet"]
    assert main([*fresh, "--model", "in-context", "--fresh-robots", "8", "--crop", "0.5", "--moments", "3"]) == 0
    assert aaria.learn.load(model).history["fresh_robots"] == 8 and aaria.learn.load(model).options == {"moments": 3}
    assert main([*fresh, "--crop", "0"]) == 2 and "crop" in capsys.readouterr().err


def test_the_thesis_recipe_learns_beams_to_a_few_percent(tmp_path: Path) -> None:
    """The learning test: 1 800 beams of the full 10-s thesis records, 30 epochs (about half a
    minute on two cores), scored on 300 beams never seen; the full run (docs/datasets.md) reaches
    a few tenths of a percent."""
    ds = aaria.datasets.load(aaria.datasets.generate("thesis-swing", 2100, tmp_path / "d", seed=11, progress=False))
    est = aaria.learn.fit(ds, ["length", "mass"], episodes=slice(0, 1800), epochs=30, budget=None, seed=0, progress=False)
    ev = aaria.learn.evaluate(est, ds, slice(1800, 2100), by="axis_inertia")
    err = ev.mean_relative_error()
    assert (err < 3.0).all(), ev.table()


def test_a_few_runaway_records_do_not_set_the_scale() -> None:
    rng = np.random.default_rng(1)
    x = rng.normal(size=(500, 2, 40)).astype(np.float32)
    x[7, 0] *= 1e6  # one record of runaway motion
    x[:, 1] = 0.0
    x[3, 1, 5] = 2.0  # a channel almost always zero is left as it is
    norm = InputNorm.fit(x, centre="channel", decorrelate=False)
    z = norm.apply(x)
    assert 0.5 < z[np.arange(500) != 7, 0].std() < 2.0
    assert np.isfinite(z).all() and np.abs(z[7, 0]).max() < 100
    assert np.count_nonzero(z[:, 1] != z[0, 1, 0]) == 1


def test_the_in_context_model_learns_random_robots_beyond_the_prior(tmp_path: Path) -> None:
    """The learning test of one model for every morphology: 1 000 passive records of aaria-v0
    robots, 10 epochs (about a minute on two cores), scored as the identification leaderboard
    scores on 300 robots never seen (the held-out seeds): at most 0.85 of the prior's middle's
    error overall and 0.65 on the link masses (measured: 0.77 and 0.54; the full runs are in
    docs/learn.md)."""
    import aaria.leaderboards.sysid

    train = aaria.datasets.load(aaria.datasets.generate("aaria-v0", 1000, tmp_path / "train", seed=0, progress=False))
    test = aaria.datasets.load(aaria.datasets.generate("aaria-v0", 300, tmp_path / "test", seed=aaria.leaderboards.sysid.HELD_OUT_SEED, progress=False))
    targets = ["payload_mass", "mass", "length"]
    est = aaria.learn.fit(train, targets, model="in-context", epochs=10, budget=None, seed=0, stride=4, fresh_noise=False, progress=False)
    episodes = np.flatnonzero(aaria.learn.records.usable(test, np.arange(len(test))))
    truth, mask = aaria.learn.records.read_targets(test, targets, episodes)
    _, info = gym.make("Aaria-v1").reset(seed=0)
    low, high = np.asarray(info["prior_low"]), np.asarray(info["prior_high"])
    learned = aaria.leaderboards.sysid.group_errors(est.predict(test, episodes), truth, mask.astype(float), low, high)
    prior = aaria.leaderboards.sysid.group_errors(np.broadcast_to((low + high) / 2, truth.shape), truth, mask.astype(float), low, high)
    ratio = {k: float(learned[k].mean() / prior[k].mean()) for k in ("overall", "link masses")}
    assert ratio["overall"] < 0.85 and ratio["link masses"] < 0.65, ratio
