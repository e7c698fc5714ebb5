"""Synthetic datasets: ``generate`` writes a dataset directory, ``load`` opens one.

A dataset directory holds, once complete::

    manifest.json   spec, seed, versions, channels with units, labels, per-episode noise seeds
    data.npy        float32 (episodes, T, channels): what the sensors measured
    clean.npy       float32 (episodes, T, channels): the exact signals (only when there is noise)
    labels.npz      name -> array with a leading episode axis (DH table, masses, lengths, ...)
    robots.jsonl    each episode's robot as concrete robot JSON, one per line

While it is being made, finished shards wait in ``shards/``; each is written to a temporary
file and renamed, so a killed run leaves only whole shards, and running the same command again
resumes where it stopped. Episode ``i`` of a dataset seeded ``s`` is the robot of seed ``s + i``:
the bytes do not depend on the number of threads, the shard size, or the backend.
"""

from __future__ import annotations

import importlib.metadata
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from aaria._core import DatasetGenerator
from aaria._optional import require
from aaria.errors import ArgumentError, DatasetError
from aaria.specs import spec_text

FORMAT = 1
DEFAULT_SHARD_EPISODES = 1000

__all__ = ["Dataset", "generate", "load", "DEFAULT_SHARD_EPISODES"]


def _file_mode() -> int:
    """The mode a new file gets by the user's umask (0o644 under the usual 022): temporary files
    are made 0o600, which would leave a dataset unreadable to the user's group and others."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _temp_file(directory: Path, prefix: str) -> tuple[int, str]:
    """A new hidden temporary file in `directory` with the user's normal permissions."""
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=prefix, suffix=".tmp")
    os.fchmod(fd, _file_mode())
    return fd, tmp


def _atomic_write(path: Path, write: Callable[[Any], None], mode: str = "wb") -> None:
    """Writes through a temporary file in the same directory, flushed and renamed over `path`."""
    fd, tmp = _temp_file(path.parent, f".{path.name}.")
    try:
        with os.fdopen(fd, mode) as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _versions() -> dict[str, str]:
    return {"aaria": importlib.metadata.version("aaria"), "numpy": np.__version__, "format": str(FORMAT)}


def _layout(gen: DatasetGenerator) -> list[dict[str, Any]]:
    return [
        {"name": name, "shape": shape, "dtype": "int64" if kind == "int" else "float64", "unit": unit, "offset": offset}
        for name, shape, kind, unit, offset in gen.labels
    ]


def _plan(spec: dict[str, Any], gen: DatasetGenerator, episodes: int, seed: int, shard_episodes: int) -> dict[str, Any]:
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
        "labels": _layout(gen),
        "has_noise": gen.has_noise,
        "aaria": importlib.metadata.version("aaria"),
    }


def _shards(episodes: int, size: int) -> list[tuple[int, int]]:
    return [(start, min(size, episodes - start)) for start in range(0, episodes, size)]


def _shard_path(out: Path, index: int) -> Path:
    return out / "shards" / f"shard-{index:06d}.npz"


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
    _atomic_write(path, lambda f: np.savez(f, **shard))


def _prepare(out: Path, plan: dict[str, Any], overwrite: bool) -> None:
    """Creates `out` with its manifest, or checks that the one there is the same dataset."""
    manifest = out / "manifest.json"
    if manifest.exists() and not overwrite:
        old = json.loads(manifest.read_text())
        same = {k: old.get(k) for k in plan} == plan
        if not same:
            raise ArgumentError(f"{out}: holds another dataset (different spec, seed, episodes or shard size); pass overwrite=True (--overwrite) to replace it")
        return
    if overwrite and out.exists():
        shutil.rmtree(out)
    try:
        (out / "shards").mkdir(parents=True, exist_ok=True)
        text = json.dumps({**plan, "status": "incomplete", "versions": _versions()}, indent=1)
        _atomic_write(manifest, lambda f: f.write(text), mode="w")
    except OSError as exc:
        raise DatasetError(f"{out}: cannot write the dataset there ({exc.strerror or exc})") from exc


Shard = tuple[int, int, dict[str, Any]]


def _run_local(spec: str, seed: int, todo: list[tuple[int, int, int]], threads: int | None) -> Iterator[Shard]:
    for index, first, count in todo:
        yield index, first, compute_shard(spec, seed, first, count, threads)


def _run_ray(spec: str, seed: int, todo: list[tuple[int, int, int]], threads: int | None) -> Iterator[Shard]:
    ray = require("ray", "backend 'ray'")
    if not ray.is_initialized():
        ray.init()
    remote = ray.remote(compute_shard)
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
        for name in self.names:
            fd, tmp = _temp_file(out, f".{name}.npy.")
            os.close(fd)
            self.tmp[name] = tmp
            self.arrays[name] = np.lib.format.open_memmap(tmp, mode="w+", dtype=np.float32, shape=shape)
        self.joined: set[int] = set()

    def add(self, index: int, first: int, shard: dict[str, Any]) -> None:
        for name in self.names:
            self.arrays[name][first : first + len(shard[name])] = shard[name]
        self.joined.add(index)

    def finish(self) -> None:
        """Fills in the shards of earlier runs, then renames the arrays into place."""
        for index, (first, _) in enumerate(_shards(self.plan["episodes"], self.plan["shard_episodes"])):
            if index not in self.joined:
                with np.load(_shard_path(self.out, index)) as shard:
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


def _store(out: Path, joiner: _Joiner, item: Shard) -> int:
    index, first, shard = item
    _write_shard(_shard_path(out, index), shard)
    joiner.add(index, first, shard)
    return len(shard["data"])


def _finalise(out: Path, plan: dict[str, Any], joiner: _Joiner) -> None:
    """Completes data.npy (and clean.npy), writes labels.npz and robots.jsonl from the shards,
    marks the manifest complete and removes the shards."""
    joiner.finish()
    int_parts, float_parts, robots = [], [], []
    for index in range(len(_shards(plan["episodes"], plan["shard_episodes"]))):
        with np.load(_shard_path(out, index)) as shard:
            int_parts.append(shard["ints"])
            float_parts.append(shard["floats"])
            robots.extend(str(r) for r in shard["robots"])
    ints, floats = np.concatenate(int_parts), np.concatenate(float_parts)
    labels = _split_labels(plan["labels"], ints, floats)
    _atomic_write(out / "labels.npz", lambda f: np.savez(f, **labels))
    _atomic_write(out / "robots.jsonl", lambda f: f.write("".join(r + "\n" for r in robots)), mode="w")
    manifest = {**plan, "status": "complete", "versions": _versions(), "noise_seeds": labels["noise_seed"].tolist()}
    _atomic_write(out / "manifest.json", lambda f: f.write(json.dumps(manifest, indent=1)), mode="w")
    shutil.rmtree(out / "shards")


def _split_labels(layout: list[dict[str, Any]], ints: np.ndarray, floats: np.ndarray) -> dict[str, np.ndarray]:
    labels = {}
    for entry in layout:
        source = ints if entry["dtype"] == "int64" else floats
        size = int(np.prod(entry["shape"], dtype=np.int64))
        values = source[:, entry["offset"] : entry["offset"] + size]
        labels[entry["name"]] = values.reshape((len(source), *entry["shape"])).copy()
    return labels


def _join_labels(layout: list[dict[str, Any]], labels: dict[str, np.ndarray], n: int) -> np.ndarray:
    """The int label matrix of the native layout (what measuring reads)."""
    width = sum(int(np.prod(e["shape"], dtype=np.int64)) for e in layout if e["dtype"] == "int64")
    ints = np.zeros((n, width), np.int64)
    for entry in (e for e in layout if e["dtype"] == "int64"):
        size = int(np.prod(entry["shape"], dtype=np.int64))
        ints[:, entry["offset"] : entry["offset"] + size] = labels[entry["name"]].reshape(n, size)
    return ints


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
) -> Path:
    """Generates (or resumes) the dataset of `episodes` episodes of `spec` (a shipped spec name,
    a path or a dict) seeded `seed` into the directory `out`, and returns its path.

    Shards of `shard_episodes` episodes are computed on all cores (`threads` to choose), or as
    tasks of a Ray cluster with ``backend="ray"`` (the output is the same). A directory that holds
    a partial run of the same dataset is resumed; one that holds another dataset is an error
    unless `overwrite`.
    """
    if not isinstance(episodes, (int, np.integer)) or episodes < 1:
        raise ArgumentError(f"episodes: must be an integer >= 1, got {episodes!r}")
    if not isinstance(shard_episodes, (int, np.integer)) or shard_episodes < 1:
        raise ArgumentError(f"shard_episodes: must be an integer >= 1, got {shard_episodes!r}")
    if not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**63:
        raise ArgumentError(f"seed: must be an integer in [0, 2**63), got {seed!r}")
    if backend not in BACKENDS:
        raise ArgumentError(f"backend: must be one of {sorted(BACKENDS)}, got {backend!r}")
    text = spec_text(spec)
    gen = DatasetGenerator(text)
    out = Path(out)
    plan = _plan(json.loads(text), gen, int(episodes), int(seed), int(shard_episodes))
    _prepare(out, plan, overwrite)
    if json.loads((out / "manifest.json").read_text())["status"] == "complete":
        return out
    shards = _shards(plan["episodes"], plan["shard_episodes"])
    todo = [(i, first, count) for i, (first, count) in enumerate(shards) if not _shard_path(out, i).exists()]
    done = plan["episodes"] - sum(count for *_, count in todo)
    from tqdm import tqdm

    for stale in out.rglob(".*.tmp"):  # from a run killed outright
        stale.unlink()
    joiner = _Joiner(out, plan)
    try:
        # Shard i is written (and joined) on a second thread while shard i + 1 is computed.
        with ThreadPoolExecutor(max_workers=1) as writer, tqdm(total=plan["episodes"], initial=done, unit="episode", disable=not progress, desc=out.name) as bar:
            pending: Future[int] | None = None
            for item in BACKENDS[backend](text, plan["seed"], todo, threads):
                if pending is not None:
                    bar.update(pending.result())
                pending = writer.submit(_store, out, joiner, item)
            if pending is not None:
                bar.update(pending.result())
        _finalise(out, plan, joiner)
    finally:
        joiner.discard()
    return out


@dataclass
class Dataset:
    """A complete dataset directory, opened by :func:`load`.

    ``data`` and ``clean`` are read-only memory maps of shape ``(episodes, T, channels)``
    (``clean`` is ``data`` when the spec has no noise); ``labels`` maps names to arrays with a
    leading episode axis; ``manifest`` is the parsed ``manifest.json``.
    """

    path: Path
    manifest: dict[str, Any]
    data: np.memmap[Any, np.dtype[np.float32]]
    clean: np.memmap[Any, np.dtype[np.float32]]
    labels: dict[str, npt.NDArray[Any]]
    channels: list[str] = field(init=False)
    units: dict[str, str] = field(init=False)

    def __post_init__(self) -> None:
        self.channels = [c["name"] for c in self.manifest["channels"]]
        self.units = {c["name"]: c["unit"] for c in self.manifest["channels"]}

    def __len__(self) -> int:
        return int(self.manifest["episodes"])

    @property
    def times(self) -> npt.NDArray[np.float64]:
        """Sample times, s (shape ``(T,)``)."""
        return np.arange(self.manifest["samples"]) / float(self.manifest["rate_hz"])

    def channel(self, name: str) -> int:
        """Index of a channel by name (e.g. ``"ramp.q0"``)."""
        try:
            return self.channels.index(name)
        except ValueError:
            raise ArgumentError(f"no channel {name!r}; channels are e.g. {self.channels[:4]}") from None

    def robots(self) -> list[str]:
        """Each episode's robot as concrete robot JSON (for ``aaria.Robot.from_json``)."""
        return (self.path / "robots.jsonl").read_text().splitlines()

    def measure(
        self,
        episodes: slice | npt.ArrayLike | None = None,
        *,
        sensing: dict[str, Any] | None = None,
        noise_seeds: npt.ArrayLike | None = None,
    ) -> npt.NDArray[np.float32]:
        """Measures the exact signals again, without simulating: with the stored noise seeds and
        the spec's sensing this equals ``data``; pass `sensing` (a ``sensing`` section) to change
        the sensors, `noise_seeds` (one per selected episode) for fresh noise."""
        index = slice(None) if episodes is None else episodes
        if isinstance(index, (int, np.integer)):
            index = [int(index)]
        clean = np.ascontiguousarray(self.clean[index], dtype=np.float32)
        picked = {k: np.asarray(v[index]) for k, v in self.labels.items()}
        if noise_seeds is not None:
            seeds = np.asarray(noise_seeds, dtype=np.int64).reshape(-1)
            if seeds.shape != picked["noise_seed"].shape:
                raise ArgumentError(f"noise_seeds: need {picked['noise_seed'].shape[0]} seeds, got {seeds.shape[0]}")
            picked["noise_seed"] = seeds
        ints = _join_labels(self.manifest["labels"], picked, len(clean))
        gen = DatasetGenerator(json.dumps(self.manifest["spec"]))
        return gen.measure(clean, ints, None if sensing is None else json.dumps(sensing))

    def torch(self, channels: list[str] | None = None, targets: list[str] | None = None) -> Any:
        """A ``torch.utils.data.Dataset`` of ``(x, y)``: `x` float32 ``(len(channels), T)`` read
        from the memory map, `y` float32 of the `targets` labels (flattened), e.g.
        ``["length", "mass"]``."""
        require("torch", "Dataset.torch()")
        from aaria._torch import TorchDataset

        return TorchDataset(self, channels or self.channels, targets or [])


def load(path: str | Path) -> Dataset:
    """Opens a complete dataset directory (memory-mapped; nothing is read until used)."""
    path = Path(path)
    manifest_path = path / "manifest.json"
    if not manifest_path.is_file():
        raise DatasetError(f"{path}: no dataset here (no manifest.json)")
    manifest = json.loads(manifest_path.read_text())
    if manifest.get("status") != "complete":
        raise DatasetError(f"{path}: the dataset is incomplete; run the same generate command again to resume it")
    data = np.load(path / "data.npy", mmap_mode="r")
    clean = np.load(path / "clean.npy", mmap_mode="r") if manifest["has_noise"] else data
    with np.load(path / "labels.npz") as npz:
        labels = {k: npz[k] for k in npz.files}
    return Dataset(path=path, manifest=manifest, data=data, clean=clean, labels=labels)
