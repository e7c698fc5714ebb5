"""Bad input and faults lose nothing: Aaria never deletes or writes into what it did
not make, a damaged shard is computed again instead of trusted, a damaged dataset is refused
naming the file, and hostile arguments raise ``aaria.AariaError`` subclasses instead of crashing
or being silently accepted."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import aaria
from aaria import datasets, teleop
from aaria.datasets.format import DATASET_FILES, locked


def short_swing() -> dict[str, Any]:
    spec = aaria.load_spec("thesis-swing")
    spec["simulation"]["duration"] = 0.5
    return spec


def digest(path: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(path.iterdir()) if p.is_file()}


# --- nothing is deleted or written that Aaria did not make -------------------------------------


def test_overwrite_and_generate_refuse_a_directory_that_is_not_a_dataset(tmp_path: Path) -> None:
    home = tmp_path / "thesis"
    (home / ".git").mkdir(parents=True)
    (home / ".git" / ".index.tmp").write_text("not ours")
    (home / "notes.txt").write_text("precious")
    before = sorted(str(p.relative_to(home)) for p in home.rglob("*"))
    for overwrite in (False, True):
        with pytest.raises(aaria.DatasetError, match="not an Aaria dataset"):
            datasets.generate(short_swing(), 2, home, overwrite=overwrite, progress=False)
    assert sorted(str(p.relative_to(home)) for p in home.rglob("*")) == before, "nothing changed there"
    with pytest.raises(aaria.ArgumentError, match="out"):
        datasets.generate(short_swing(), 2, "", overwrite=True, progress=False)


def test_overwrite_replaces_an_aaria_dataset_whole(tmp_path: Path) -> None:
    out = datasets.generate(short_swing(), 3, tmp_path / "ds", seed=1, progress=False)
    again = datasets.generate(short_swing(), 2, out, seed=2, overwrite=True, progress=False)
    assert len(datasets.load(again)) == 2
    assert sorted(p.name for p in out.iterdir()) == ["data.npy", "labels.npz", "manifest.json", "robots.jsonl"]


PLANTED_BEFORE_A_RUN = [
    ".aaria.lock",
    "shards",
    "shards/shard-000000.npz",
    "shards/shard-000000.json",
    "manifest.json",
    "data.npy",
    "clean.npy",
    "labels.npz",
    "robots.jsonl",
    ".data.npy.tmp",
]


@pytest.mark.parametrize("planted", PLANTED_BEFORE_A_RUN)
def test_a_symlink_planted_in_the_output_is_never_followed(tmp_path: Path, planted: str) -> None:
    """A link anywhere under the output directory, to a file or a folder outside it, is refused
    before anything is written: its target is unchanged and nothing lands outside."""
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "victim.txt").write_text("precious")
    out = tmp_path / "ds"
    if planted in DATASET_FILES:  # a complete dataset, then one of its files swapped for a link
        datasets.generate({**short_swing(), "sensing": {"encoder_noise": 1e-4}}, 2, out, progress=False)
        (out / planted).unlink()
    else:
        out.mkdir()
    (out / planted).parent.mkdir(parents=True, exist_ok=True)
    target = outside if planted == "shards" else outside / "victim.txt"
    (out / planted).symlink_to(target)
    for overwrite in (False, True):
        with pytest.raises(aaria.DatasetError, match="symbolic link"):
            datasets.generate(short_swing(), 3, out, overwrite=overwrite, progress=False)
    assert (outside / "victim.txt").read_text() == "precious"
    assert sorted(p.name for p in outside.iterdir()) == ["victim.txt"], "nothing written outside"


def test_a_shards_link_planted_during_a_run_is_not_written_through(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The shards folder swapped for a link to a folder outside after the first shard: the next
    write is refused, nothing lands outside, and the run resumes once the link is gone."""
    from aaria.datasets import generation

    outside = tmp_path / "outside"
    outside.mkdir()
    out = tmp_path / "ds"
    write_shard = generation._write_shard
    written: list[Path] = []

    def plant_after_first(path: Path, arrays: dict[str, Any]) -> None:
        if written:
            shards = out / "shards"
            kept = tmp_path / "kept-shards"
            shards.rename(kept)
            shards.symlink_to(outside)
        write_shard(path, arrays)
        written.append(path)

    monkeypatch.setattr(generation, "_write_shard", plant_after_first)
    with pytest.raises(aaria.DatasetError, match="symbolic link"):
        datasets.generate(short_swing(), 4, out, shard_episodes=1, threads=1, progress=False)
    assert list(outside.iterdir()) == [], "nothing written outside"
    monkeypatch.setattr(generation, "_write_shard", write_shard)
    (out / "shards").unlink()
    (tmp_path / "kept-shards").rename(out / "shards")
    assert len(datasets.load(datasets.generate(short_swing(), 4, out, shard_episodes=1, threads=1, progress=False))) == 4


def test_overwrite_deletes_only_the_files_aaria_wrote(tmp_path: Path) -> None:
    out = datasets.generate(short_swing(), 2, tmp_path / "ds", progress=False)
    (out / "my-notes.txt").write_text("precious")
    with pytest.raises(aaria.DatasetError, match="my-notes.txt"):
        datasets.generate(short_swing(), 3, out, overwrite=True, progress=False)
    assert (out / "my-notes.txt").read_text() == "precious" and len(datasets.load(out)) == 2, "nothing deleted"


def test_a_second_run_on_the_same_directory_is_refused_with_the_holders_pid(tmp_path: Path) -> None:
    out = tmp_path / "ds"
    with locked(out):
        with pytest.raises(aaria.DatasetError, match=f"PID {os.getpid()}"):
            datasets.generate(short_swing(), 2, out, progress=False)
    datasets.generate(short_swing(), 2, out, progress=False)  # free again once the first run ends
    assert not (out / ".aaria.lock").exists()


def test_replay_writes_an_episode_only_where_it_may(tmp_path: Path) -> None:
    session = teleop.Teleop("aaria-reach-v0", seed=4, rate=2.0)
    for _ in range(5):
        session.step(np.full(6, 0.5))
    path = session.save(tmp_path / "run.jsonl")
    noisy = {**short_swing(), "sensing": {"encoder_noise": 1e-4}}
    target = datasets.generate(noisy, 2, tmp_path / "ds", progress=False)
    assert (target / "clean.npy").exists()
    with pytest.raises(aaria.ArgumentError, match="overwrite"):
        teleop.replay(path, episode_out=target)
    teleop.replay(path, episode_out=target, overwrite=True)
    assert not (target / "clean.npy").exists(), "no file of the replaced dataset is left"
    assert len(datasets.load(target)) == 1
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "keep.txt").write_text("x")
    with pytest.raises(aaria.DatasetError):
        teleop.replay(path, episode_out=tmp_path / "mine", overwrite=True)
    assert (tmp_path / "mine" / "keep.txt").read_text() == "x"


# --- resume trusts no shard file, load trusts no dataset file ----------------------------------


def interrupted(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A run of 6 episodes in shards of 2 killed after two shards."""
    real, calls = datasets.compute_shard, []

    def dies_on_the_third(*args: Any, **kwargs: Any) -> dict[str, Any]:
        calls.append(args)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(datasets, "compute_shard", dies_on_the_third)
    out = tmp_path / "partial"
    with pytest.raises(KeyboardInterrupt):
        datasets.generate(short_swing(), 6, out, shard_episodes=2, progress=False)
    monkeypatch.setattr(datasets, "compute_shard", real)
    return out


DAMAGES = {
    "truncate": "checksum",
    "flip": "checksum",
    "copy": "checksum",
    "no record": "no readable record",
    "record of another shard": "not of shard 1",
    "record and shard of another shard": "not of shard 1",
    "another run's shard, checksum rewritten": "other episodes",
}


@pytest.mark.parametrize("damage", list(DAMAGES))
def test_a_damaged_shard_is_computed_again(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], damage: str) -> None:
    whole = datasets.generate(short_swing(), 6, tmp_path / "whole", shard_episodes=2, progress=False)
    out = interrupted(tmp_path, monkeypatch)
    shard, record = out / "shards" / "shard-000001.npz", out / "shards" / "shard-000001.json"
    other, other_record = out / "shards" / "shard-000000.npz", out / "shards" / "shard-000000.json"
    data = shard.read_bytes()
    if damage == "truncate":
        shard.write_bytes(data[: len(data) // 2])
    elif damage == "flip":
        shard.write_bytes(data[:200] + bytes([data[200] ^ 0xFF]) + data[201:])
    elif damage == "copy":  # shard 0 copied over shard 1: a whole file, but another shard's episodes
        shard.write_bytes(other.read_bytes())
    elif damage == "no record":  # a run killed between writing the shard and its record
        record.unlink()
    elif damage == "record of another shard":
        record.write_bytes(other_record.read_bytes())
    elif damage == "record and shard of another shard":  # consistent with each other, not with the plan
        shard.write_bytes(other.read_bytes())
        record.write_bytes(other_record.read_bytes())
    else:  # shard 0 copied over shard 1 and shard 1's record rewritten to its checksum
        shard.write_bytes(other.read_bytes())
        forged = json.loads(record.read_text())
        forged["sha256"] = hashlib.sha256(shard.read_bytes()).hexdigest()
        record.write_text(json.dumps(forged))
    capsys.readouterr()
    datasets.generate(short_swing(), 6, out, shard_episodes=2, progress=False)
    message = capsys.readouterr().err
    assert "shard-000001.npz" in message and DAMAGES[damage] in message and "shard-000000" not in message
    assert digest(out) == digest(whole)


def test_load_refuses_damaged_datasets_naming_the_file(tmp_path: Path) -> None:
    out = datasets.generate(short_swing(), 3, tmp_path / "ds", progress=False)
    manifest = (out / "manifest.json").read_text()
    (out / "manifest.json").write_text(manifest[:50])
    with pytest.raises(aaria.DatasetError, match="manifest.json"):
        datasets.load(out)
    (out / "manifest.json").write_text(manifest)
    np.save(tmp_path / "other.npy", np.zeros((3, 2, 2), np.float32))
    data = (out / "data.npy").read_bytes()
    (out / "data.npy").unlink()
    (out / "data.npy").symlink_to(tmp_path / "other.npy")
    with pytest.raises(aaria.DatasetError, match="outside"):
        datasets.load(out)
    (out / "data.npy").unlink()
    np.save(out / "data.npy", np.zeros((2, 2, 2), np.float32))
    with pytest.raises(aaria.DatasetError, match="data.npy"):
        datasets.load(out)
    (out / "data.npy").write_bytes(data)
    assert len(datasets.load(out)) == 3


# --- hostile arguments raise AariaError subclasses ---------------------------------------------


@pytest.mark.parametrize("seed", [-1, 2**64, 1.5, "3", True])
def test_bad_seeds_are_argument_errors(seed: Any) -> None:
    env = aaria.AariaReachEnv()
    with pytest.raises(aaria.ArgumentError, match="seed"):
        env.reset(seed=seed)
    venv = aaria.AariaVectorEnv(2, "aaria-reach-v0")
    with pytest.raises(aaria.ArgumentError, match="seed"):
        venv.reset(seed=seed)


def test_numpy_seeds_and_bad_options_on_the_vector_env() -> None:
    venv = aaria.AariaVectorEnv(2, "aaria-reach-v0")
    a, _ = venv.reset(seed=np.int64(5))
    b, _ = venv.reset(seed=[np.uint32(5), np.int64(6)])
    np.testing.assert_array_equal(a, b)
    for options in ([1], "robot"):
        with pytest.raises(aaria.ArgumentError, match="options"):
            venv.reset(seed=1, options=options)  # type: ignore[arg-type]
        with pytest.raises(aaria.ArgumentError, match="options"):
            aaria.AariaReachEnv().reset(seed=1, options=options)  # type: ignore[arg-type]
    with pytest.raises(aaria.ArgumentError, match="seed"):
        venv.reset(seed=2**64 - 1)  # the second sub-env's seed would not fit


def test_bad_thread_counts_and_binary_specs(tmp_path: Path) -> None:
    for threads in (-1, 0, 100_000, 2.0):
        with pytest.raises(aaria.ArgumentError, match="threads"):
            datasets.generate(short_swing(), 1, tmp_path / "t", threads=threads, progress=False)  # type: ignore[arg-type]
    binary = tmp_path / "spec.json"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe")
    with pytest.raises(aaria.SpecError):
        aaria.check_spec(binary)
    with pytest.raises(aaria.SpecError):
        aaria.load_spec(binary)


def test_impossible_simulations_are_errors_not_crashes() -> None:
    robot = aaria.Robot.sample(str(aaria.spec_path("aaria-v0")), seed=1)
    n = robot.dof
    zeros = np.zeros(n)
    for steps in (10**13, 2**64 - 1):
        with pytest.raises(aaria.ArgumentError, match="steps"):
            robot.simulate(zeros, zeros, zeros, steps)
    with pytest.raises(aaria.AariaError):
        robot.simulate(zeros, zeros, np.zeros((0, n)), 0)
    with pytest.raises(aaria.SimulationDiverged):  # not a singular model: the state blew up
        robot.simulate(zeros, zeros, np.full(n, 1e308), 100)
    spec = aaria.load_spec("aaria-reach-v0")
    spec["simulation"]["duration"] = 1e9
    with pytest.raises(aaria.SpecError) as err:
        aaria.AariaReachEnv(spec)
    assert err.value.path == "simulation.duration"


def test_hostile_numbers_and_texts_are_spec_errors() -> None:
    spec = aaria.load_spec("aaria-v0")
    spec["robot"]["joints"][0]["a"] = {"uniform": [-1e308, 1e308]}
    with pytest.raises(aaria.SpecError) as err:
        aaria.check_spec(spec)
    assert err.value.path.endswith("uniform")
    robot = aaria.Robot.sample(str(aaria.spec_path("aaria-v0")), seed=2).to_json()
    with pytest.raises(aaria.SpecError):
        aaria.Robot.from_json(robot + " trailing")
    with pytest.raises(aaria.SpecError):
        aaria.check_spec(json.dumps(aaria.load_spec("aaria-v0")) + "}")


@pytest.mark.parametrize("bad", [np.array([1 + 2j, 0, 0]), np.array(["a", "b", "c"]), [object(), 1, 2]])
def test_arrays_that_are_not_real_numbers_are_shape_errors(bad: Any) -> None:
    spec = {"joints": [{"type": "revolute", "a": 0.3, "mass": 1.0, "inertia": [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.01]]}] * 3}
    robot = aaria.Robot.sample(spec, seed=0)
    with pytest.raises(aaria.ShapeError):
        robot.forward_dynamics(bad, np.zeros(3), np.zeros(3))


def test_huge_finite_inputs_and_batch_sizes_are_errors() -> None:
    robot = aaria.Robot.sample(str(aaria.spec_path("aaria-v0")), seed=4)
    n = robot.dof
    huge = np.full(n, 1e300)
    with pytest.raises(aaria.NonFiniteError, match="too large"):
        robot.forward_dynamics(np.zeros(n), huge, np.zeros(n))
    with pytest.raises(aaria.NonFiniteError, match="too large"):
        robot.forward_dynamics(np.zeros((8, n)), np.tile(huge, (8, 1)), np.zeros((8, n)))
    assert np.isfinite(robot.forward_dynamics(np.zeros(n), np.ones(n), np.zeros(n))).all()
    with pytest.raises(aaria.ArgumentError, match="num_envs"):
        aaria.AariaVectorEnv(10**12, "aaria-reach-v0")


def test_envs_step_only_after_reset_and_not_after_close() -> None:
    for env in (aaria.AariaReachEnv(), aaria.AariaVectorEnv(2, "aaria-reach-v0")):
        action = np.zeros(env.action_space.shape, np.float32)
        with pytest.raises(aaria.ArgumentError, match="reset"):
            env.step(action)
        env.reset(seed=1)
        env.step(action)
        env.close()
        with pytest.raises(aaria.ArgumentError, match="reset"):
            env.step(action)


def test_a_full_disk_while_writing_shards_is_a_dataset_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def full_disk(file: Any, **arrays: Any) -> None:
        file.write(b"PK half a shard")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np, "savez", full_disk)
    with pytest.raises(aaria.DatasetError, match="resume"):
        datasets.generate(short_swing(), 2, tmp_path / "d", progress=False)
    assert list((tmp_path / "d" / "shards").iterdir()) == [], "no half-written shard"
    assert not list((tmp_path / "d").glob(".*.tmp")), "no temporary array left behind"


def test_a_finished_dataset_is_returned_without_writing_to_it(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """So that a read-only copy of a finished dataset can be "generated" (found) again."""
    import aaria.datasets.generation as generation

    out = datasets.generate(short_swing(), 2, tmp_path / "ds", progress=False)
    before = digest(out)

    def no_writes(path: Path) -> Any:
        raise AssertionError(f"took the write lock of the finished dataset {path}")

    monkeypatch.setattr(generation, "locked", no_writes)
    assert datasets.generate(short_swing(), 2, out, progress=False) == out
    assert digest(out) == before
    with pytest.raises(AssertionError, match="write lock"):
        datasets.generate(short_swing(), 3, tmp_path / "other", progress=False)


def test_substeps_are_bounded_so_every_call_stays_stoppable() -> None:
    """One control step may take at most 10 000 physics steps (tens of ms): a call that looks at
    Ctrl-C between control steps answers it promptly, and a huge `substeps` is refused."""
    robot = aaria.Robot.sample("aaria-v0", seed=0)
    zeros = np.zeros(robot.dof)
    with pytest.raises(aaria.ArgumentError, match="substeps"):
        robot.simulate(zeros, zeros, zeros, 1, substeps=3 * 10**8)
    spec = aaria.load_spec("aaria-v0")
    spec["simulation"]["substeps"] = 10**9
    with pytest.raises(aaria.SpecError) as info:
        aaria.check_spec(spec)
    assert info.value.path == "simulation.substeps"
    spec["simulation"].update(substeps=10_000, dt=1e-4)  # a 1 s control step: the most allowed
    aaria.check_spec(spec)


def _sampled() -> aaria.Robot:
    return aaria.Robot.sample("aaria-v0", seed=0)


UNTYPED_BEFORE = {
    "seed -1": lambda: aaria.Robot.sample("aaria-v0", seed=-1),
    "seed 2.5": lambda: aaria.Robot.sample("aaria-v0", seed=2.5),
    "seed True": lambda: aaria.Robot.sample("aaria-v0", seed=True),
    "seed 2**63": lambda: aaria.Robot.sample("aaria-v0", seed=2**63),
    "Imu seed -1": lambda: aaria.Imu(seed=-1),
    "Imu sensor text": lambda: aaria.Imu(sensor="0"),
    "imu_mounts seed 1.5": lambda: _sampled().imu_mounts(seed=1.5),
    "simulate steps -1": lambda: _sampled().simulate(np.zeros(5), np.zeros(5), np.zeros(5), -1),
    "check_spec bytes": lambda: aaria.check_spec(b"{}"),
    "make with bad JSON": lambda: gym.make("Aaria-v1", spec="{bad"),
    "observation 0.0": lambda: gym.make("Aaria-v1", observation=0.0),
    "make_vec None": lambda: gym.make_vec("Aaria-v1", None),
    "make_vec -1": lambda: gym.make_vec("Aaria-v1", -1),
    "make_vec 2.5": lambda: gym.make_vec("Aaria-v1", 2.5),
    "make_vec '2'": lambda: gym.make_vec("Aaria-v1", "2"),
    "make_vec True": lambda: gym.make_vec("Aaria-v1", True),
    "reset options 1.5": lambda: gym.make("Aaria-v1").reset(options=1.5),
    "reset q text": lambda: gym.make("AariaReach-v0").reset(options={"q": "abc"}),
    "env seed 2**63": lambda: gym.make("Aaria-v1").reset(seed=2**63),
    "from_urdf tip=5": lambda: aaria.Robot.from_urdf("<robot name='r'><link name='a'/></robot>", tip=5),
    "load None": lambda: aaria.datasets.load(None),
    "ideal_imu mounts list": lambda: _sampled().ideal_imu(np.zeros(5), np.zeros(5), np.zeros(5), [1, 2, 3]),
    "measure episode 100": lambda: _noisy_dataset().measure(100),
    "measure episode 1.0": lambda: _noisy_dataset().measure(1.0),
    "measure float noise seeds": lambda: _noisy_dataset().measure(0, noise_seeds=[1.5]),
    "measure negative noise seed": lambda: _noisy_dataset().measure(0, noise_seeds=[-1]),
    "step_labels 'no'": lambda: gym.make("Aaria-v1", step_labels="no"),
    "render_frames 1": lambda: gym.make("Aaria-v1", render_frames=1),
    "teleop rate text": lambda: teleop.Teleop(rate="1"),
    "teleop rates text": lambda: teleop.Teleop().step("abc"),
}


@pytest.fixture(scope="module", autouse=True)
def _noisy_dataset_home(tmp_path_factory: pytest.TempPathFactory) -> None:
    global _NOISY_HOME
    _NOISY_HOME = tmp_path_factory.mktemp("noisy") / "ds"


_NOISY_HOME: Path | None = None


def _noisy_dataset() -> datasets.Dataset:
    """A two-episode dataset with sensor noise (made once per module)."""
    assert _NOISY_HOME is not None
    if not _NOISY_HOME.exists():
        datasets.generate({**short_swing(), "sensing": {"encoder_noise": 1e-4}}, 2, _NOISY_HOME, progress=False)
    return datasets.load(_NOISY_HOME)


@pytest.mark.parametrize("call", UNTYPED_BEFORE.values(), ids=UNTYPED_BEFORE.keys())
def test_wrong_types_and_ranges_are_typed_errors_naming_the_argument(call: Any) -> None:
    """Arguments of the wrong type or out of range (no coercion of a float, a bool or text where
    an integer is meant; seeds 63-bit everywhere) raise an AariaError, never TypeError,
    OverflowError or a parser's own exception."""
    with pytest.raises(aaria.AariaError):
        call()


def test_a_range_that_reaches_a_non_physical_value_is_refused_before_any_episode(tmp_path: Path) -> None:
    """check_spec and generate check every range at both ends (not one draw): a density range
    reaching below zero is refused at its path, and so is an excitation peak no actuator has
    (1e308 would make every record infinite)."""
    spec = aaria.load_spec("aaria-v0")
    spec["robot"]["joints"][0]["link"]["density"] = {"uniform": [-1, 8000]}  # a draw is rarely < 0
    with pytest.raises(aaria.SpecError) as info:
        aaria.check_spec(spec)
    assert info.value.path == "robot.joints[0].link.density" and "low end" in str(info.value), info.value
    with pytest.raises(aaria.SpecError):
        datasets.generate(spec, 300, tmp_path / "d", progress=False)
    assert not (tmp_path / "d").exists()
    swing = short_swing()
    swing["excitation"]["copies"][0]["joints"]["peak"] = 1e308
    with pytest.raises(aaria.SpecError, match="peak"):
        datasets.generate(swing, 2, tmp_path / "e", progress=False)
