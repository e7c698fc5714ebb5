"""Fault injection: a dataset run killed outright (SIGKILL, no cleanup of any kind) at
nine moments of its life resumes to the bytes of a run never killed; Ctrl-C stops long native
calls at once; a file-size limit (a disk that fills) is a DatasetError that leaves nothing half
written; no Rust panic crosses into Python as anything but an ``aaria.InternalError``."""

from __future__ import annotations

import hashlib
import json
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import aaria
from aaria import _core, datasets
from aaria.datasets.format import is_dataset


def noisy_swing(duration: float = 0.5) -> dict[str, Any]:
    """A short thesis swing with encoder noise, so a dataset has both data.npy and clean.npy."""
    spec = aaria.load_spec("thesis-swing")
    spec["simulation"]["duration"] = duration
    spec["sensing"] = {"encoder_noise": 1e-4}
    return spec


def digest(path: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(path.iterdir()) if p.is_file() and p.name != ".aaria.lock"}


# A run of 6 episodes in shards of 2 that kills itself with SIGKILL at the `nth` occurrence of
# `where`: "compute" (a shard begun), "shard" / "record" (half of a shard file / of its record
# written, not renamed), "add" (a shard stored, not joined), "data.npy" (data.npy renamed into
# place, clean.npy not), "labels.npz" / "robots.jsonl" / "manifest.json" (half written), "rmtree"
# (the dataset marked complete, its shards not yet removed).
KILLER = r"""
import io, os, shutil, signal, sys
from pathlib import Path
import aaria.datasets as ds
import aaria.datasets.generation as g

spec, out, where, nth = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
seen = {"n": 0}

def hit(name):
    if name == where:
        seen["n"] += 1
        return seen["n"] == nth
    return False

def die():
    os.kill(os.getpid(), signal.SIGKILL)

real_compute, real_atomic, real_add = ds.compute_shard, g.atomic_write, g._Joiner.add
real_replace, real_rmtree = os.replace, shutil.rmtree

def compute(*args, **kwargs):
    if hit("compute"):
        die()
    return real_compute(*args, **kwargs)

def atomic(path, write, mode="wb"):
    in_shards = path.parent.name == "shards"
    name = ("shard" if path.suffix == ".npz" else "record") if in_shards else path.name
    if not hit(name):
        return real_atomic(path, write, mode)
    def half(file):
        buffer = io.BytesIO() if "b" in mode else io.StringIO()
        write(buffer)
        data = buffer.getvalue()
        file.write(data[: len(data) // 2])
        file.flush()
        os.fsync(file.fileno())
        die()
    return real_atomic(path, half, mode)

def add(self, *args):
    if hit("add"):
        die()
    return real_add(self, *args)

def replace(src, dst, *args, **kwargs):
    real_replace(src, dst, *args, **kwargs)
    if Path(dst).name == "data.npy" and hit("data.npy"):
        die()

def rmtree(path, *args, **kwargs):
    if Path(path).name == "shards" and hit("rmtree"):
        die()
    return real_rmtree(path, *args, **kwargs)

ds.compute_shard, g.atomic_write, g._Joiner.add = compute, atomic, add
os.replace, shutil.rmtree = replace, rmtree
ds.generate(spec, 6, out, seed=3, shard_episodes=2, progress=False)
print("finished without being killed")
"""

MOMENTS = [
    ("compute", 3),
    ("shard", 2),
    ("record", 2),
    ("add", 3),
    ("data.npy", 1),
    ("labels.npz", 1),
    ("robots.jsonl", 1),
    ("manifest.json", 2),
    ("rmtree", 1),
]


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, str]]:
    root = tmp_path_factory.mktemp("faults")
    spec = root / "spec.json"
    spec.write_text(json.dumps(noisy_swing()))
    whole = datasets.generate(str(spec), 6, root / "whole", seed=3, shard_episodes=2, progress=False)
    return spec, digest(whole)


@pytest.mark.parametrize(("where", "nth"), MOMENTS, ids=[f"{w}-{n}" for w, n in MOMENTS])
def test_a_run_killed_outright_resumes_to_the_same_bytes(tmp_path: Path, reference: tuple[Path, dict[str, str]], where: str, nth: int) -> None:
    spec, expected = reference
    out = tmp_path / "killed"
    run = subprocess.run([sys.executable, "-c", KILLER, str(spec), str(out), where, str(nth)], capture_output=True, text=True, timeout=120)
    assert run.returncode == -signal.SIGKILL, f"the run was not killed at {where} #{nth}: {run.stdout} {run.stderr}"
    datasets.generate(str(spec), 6, out, seed=3, shard_episodes=2, progress=False)
    assert digest(out) == expected
    assert not list(out.rglob("*.tmp")) and not (out / "shards").exists(), "nothing of the killed run is left"
    assert len(datasets.load(out)) == 6


# --- Ctrl-C ---------------------------------------------------------------------------------

SIMULATE_FOREVER = """
import numpy as np, aaria
robot = aaria.Robot.sample(aaria.load_spec("aaria-v0")["robot"], seed=1)
zeros = np.zeros(robot.dof)
print("ready", flush=True)
robot.simulate(zeros, zeros, zeros, steps=10**5, substeps=10**4)
"""


def interrupt_after(args: list[str], delay: float) -> tuple[subprocess.CompletedProcess[str], float]:
    """Starts `args`, sends SIGINT `delay` s after it prints a line, and returns the finished
    process with the seconds it took to end after the signal."""
    process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert process.stdout is not None
    process.stdout.readline()
    time.sleep(delay)
    sent = time.perf_counter()
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    return subprocess.CompletedProcess(args, process.returncode, out, err), time.perf_counter() - sent


def test_ctrl_c_stops_a_long_simulation() -> None:
    # 10^9 RK4 steps would take over an hour.
    done, seconds = interrupt_after([sys.executable, "-c", SIMULATE_FOREVER], 0.5)
    assert "KeyboardInterrupt" in done.stderr
    assert seconds < 5.0, f"the simulation went on for {seconds:.1f} s after Ctrl-C"


def test_ctrl_c_stops_dataset_generation_leaving_a_run_to_resume(tmp_path: Path) -> None:
    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps(noisy_swing(duration=20.0)))
    out = tmp_path / "ds"
    # One shard of 2 000 episodes of 20 s: one native call of a minute or more on two cores.
    # "ready" once imported: a Ctrl-C during the imports (slow when the other test worker loads
    # both cores) would test nothing of the generation.
    command = [sys.executable, "-u", "-c", "import sys; from aaria.cli import main; print('ready', flush=True); sys.exit(main(sys.argv[1:]))"]
    args = [*command, "generate", str(spec), "--episodes", "2000", "--shard-episodes", "2000", "--out", str(out), "--quiet"]
    done, seconds = interrupt_after(args, 1.5)
    assert done.returncode == 130 and "interrupted (run the same command again to resume)" in done.stderr, done.stderr
    assert seconds < 5.0, f"generation went on for {seconds:.1f} s after Ctrl-C"
    assert not list(out.rglob("*.tmp")), "nothing half written is left"
    assert is_dataset(out) and json.loads((out / "manifest.json").read_text())["status"] == "incomplete"


def interrupted_within(call: Any, after: float) -> float:
    """Runs `call` with a SIGALRM `after` s in whose handler KeyboardInterrupt is raised (as
    Python's own for SIGINT); returns the seconds the call went on after the signal, failing the
    test if the call ended normally."""

    def raise_interrupt(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGALRM, raise_interrupt)
    start = time.perf_counter()
    try:
        signal.setitimer(signal.ITIMER_REAL, after)
        call()
        pytest.fail("the call ended before the interrupt stopped it")
    except KeyboardInterrupt:
        return time.perf_counter() - start - after
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _six_joint_robot() -> aaria.Robot:
    return next(r for r in (aaria.Robot.sample("aaria-v0", seed=s) for s in range(100)) if r.dof == 6)


def test_ctrl_c_stops_a_large_batched_call() -> None:
    """A batched call over a million rows (about a second of work, the mass matrices 288 MB)
    stops at the interrupt: the rows not begun are skipped."""
    robot = _six_joint_robot()
    q = np.random.default_rng(0).uniform(-1, 1, (1_000_000, 6))
    assert interrupted_within(lambda: robot.mass_matrix(q), 0.1) < 0.3


def test_ctrl_c_stops_a_large_urdf_import() -> None:
    """Importing a URDF of 25 000 links (7.6 MB, over a second in the XML parser) returns at the
    interrupt, without waiting for the parse."""
    from test_urdf import long_chain

    text = long_chain(25_000)
    assert interrupted_within(lambda: aaria.Robot.from_urdf(text), 0.2) < 0.3


def test_ctrl_c_stops_building_thousands_of_envs() -> None:
    """Building 8 192 envs of Aaria-v1 (about a second) stops at the interrupt."""
    assert interrupted_within(lambda: aaria.AariaVectorEnv(num_envs=8192, spec="aaria-v1"), 0.1) < 0.3


def test_ctrl_c_stops_measuring_many_records(tmp_path: Path) -> None:
    """Measuring 1 500 default records again (IMU noise on 72 million values, about half a
    second) stops at the interrupt: the episodes not begun are skipped."""
    from aaria._core import DatasetGenerator
    from aaria.datasets.format import join_labels

    data = datasets.load(datasets.generate("aaria-v0", 2, tmp_path / "ds", progress=False))
    clean = np.ascontiguousarray(np.tile(data.clean, (750, 1, 1)))
    ints = join_labels(data.manifest["labels"], {k: np.concatenate([v] * 750) for k, v in data.labels.items()}, len(clean))
    generator = DatasetGenerator(json.dumps(data.manifest["spec"]))
    assert interrupted_within(lambda: generator.measure(clean, ints), 0.05) < 0.2


# --- a disk that fills -----------------------------------------------------------------------

# Runs generate under a file-size limit (RLIMIT_FSIZE: a write past it fails with EFBIG, as one
# on a full disk fails with ENOSPC) and prints the class of the error it raised.
LIMITED = r"""
import resource, signal, sys
import aaria
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
limit = int(sys.argv[3])
resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
try:
    aaria.datasets.generate(sys.argv[1], 6, sys.argv[2], seed=3, shard_episodes=6, progress=False)
except aaria.AariaError as exc:
    print(type(exc).__name__, exc)
"""


@pytest.mark.parametrize("room", ["less than the arrays", "less than a shard"])
def test_a_disk_that_fills_is_a_dataset_error_and_leaves_nothing_half_written(tmp_path: Path, reference: tuple[Path, dict[str, str]], room: str) -> None:
    spec, expected = reference
    out = tmp_path / "full"
    plan = _core.DatasetGenerator(json.dumps(noisy_swing()))
    array_bytes = 6 * plan.samples * len(plan.channels) * 4
    # The shard holds data and clean of all six episodes: twice an array, plus labels.
    limit = array_bytes // 2 if room == "less than the arrays" else array_bytes + 4096
    run = subprocess.run([sys.executable, "-c", LIMITED, str(spec), str(out), str(limit)], capture_output=True, text=True, timeout=120)
    assert run.stdout.startswith("DatasetError"), run.stdout + run.stderr
    assert ("not enough room" if room == "less than the arrays" else "the whole shards written so far are kept") in run.stdout
    assert not list(out.rglob("*.tmp")) and not list((out / "shards").iterdir()), "nothing half written is left"
    datasets.generate(str(spec), 6, out, seed=3, shard_episodes=6, progress=False)  # room again: resume
    arrays = {name: value for name, value in digest(out).items() if name != "manifest.json"}
    assert arrays == {name: value for name, value in expected.items() if name != "manifest.json"}


# --- the panic net ---------------------------------------------------------------------------


@pytest.mark.parametrize("held_gil", [False, True])
def test_a_rust_panic_is_an_internal_error(held_gil: bool) -> None:
    with pytest.raises(aaria.InternalError, match=r"internal error .*\(a planted panic\).*report"):
        _core._panic_for_tests("a planted panic", held_gil)
    try:
        _core._panic_for_tests("a planted panic", held_gil)
    except Exception as exc:  # noqa: BLE001  (what user code writes: it must see the error)
        assert isinstance(exc, aaria.AariaError) and isinstance(exc, RuntimeError)
