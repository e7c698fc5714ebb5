"""``generate``: a dataset computed in shards (local cores or a Ray cluster), each written
atomically, joined into the dataset's arrays as they arrive, and resumed after an interruption."""

from __future__ import annotations

import errno
import importlib.metadata
import json
import os
import shutil
import sys
from collections.abc import Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from aaria._core import DatasetGenerator
from aaria._optional import require
from aaria.datasets.format import (
    FORMAT,
    atomic_write,
    check_writable_here,
    clear_dataset,
    label_layout,
    locked,
    read_manifest,
    sha256_of,
    shard_path,
    shard_ranges,
    shard_record_path,
    split_labels,
    temp_file,
    versions,
)
from aaria.errors import ArgumentError, DatasetError
from aaria.specs import spec_text

DEFAULT_SHARD_EPISODES = 1000
#: The most threads a run may ask for (each is a native thread of its own).
MAX_THREADS = 256


def dataset_plan(spec: dict[str, Any], gen: DatasetGenerator, episodes: int, seed: int, shard_episodes: int) -> dict[str, Any]:
    """The manifest of a dataset of `episodes` episodes of `spec` seeded `seed`, before any is made."""
    return {
        "format": FORMAT,
        "spec": spec,
        "seed": seed,
        "episodes": episodes,
        "shard_episodes": shard_episodes,
        "samples": gen.samples,
        "rate_hz": gen.rate_hz,
        "copies": gen.copies,
        "channels": [{"name": n, "unit": u} for n, u in gen.channels],
        "labels": label_layout(gen),
        "has_noise": gen.has_noise,
        "aaria": importlib.metadata.version("aaria"),
    }


def compute_shard(spec: str, seed: int, first: int, count: int, threads: int | None = None) -> dict[str, Any]:
    """Records and measures episodes ``first .. first + count``: the contents of one shard.
    Pure: the same arguments give the same arrays on any machine (the Ray backend runs this)."""
    gen = DatasetGenerator(spec)
    clean, ints, floats, robots = gen.generate(seed, first, count, threads)
    shard: dict[str, Any] = {"ints": ints, "floats": floats, "robots": np.array(robots)}
    if gen.has_noise:
        shard["clean"] = clean
        shard["data"] = gen.measure(clean, ints)
    else:
        shard["data"] = clean
    return shard


def _write_shard(path: Path, shard: dict[str, Any]) -> None:
    atomic_write(path, lambda f: np.savez(f, **shard))


def _prepare(out: Path, plan: dict[str, Any], overwrite: bool) -> None:
    """Creates `out` with its manifest, or checks that the one there is the same dataset. Only a
    directory that is new, empty or an Aaria dataset is written to; only an Aaria dataset is
    replaced (with `overwrite`)."""
    check_writable_here(out)
    manifest = out / "manifest.json"
    if manifest.exists() and not overwrite:
        if not _same_plan(read_manifest(out), plan):
            raise ArgumentError(f"{out}: holds another dataset (different spec, seed, episodes or shard size); pass overwrite=True (--overwrite) to replace it")
        return
    if overwrite:
        clear_dataset(out)
    try:
        (out / "shards").mkdir(parents=True, exist_ok=True)
        text = json.dumps({**plan, "status": "incomplete", "versions": versions()}, indent=1)
        atomic_write(manifest, lambda f: f.write(text), mode="w")
    except OSError as exc:
        raise DatasetError(f"{out}: cannot write the dataset there ({exc.strerror or exc})") from exc


Shard = tuple[int, int, dict[str, Any]]


def _shard_function() -> Any:
    """``aaria.datasets.compute_shard`` as the package holds it when a run starts (looked up
    there, not bound here, so that a replaced one — a test's fault injection, a user's
    instrumentation — is the one the backends call)."""
    import aaria.datasets

    return aaria.datasets.compute_shard


def _run_local(spec: str, seed: int, todo: list[tuple[int, int, int]], threads: int | None) -> Iterator[Shard]:
    for index, first, count in todo:
        yield index, first, _shard_function()(spec, seed, first, count, threads)


def _run_ray(spec: str, seed: int, todo: list[tuple[int, int, int]], threads: int | None) -> Iterator[Shard]:
    ray = require("ray", "backend 'ray'")
    if not ray.is_initialized():
        ray.init()
    remote = ray.remote(_shard_function())
    pending = {remote.remote(spec, seed, first, count, threads): (index, first) for index, first, count in todo}
    try:
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            index, first = pending.pop(done[0])
            yield index, first, ray.get(done[0])
    finally:
        for ref in pending:  # after a failure or an interrupt: stop the rest of the work
            ray.cancel(ref)


BACKENDS = {"local": _run_local, "ray": _run_ray}


class _Joiner:
    """The dataset's big arrays, filled shard by shard as shards arrive (in temporary files that
    are renamed into place only when complete), so joining costs no second pass."""

    def __init__(self, out: Path, plan: dict[str, Any]) -> None:
        self.out, self.plan = out, plan
        self.names = ["data", "clean"] if plan["has_noise"] else ["data"]
        shape = (plan["episodes"], plan["samples"], len(plan["channels"]))
        self.tmp: dict[str, str] = {}
        self.arrays: dict[str, Any] = {}
        self.joined: set[int] = set()
        try:
            for name in self.names:
                fd, tmp = temp_file(out, f".{name}.npy.")
                os.close(fd)
                self.tmp[name] = tmp
                self.arrays[name] = np.lib.format.open_memmap(tmp, mode="w+", dtype=np.float32, shape=shape)
                self._reserve(tmp)
        except OSError as exc:
            self.discard()
            megabytes = len(self.names) * np.prod(shape, dtype=np.float64) * 4 / 1e6
            raise DatasetError(f"{out}: not enough room on its disk for the dataset's {megabytes:.0f} MB arrays ({exc.strerror or exc})") from exc

    @staticmethod
    def _reserve(tmp: str) -> None:
        """Allocates the whole (sparse) array file on disk now: a disk too small is then an error
        before any work, not a SIGBUS of the memory map halfway through."""
        if not hasattr(os, "posix_fallocate"):
            return
        try:
            with open(tmp, "r+b") as file:
                os.posix_fallocate(file.fileno(), 0, os.path.getsize(tmp))
        except OSError as exc:
            if exc.errno not in (errno.EOPNOTSUPP, errno.ENOSYS, errno.EINVAL):
                raise
            # a file system that cannot reserve: the memory map fills it as before

    def add(self, index: int, first: int, shard: dict[str, Any]) -> None:
        for name in self.names:
            self.arrays[name][first : first + len(shard[name])] = shard[name]
        self.joined.add(index)

    def finish(self) -> None:
        """Fills in the shards of earlier runs, then renames the arrays into place."""
        for index, (first, _) in enumerate(shard_ranges(self.plan["episodes"], self.plan["shard_episodes"])):
            if index not in self.joined:
                with np.load(shard_path(self.out, index)) as shard:
                    self.add(index, first, {name: shard[name] for name in self.names})
        for name in self.names:
            self.arrays[name].flush()
        self.arrays.clear()
        for name, tmp in self.tmp.items():
            os.replace(tmp, self.out / f"{name}.npy")
        self.tmp.clear()

    def discard(self) -> None:
        self.arrays.clear()
        for tmp in self.tmp.values():
            Path(tmp).unlink(missing_ok=True)


def _shard_record(plan: dict[str, Any], index: int, first: int, count: int) -> dict[str, Any]:
    """What shard `index` must be: its episode range, rows and the seeds of its episodes (the
    dataset's seed + episode index, the same rule the generator draws by)."""
    seed = plan["seed"]
    return {"shard": index, "episodes": [first, first + count], "rows": count, "seed": seed, "episode_seeds": [seed + first, seed + first + count - 1]}


def _store(out: Path, plan: dict[str, Any], joiner: _Joiner, item: Shard) -> int:
    """Writes shard `item` and then its record (with the shard file's checksum), and joins it."""
    index, first, shard = item
    count = len(shard["data"])
    path = shard_path(out, index)
    _write_shard(path, {**shard, "first": np.int64(first)})
    record = {**_shard_record(plan, index, first, count), "sha256": sha256_of(path)}
    atomic_write(shard_record_path(out, index), lambda f: f.write(json.dumps(record)), mode="w")
    joiner.add(index, first, shard)
    return count


def _shard_problem(out: Path, plan: dict[str, Any], index: int, first: int, count: int) -> str | None:
    """Why the shard file of shard `index` is not the whole shard of episodes `first .. first +
    count` (None when it is): no record (a run killed while writing it), a record of another
    shard, range, row count or seed, or a checksum that does not match (truncated, bit-flipped or
    replaced). A file with this shard's record and checksum is the one written for it, whole."""
    try:
        record = json.loads(shard_record_path(out, index).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return "it has no readable record (a run stopped while writing it)"
    expected = _shard_record(plan, index, first, count)
    if not isinstance(record, dict) or {k: record.get(k) for k in expected} != expected:
        return f"its record is not of shard {index} (episodes {first}..{first + count}, seed {plan['seed']})"
    if record.get("sha256") != sha256_of(shard_path(out, index)):
        return "its checksum does not match its record (truncated, corrupted or replaced)"
    return _contents_problem(shard_path(out, index), plan, first, count)


def _contents_problem(path: Path, plan: dict[str, Any], first: int, count: int) -> str | None:
    """Why the shard file at `path` does not hold episodes `first .. first + count` of `plan`
    by what it stores itself (its first episode and every episode's seed), whatever its record
    says: a shard copied from another run with a rewritten checksum is caught here."""
    seed_at = next(lab["offset"] for lab in plan["labels"] if lab["name"] == "seed")
    try:
        with np.load(path) as shard:
            stored_first, ints = int(shard["first"]), shard["ints"]
    except (OSError, ValueError, KeyError):
        return "it cannot be read as a shard"
    seeds = plan["seed"] + first + np.arange(count)
    if stored_first != first or ints.shape[0] != count or not np.array_equal(ints[:, seed_at], seeds):
        return f"it holds other episodes than {first}..{first + count} of seed {plan['seed']} (copied from another run?)"
    return None


def _shards_to_compute(out: Path, plan: dict[str, Any]) -> list[tuple[int, int, int]]:
    """The shards still to compute: missing ones, and any file that is not the whole shard it
    should be (deleted, with a message saying which and why, and computed again)."""
    todo = []
    for index, (first, count) in enumerate(shard_ranges(plan["episodes"], plan["shard_episodes"])):
        path = shard_path(out, index)
        if path.exists() and (problem := _shard_problem(out, plan, index, first, count)):
            sys.stderr.write(f"aaria: {path}: {problem}; computing shard {index} again\n")
            path.unlink()
        if not path.exists():
            shard_record_path(out, index).unlink(missing_ok=True)
            todo.append((index, first, count))
    return todo


def _finalise(out: Path, plan: dict[str, Any], joiner: _Joiner) -> None:
    """Completes data.npy (and clean.npy), writes labels.npz and robots.jsonl from the shards,
    marks the manifest complete and removes the shards."""
    joiner.finish()
    int_parts, float_parts, robots = [], [], []
    for index in range(len(shard_ranges(plan["episodes"], plan["shard_episodes"]))):
        with np.load(shard_path(out, index)) as shard:
            int_parts.append(shard["ints"])
            float_parts.append(shard["floats"])
            robots.extend(str(r) for r in shard["robots"])
    ints, floats = np.concatenate(int_parts), np.concatenate(float_parts)
    labels = split_labels(plan["labels"], ints, floats)
    atomic_write(out / "labels.npz", lambda f: np.savez(f, **labels))
    atomic_write(out / "robots.jsonl", lambda f: f.write("".join(r + "\n" for r in robots)), mode="w")
    manifest = complete_manifest(plan, labels)
    atomic_write(out / "manifest.json", lambda f: f.write(json.dumps(manifest, indent=1)), mode="w")
    shutil.rmtree(out / "shards")


def is_integer(value: Any) -> bool:
    """A Python or numpy integer, not a bool (True is no episode count or seed)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def complete_manifest(plan: dict[str, Any], labels: dict[str, Any]) -> dict[str, Any]:
    """The manifest of a finished dataset: its plan, marked complete, with the versions that made
    it and every episode's noise seed."""
    return {**plan, "status": "complete", "versions": versions(), "noise_seeds": labels["noise_seed"].tolist()}


def check_threads(threads: Any) -> None:
    """`threads`: None (every core) or an integer from 1 to :data:`MAX_THREADS`."""
    if threads is not None and (not is_integer(threads) or not 1 <= threads <= MAX_THREADS):
        raise ArgumentError(f"threads: must be an integer from 1 to {MAX_THREADS} (or None for all cores), got {threads!r}")


def generate(
    spec: str | Path | dict[str, Any],
    episodes: int,
    out: str | Path,
    seed: int = 0,
    *,
    shard_episodes: int = DEFAULT_SHARD_EPISODES,
    backend: str = "local",
    threads: int | None = None,
    overwrite: bool = False,
    progress: bool = True,
    robot: Any = None,
) -> Path:
    """Generates (or resumes) the dataset of `episodes` episodes of `spec` (a shipped spec name,
    a path or a dict) seeded `seed` into the directory `out`, and returns its path. `robot`
    replaces the spec's robot as for the environments: a preset name, an ``aaria.Robot``, or
    ``{"preset": name, "randomise": {...}}`` (docs/urdf.md).

    Shards of `shard_episodes` episodes are computed on all cores (`threads` to choose), or as
    tasks of a Ray cluster with ``backend="ray"`` (the output is the same). A directory that holds
    a partial run of the same dataset is resumed; one that holds another dataset is an error
    unless `overwrite`.
    """
    if not is_integer(episodes) or episodes < 1:
        raise ArgumentError(f"episodes: must be an integer >= 1, got {episodes!r}")
    if not is_integer(shard_episodes) or shard_episodes < 1:
        raise ArgumentError(f"shard_episodes: must be an integer >= 1, got {shard_episodes!r}")
    if not is_integer(seed) or not 0 <= seed < 2**63:
        raise ArgumentError(f"seed: must be an integer in [0, 2**63), got {seed!r}")
    if backend not in BACKENDS:
        raise ArgumentError(f"backend: must be one of {sorted(BACKENDS)}, got {backend!r}")
    check_threads(threads)
    if not isinstance(out, (str, os.PathLike)) or str(out) == "":
        raise ArgumentError(f"out: must name a directory (str or path), got {out!r}")
    text = spec_text(spec, robot=robot)
    gen = DatasetGenerator(text)
    out = Path(out)
    plan = dataset_plan(json.loads(text), gen, int(episodes), int(seed), int(shard_episodes))
    check_writable_here(out)
    if not overwrite and _is_complete(out, plan):
        if (out / "shards").is_dir():  # a run killed after marking it complete, before tidying
            with locked(out):
                shutil.rmtree(out / "shards", ignore_errors=True)
        return out  # nothing to write: a read-only copy of a finished dataset is fine
    with locked(out):
        _prepare(out, plan, overwrite)
        if read_manifest(out)["status"] != "complete":
            _run(out, plan, text, backend, threads, progress)
    return out


def _is_complete(out: Path, plan: dict[str, Any]) -> bool:
    """True when `out` holds this very dataset, complete."""
    if not (out / "manifest.json").is_file():
        return False
    old = read_manifest(out)
    return old.get("status") == "complete" and _same_plan(old, plan)


def _same_plan(manifest: dict[str, Any], plan: dict[str, Any]) -> bool:
    """True when `manifest` is of the dataset `plan` describes (spec, seed, episodes, shards, ...)."""
    return {k: manifest.get(k) for k in plan} == plan


def _run(out: Path, plan: dict[str, Any], text: str, backend: str, threads: int | None, progress: bool) -> None:
    """Computes the missing shards of the dataset `out` and joins them into its files."""
    from tqdm import tqdm

    for stale in [*out.glob(".*.tmp"), *(out / "shards").glob(".*.tmp")]:  # our own, from a run killed outright
        stale.unlink()
    todo = _shards_to_compute(out, plan)
    done = plan["episodes"] - sum(count for *_, count in todo)
    joiner = _Joiner(out, plan)
    try:
        # Shard i is written (and joined) on a second thread while shard i + 1 is computed.
        with (
            ThreadPoolExecutor(max_workers=1) as writer,
            tqdm(total=plan["episodes"], initial=done, unit="episode", disable=not progress, desc=out.name) as bar,
        ):
            pending: Future[int] | None = None
            for item in BACKENDS[backend](text, plan["seed"], todo, threads):
                if pending is not None:
                    bar.update(pending.result())
                pending = writer.submit(_store, out, plan, joiner, item)
            if pending is not None:
                bar.update(pending.result())
        _finalise(out, plan, joiner)
    except OSError as exc:
        if isinstance(exc, DatasetError):
            raise
        message = f"{out}: writing the dataset failed ({exc.strerror or exc}); the whole shards written so far are kept: free space, then run the same command again to resume"
        raise DatasetError(message) from exc
    finally:
        joiner.discard()
