"""Datasets: determinism whatever the threads and shards, resume after a killed run,
atomic shards, manifest round trip, noise regeneration, bad specs and unwritable outputs."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import aaria
from aaria import datasets


def short_swing(**changes: Any) -> dict[str, Any]:
    """The thesis swing spec, 1 s long (100 samples)."""
    spec = aaria.load_spec("thesis-swing")
    spec["simulation"]["duration"] = 1.0
    spec.update(changes)
    return spec


NOISY = {
    "sensing": {"encoder_resolution": 1e-4, "encoder_noise": 1e-4, "derivatives": "differentiated", "effort_noise": 0.2},
    "imu": {"preset": "adis16485", "placement": "distances", "values": [0.05, 0.15]},
}


def digest(path: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(path.iterdir()) if p.is_file()}


def test_same_seed_same_bytes_whatever_threads_and_shard_size(tmp_path: Path) -> None:
    spec = short_swing(**NOISY)
    a = datasets.generate(spec, 10, tmp_path / "a", seed=7, threads=1, shard_episodes=3, progress=False)
    b = datasets.generate(spec, 10, tmp_path / "b", seed=7, threads=2, shard_episodes=3, progress=False)
    assert digest(a) == digest(b)
    c = datasets.generate(spec, 10, tmp_path / "c", seed=7, threads=2, shard_episodes=4, progress=False)
    ds_a, ds_c = datasets.load(a), datasets.load(c)
    np.testing.assert_array_equal(ds_a.data, ds_c.data)
    assert ds_a.labels.keys() == ds_c.labels.keys()
    d = datasets.generate(spec, 10, tmp_path / "d", seed=8, shard_episodes=3, progress=False)
    assert not np.array_equal(datasets.load(d).data, ds_a.data)


def test_episode_i_is_the_robot_of_seed_plus_i(tmp_path: Path) -> None:
    spec = short_swing()
    ds = datasets.load(datasets.generate(spec, 4, tmp_path / "d", seed=10, progress=False))
    assert ds.labels["seed"].tolist() == [10, 11, 12, 13]
    robot = aaria.Robot.from_json(ds.robots()[2])
    assert robot.to_json() == aaria.Robot.sample(spec, seed=12).to_json()
    length = ds.labels["length"][:, 0]
    mass = ds.labels["mass"][:, 0]
    np.testing.assert_allclose(mass, ds.labels["density"][:, 0] * length * 0.04 * 0.04)
    assert ((0.2 <= length) & (length <= 1.0)).all()


def test_records_obey_the_dynamics_they_come_from(tmp_path: Path) -> None:
    """Each sample's torque is the inverse dynamics of its q, qd, qdd (damping included), and
    the regressor times the inertial parameters gives the rigid-body part of it."""
    ds = datasets.load(datasets.generate(short_swing(), 3, tmp_path / "d", progress=False))
    for i, text in enumerate(ds.robots()):
        robot = aaria.Robot.from_json(text)
        for copy in ds.manifest["copies"]:
            tau, q, qd, qdd = (ds.data[i, :, ds.channel(f"{copy}.{n}0")].astype(np.float64)[:, None] for n in ("tau", "q", "qd", "qdd"))
            np.testing.assert_allclose(robot.inverse_dynamics(q, qd, qdd), tau, rtol=1e-4, atol=1e-4 * max(1.0, np.abs(tau).max()))
            rigid = robot.regressor(q, qd, qdd) @ robot.inertial_parameters()
            np.testing.assert_allclose(rigid + ds.labels["damping"][i, 0] * qd, tau, rtol=1e-4, atol=1e-4 * max(1.0, np.abs(tau).max()))


def test_resume_after_a_killed_run_gives_the_same_bytes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = short_swing()
    whole = datasets.generate(spec, 9, tmp_path / "whole", shard_episodes=2, progress=False)
    real = datasets.compute_shard
    calls = []

    def dies_on_the_third(*args: Any, **kwargs: Any) -> dict[str, Any]:
        calls.append(args)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(datasets, "compute_shard", dies_on_the_third)
    out = tmp_path / "partial"
    with pytest.raises(KeyboardInterrupt):
        datasets.generate(spec, 9, out, shard_episodes=2, progress=False)
    names = sorted(p.name for p in (out / "shards").iterdir())
    assert names == ["shard-000000.json", "shard-000000.npz", "shard-000001.json", "shard-000001.npz"]
    record = json.loads((out / "shards" / "shard-000001.json").read_text())
    assert record["episodes"] == [2, 4] and record["rows"] == 2 and record["episode_seeds"] == [2, 3]
    assert record["sha256"] == hashlib.sha256((out / "shards" / "shard-000001.npz").read_bytes()).hexdigest()
    assert not list(out.rglob("*.tmp")), "no half-written file is left"
    with pytest.raises(aaria.DatasetError, match="incomplete"):
        datasets.load(out)
    monkeypatch.setattr(datasets, "compute_shard", real)
    calls.clear()
    datasets.generate(spec, 9, out, shard_episodes=2, progress=False)
    assert digest(out) == digest(whole)


def test_a_failing_write_leaves_no_partial_shard(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def full_disk(file: Any, **arrays: Any) -> None:
        file.write(b"PK half a shard")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np, "savez", full_disk)
    out = tmp_path / "d"
    with pytest.raises(OSError):
        datasets.generate(short_swing(), 2, out, progress=False)
    assert list((out / "shards").iterdir()) == []


def test_manifest_round_trip(tmp_path: Path) -> None:
    spec = short_swing(**NOISY)
    ds = datasets.load(datasets.generate(spec, 3, tmp_path / "d", seed=5, progress=False))
    m = ds.manifest
    assert m["spec"] == spec and m["seed"] == 5 and m["episodes"] == 3 and m["status"] == "complete"
    assert m["versions"]["aaria"] == aaria.__version__
    assert m["noise_seeds"] == ds.labels["noise_seed"].tolist()
    assert ds.channels == [c["name"] for c in m["channels"]] and len(ds.channels) == ds.data.shape[2]
    assert ds.units["ramp.tau0"] == "N·m or N" and ds.units["sine.imu0.accel_x"] == "m/s²"
    assert ds.data.shape == (3, 100, ds.data.shape[2]) and ds.data.dtype == np.float32
    assert isinstance(ds.data, np.memmap)
    for entry in m["labels"]:
        assert ds.labels[entry["name"]].shape == (3, *entry["shape"])
    again = datasets.generate(spec, 3, tmp_path / "d", seed=5, progress=False)
    assert datasets.load(again).manifest == m, "a complete dataset is left as it is"


def test_noise_regenerates_exactly_and_can_be_changed(tmp_path: Path) -> None:
    ds = datasets.load(datasets.generate(short_swing(**NOISY), 4, tmp_path / "d", progress=False))
    assert not np.array_equal(ds.data, ds.clean)
    np.testing.assert_array_equal(ds.measure(), ds.data)
    np.testing.assert_array_equal(ds.measure(slice(1, 3)), ds.data[1:3])
    fresh = ds.measure(noise_seeds=ds.labels["noise_seed"] + 1)
    assert not np.array_equal(fresh, ds.data)
    exact = ds.measure(sensing={"imu_noise": False})
    np.testing.assert_array_equal(exact, ds.clean)
    q = ds.channel("ramp.q0")
    assert np.allclose(np.round(ds.data[..., q] / 1e-4) * 1e-4, ds.data[..., q], atol=1e-6), "angles are quantised"


def test_torch_dataset_reads_episodes(tmp_path: Path) -> None:
    torch = pytest.importorskip("torch")
    ds = datasets.load(datasets.generate(short_swing(), 3, tmp_path / "d", progress=False))
    view = ds.torch(channels=["ramp.tau0", "ramp.q0"], targets=["length", "mass"])
    x, y = view[1]
    assert len(view) == 3 and x.shape == (2, 100) and x.dtype == torch.float32
    np.testing.assert_array_equal(x.numpy()[1], ds.data[1, :, ds.channel("ramp.q0")])
    np.testing.assert_allclose(y.numpy(), [ds.labels["length"][1, 0], ds.labels["mass"][1, 0]], rtol=1e-6)


@pytest.mark.parametrize(
    ("change", "path"),
    [
        ({"excitation": {"copies": [{"name": "a", "joints": {"kind": "sawtooth"}}]}}, "excitation.copies[0].joints"),
        ({"excitation": {"copies": [{"name": "a", "joints": {"kind": "step", "on": 3, "off": 1}}]}}, "excitation.copies[0].joints.off"),
        ({"excitation": {"copies": [{"name": "a", "joints": {"kind": "sine"}}, {"name": "a", "joints": {"kind": "sine"}}]}}, "excitation.copies[1].name"),
        ({"excitation": {"copies": []}}, "excitation.copies"),
        ({"excitation": {"no_load_speed": {"revolute": 0}}}, "excitation.no_load_speed.revolute"),
        ({"excitation": {"no_load_speed": {"prismatic": -1.0}}}, "excitation.no_load_speed.prismatic"),
        ({"excitation": {"no_load_speed": {"revolut": 1.0}}}, "excitation.no_load_speed"),
        ({"excitation": {"no_load_sped": {"revolute": 1.0}}}, "excitation.no_load_sped"),
        ({"sensing": {"encoder_noise": -1}}, "sensing.encoder_noise"),
        ({"sensing": {"derivative": "exact"}}, "sensing.derivative"),
    ],
)
def test_bad_specs_name_the_field(tmp_path: Path, change: dict[str, Any], path: str) -> None:
    with pytest.raises(aaria.SpecError) as info:
        datasets.generate(short_swing(**change), 2, tmp_path / "d", progress=False)
    assert info.value.path == path, info.value
    assert not (tmp_path / "d").exists(), "nothing is written for a bad spec"


def test_motion_joints_need_smooth_profiles(tmp_path: Path) -> None:
    spec = short_swing(excitation={"copies": [{"name": "a", "joints": {"kind": "ramp"}}]})
    spec["robot"]["joints"][0]["control"] = "motion"
    with pytest.raises(aaria.SpecError, match="motion-controlled"):
        datasets.generate(spec, 1, tmp_path / "d", progress=False)
    spec["excitation"] = {"copies": [{"name": "a", "joints": {"kind": "sine", "peak": 0.3, "frequency": 2.0}}]}
    ds = datasets.load(datasets.generate(spec, 1, tmp_path / "e", progress=False))
    q = ds.data[0, :, ds.channel("a.q0")]
    np.testing.assert_allclose(q, 0.3 * np.sin(2.0 * ds.times), atol=1e-6)


def test_bad_arguments_and_unwritable_outputs(tmp_path: Path) -> None:
    for kwargs in ({"episodes": 0}, {"episodes": 2, "shard_episodes": 0}, {"episodes": 2, "seed": -1}, {"episodes": 2, "backend": "dask"}):
        with pytest.raises(aaria.ArgumentError):
            datasets.generate(short_swing(), out=tmp_path / "x", progress=False, **kwargs)
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    with pytest.raises(aaria.DatasetError, match="cannot write"):
        datasets.generate(short_swing(), 2, blocker / "d", progress=False)
    if os.geteuid() != 0:
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        with pytest.raises(aaria.DatasetError):
            datasets.generate(short_swing(), 2, locked / "d", progress=False)
    datasets.generate(short_swing(), 2, tmp_path / "y", progress=False)
    with pytest.raises(aaria.ArgumentError, match="another dataset"):
        datasets.generate(short_swing(), 3, tmp_path / "y", progress=False)
    datasets.generate(short_swing(), 3, tmp_path / "y", progress=False, overwrite=True)
    assert len(datasets.load(tmp_path / "y")) == 3
    with pytest.raises(aaria.DatasetError, match="no dataset"):
        datasets.load(tmp_path / "nothing")
    assert json.loads((tmp_path / "y" / "manifest.json").read_text())["episodes"] == 3


def test_lane_path_agrees_with_the_scalar_path_and_not_with_its_neighbours(tmp_path: Path) -> None:
    """Thesis beams run four at a time in SIMD lanes; huge (never reached) joint limits send the
    same beams down the scalar path. The records agree, and the lane records do not depend on
    which episodes shared the lanes (shard sizes 1, 3, 4)."""
    lanes = short_swing()
    scalar = short_swing()
    scalar["robot"]["joints"][0]["limits"] = [-1e9, 1e9]
    a = datasets.load(datasets.generate(lanes, 9, tmp_path / "lanes", shard_episodes=4, progress=False))
    b = datasets.load(datasets.generate(scalar, 9, tmp_path / "scalar", shard_episodes=4, progress=False))
    np.testing.assert_allclose(a.data, b.data, rtol=1e-5, atol=1e-5)
    for size in (1, 3):
        c = datasets.load(datasets.generate(lanes, 9, tmp_path / f"lanes{size}", shard_episodes=size, progress=False))
        np.testing.assert_array_equal(c.data, a.data)


def test_measure_accepts_one_episode_index(tmp_path: Path) -> None:
    ds = datasets.load(datasets.generate(short_swing(**NOISY), 3, tmp_path / "d", progress=False))
    np.testing.assert_array_equal(ds.measure(1), ds.data[1:2])


@pytest.mark.parametrize("umask", [0o022, 0o027])
def test_dataset_files_get_the_users_normal_permissions(tmp_path: Path, umask: int) -> None:
    old = os.umask(umask)
    try:
        out = datasets.generate(short_swing(), 3, tmp_path / "ds", seed=0, shard_episodes=2, progress=False)
    finally:
        os.umask(old)
    files = [p for p in out.rglob("*") if p.is_file()]
    assert {p.name for p in files} >= {"data.npy", "labels.npz", "manifest.json"}
    for p in files:
        assert p.stat().st_mode & 0o777 == 0o666 & ~umask, p


def test_a_runaway_episode_is_flagged_and_its_record_stays_finite(tmp_path: Path) -> None:
    """Robot 15 337 of aaria-v0, driven by ideal torque sources instead of the spec's motors,
    spins a light link up until its state leaves float32's range: the record is zero from there
    on (never inf or NaN) and the episode is flagged."""
    ideal = aaria.load_spec("aaria-v0")
    del ideal["excitation"]["no_load_speed"]
    ds = aaria.datasets.load(aaria.datasets.generate(ideal, 1, tmp_path / "d", seed=15_337, progress=False))
    assert ds.labels["diverged"].tolist() == [1]
    assert np.isfinite(ds.clean).all() and np.isfinite(ds.data).all()
    assert not np.any(ds.clean[0, -1])  # the last samples are the cut's zeros
    pytest.importorskip("torch")
    assert len(ds.torch(targets=["mass"])) == 0 and len(ds.torch(targets=["mass"], include_diverged=True)) == 1


def test_a_drawn_dataset_is_the_generated_one_in_memory(tmp_path: Path) -> None:
    spec = {**short_swing(), **NOISY}
    written = datasets.load(datasets.generate(spec, 6, tmp_path / "d", seed=11, progress=False))
    drawn = datasets.draw(spec, 6, seed=11)
    assert drawn.path is None and drawn.channels == written.channels and len(drawn) == 6
    np.testing.assert_array_equal(drawn.data, written.data)
    np.testing.assert_array_equal(drawn.clean, written.clean)
    assert sorted(drawn.labels) == sorted(written.labels)
    for name in written.labels:
        np.testing.assert_array_equal(drawn.labels[name], written.labels[name])
    assert drawn.robots() == written.robots()
    np.testing.assert_array_equal(drawn.measure([1, 4]), written.data[[1, 4]])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d"]  # drawing wrote nothing


@pytest.mark.parametrize(
    ("kwargs", "match"), [({"episodes": 0}, "episodes"), ({"episodes": True}, "episodes"), ({"seed": -1}, "seed"), ({"threads": 0}, "threads")]
)
def test_draw_refuses_bad_arguments(kwargs: dict[str, Any], match: str) -> None:
    options: dict[str, Any] = {"episodes": 2, "seed": 0}
    options.update(kwargs)
    with pytest.raises(aaria.ArgumentError, match=match):
        datasets.draw(short_swing(), **options)
