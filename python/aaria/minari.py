"""Offline-RL export to `Minari <https://minari.farama.org>`_ datasets (``pip install "aaria[minari]"``).

Two sources, one format. Both write with Minari's own :func:`minari.create_dataset_from_buffers`
(HDF5 storage) under ``MINARI_DATASETS_PATH`` (default ``~/.minari/datasets``), so
``minari.load_dataset(dataset_id)`` opens the result:

* :func:`export_rollouts` runs episodes of a Gymnasium env (``"Aaria-v0"``, ``"AariaReach-v0"``
  or an env made with ``gymnasium.make``) under a policy and stores exactly what the env gave.
  The env spec is recorded, so ``dataset.recover_environment()`` makes the same env again.
* :func:`export_dataset` converts a dataset directory of ``aaria generate`` (an excitation run,
  not an RL task): observations are its channel rows, actions its effort channels.

Dataset ids follow Minari: ``(namespace/)name-vN``, e.g. ``"aaria/reach-random-v0"``.
"""

from __future__ import annotations

import argparse
import copy
import importlib.metadata
import re
import shutil
import warnings
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from types import ModuleType
from typing import Any

import gymnasium
import numpy as np

from aaria._optional import require
from aaria.errors import ArgumentError, DatasetError

__all__ = ["export_rollouts", "export_dataset", "export_command"]

Policy = Callable[[Any], Any]

#: An effort channel of a dataset: ``tau3`` of one copy (``"ramp.tau0"``; ``tau[3]`` accepted too).
EFFORT_CHANNEL = re.compile(r"(?:^|\.)tau(?:\d+|\[\d+\])$")

#: Episodes written to the storage at a time (bounds the memory of long exports).
CHUNK_EPISODES = 64

# Minari nags (UserWarning) about each optional piece of dataset metadata left out, and about
# a dataset without an env spec. Aaria fills what it knows; the rest stays optional, so these,
# and only these, are silenced while a dataset is created (the tests run with -W error).
_METADATA_NAGS = (
    r"`code_permalink` is set to None",
    r"`author` is set to None",
    r"`author_email` is set to None",
    r"`algorithm_name` is set to None",
    r"`description` is set to None",
    r"`eval_env` is set to None",
    r"env_spec is None",
)


def _minari() -> ModuleType:
    """Minari, with the HDF5 storage it writes to (h5py and PIL, brought by ``aaria[minari]``)."""
    minari = require("minari", "Minari export")
    require("minari.dataset._storages.hdf5_storage", "Minari export (HDF5 storage: h5py, pillow)")
    return minari


def _aaria_version() -> str:
    return importlib.metadata.version("aaria")


def _check_id(minari: ModuleType, dataset_id: str) -> None:
    """Minari ids are ``(namespace/)name-vN``; anything else is refused before anything is written."""
    try:
        minari.dataset.minari_dataset.parse_dataset_id(dataset_id)
    except (ValueError, TypeError):
        raise ArgumentError(f"dataset_id: Minari ids are (namespace/)name-vN, e.g. 'aaria/reach-random-v0'; got {dataset_id!r}") from None


def _dataset_dir(minari: ModuleType, dataset_id: str) -> Path:
    """Where Minari keeps `dataset_id`: under $MINARI_DATASETS_PATH or ~/.minari/datasets."""
    return Path(minari.storage.datasets_root_dir.get_dataset_path(dataset_id))


def _prepare_id(minari: ModuleType, dataset_id: str, overwrite: bool) -> Path:
    """Checks the id and the place it is written to; with `overwrite`, removes an old dataset there."""
    _check_id(minari, dataset_id)
    where = _dataset_dir(minari, dataset_id)
    if where.exists():
        if not overwrite:
            raise ArgumentError(f"dataset_id: a Minari dataset {dataset_id!r} exists at {where}; pass overwrite=True (--overwrite) to replace it")
        shutil.rmtree(where)
    return where


def _write(
    dataset_id: str,
    episodes: Iterable[tuple[Any, dict[str, Any]]],
    metadata: dict[str, Any],
    *,
    overwrite: bool,
    **create: Any,
) -> Any:
    """Creates the Minari dataset `dataset_id` from ``(EpisodeBuffer, episode metadata)`` pairs,
    CHUNK_EPISODES at a time, adds `metadata` under the key ``"aaria"`` and returns it loaded.
    `create` goes to :func:`minari.create_dataset_from_buffers` (env, spaces, author, ...).
    A failed export leaves nothing behind."""
    minari = _minari()
    where = _prepare_id(minari, dataset_id, overwrite)
    try:
        with warnings.catch_warnings():
            for nag in _METADATA_NAGS:
                warnings.filterwarnings("ignore", message=nag, category=UserWarning)
            dataset = minari.create_dataset_from_buffers(dataset_id, [], **create)
        for chunk in _chunks(episodes, CHUNK_EPISODES):
            first = dataset.storage.total_episodes
            dataset.update_dataset_from_buffer([buffer for buffer, _ in chunk])
            stats = minari.EpisodeMetadataCallback()
            metas = [{**stats({"rewards": np.asarray(b.rewards)}), **meta} for b, meta in chunk]
            dataset.storage.update_episode_metadata(metas, range(first, first + len(chunk)))
        if dataset.storage.total_episodes == 0:
            raise ArgumentError("episodes: nothing to export")
        dataset.storage.update_metadata({"aaria": metadata})
    except BaseException:
        shutil.rmtree(where, ignore_errors=True)
        raise
    return minari.load_dataset(dataset_id)


def _chunks(items: Iterable[Any], size: int) -> Iterator[list[Any]]:
    chunk: list[Any] = []
    for item in items:
        chunk.append(item)
        if len(chunk) == size:
            yield chunk
            chunk = []
    if chunk:
        yield chunk


# ---------------------------------------------------------------------------------------------
# Rollouts of an environment


def _info_leaves(info: dict[str, Any]) -> dict[str, Any]:
    """The numeric entries of an info dict as arrays (nested dicts kept as dicts); strings such
    as the robot JSON are left out (they go to the episode metadata)."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        if isinstance(value, dict):
            sub = _info_leaves(value)
            if sub:
                out[key] = sub
        elif value is not None and not isinstance(value, (str, bytes)):
            array = np.asarray(value)
            if array.dtype.kind in "biuf":
                out[key] = array
    return out


def _stack_infos(infos: list[dict[str, Any]]) -> dict[str, Any]:
    """Per-step info dicts (reset first) to one dict of arrays with a leading step axis, keeping
    the entries present with the same shape and dtype at every step (Minari stores infos with a
    fixed structure)."""
    out: dict[str, Any] = {}
    for key, first in infos[0].items():
        values = [info.get(key) for info in infos]
        if isinstance(first, dict):
            if all(isinstance(v, dict) for v in values):
                sub = _stack_infos(values)  # type: ignore[arg-type]
                if sub:
                    out[key] = sub
        elif all(isinstance(v, np.ndarray) and v.shape == first.shape and v.dtype == first.dtype for v in values):
            out[key] = np.stack([np.asarray(v) for v in values])
    return out


def _sampler(env: gymnasium.Env[Any, Any], seed: int) -> Policy:
    """The default policy of an episode: a copy of the action space seeded `seed`, sampled."""
    space = copy.deepcopy(env.action_space)
    space.seed(seed)
    return lambda _obs: space.sample()


def _rollout(env: gymnasium.Env[Any, Any], policy: Policy | None, seed: int) -> tuple[Any, dict[str, Any]]:
    """One episode from ``env.reset(seed=seed)`` to termination or truncation, as a Minari
    EpisodeBuffer (actions cast to the action space's dtype: what the env applied) and its
    episode metadata (the robot JSON of the info, when there is one)."""
    minari = _minari()
    act = policy if policy is not None else _sampler(env, seed)
    obs, info = env.reset(seed=seed)
    robot = info.get("robot")
    observations, actions, rewards, terminations, truncations = [obs], [], [], [], []
    infos = [_info_leaves({"diverged": False, **info})]  # not diverged at the start
    labels = {k: v for k, v in info.items() if k not in {"estimate_error"}}
    done = False
    while not done:
        action = np.asarray(act(obs), dtype=env.action_space.dtype)
        obs, reward, terminated, truncated, info = env.step(action)
        observations.append(obs)
        actions.append(action)
        rewards.append(float(reward))
        terminations.append(bool(terminated))
        truncations.append(bool(truncated))
        infos.append(_info_leaves({**labels, **info}))  # the episode's labels at every step
        done = bool(terminated or truncated)
    buffer = minari.data_collector.EpisodeBuffer(
        seed=seed,
        observations=np.stack(observations),
        actions=np.stack(actions),
        rewards=np.asarray(rewards, dtype=np.float64),
        terminations=np.asarray(terminations),
        truncations=np.asarray(truncations),
        infos=_stack_infos(infos),
    )
    return buffer, ({} if robot is None else {"robot": str(robot)})


def _make_env(
    env_id_or_env: str | gymnasium.Env[Any, Any], max_episode_steps: int | None, env_kwargs: dict[str, Any] | None
) -> tuple[gymnasium.Env[Any, Any], bool]:
    """The env to roll out and whether it is ours to close."""
    if isinstance(env_id_or_env, gymnasium.Env):
        if max_episode_steps is not None or env_kwargs:
            raise ArgumentError("max_episode_steps, env_kwargs: only with an env id (the env instance is already made)")
        return env_id_or_env, False
    if env_id_or_env not in gymnasium.registry:
        aaria_ids = sorted(k for k, s in gymnasium.registry.items() if str(s.entry_point).startswith("aaria."))
        raise ArgumentError(f"env: no registered env {env_id_or_env!r} (Aaria's: {aaria_ids})")
    kwargs: dict[str, Any] = dict(env_kwargs or {})
    if max_episode_steps is not None:
        kwargs["max_episode_steps"] = int(max_episode_steps)
    return gymnasium.make(env_id_or_env, **kwargs), True


def export_rollouts(
    env_id_or_env: str | gymnasium.Env[Any, Any],
    dataset_id: str,
    episodes: int,
    policy: Policy | None = None,
    seed: int = 0,
    *,
    max_episode_steps: int | None = None,
    env_kwargs: dict[str, Any] | None = None,
    algorithm_name: str | None = None,
    author: str | None = None,
    author_email: str | None = None,
    code_permalink: str | None = None,
    description: str | None = None,
    overwrite: bool = False,
) -> Any:
    """Runs `episodes` episodes of an env under ``policy(obs) -> action`` and writes them as the
    Minari dataset `dataset_id`; returns it (a ``minari.MinariDataset``).

    `env_id_or_env` is a registered id (made with ``gymnasium.make(id, max_episode_steps=...,
    **env_kwargs)`` and closed after) or an env made with ``gymnasium.make`` (left open). Episode
    ``k`` is reset with seed ``seed + k``, so an export is reproducible; the default policy
    samples a copy of the action space seeded ``seed + k`` at the start of episode ``k``.

    What is stored, per episode of ``T`` steps, exactly as the env gave it: ``observations``
    (T + 1, obs dim) float32 (reset first), ``actions`` (T, action dim) float32 (the policy's
    output cast to the action space's dtype, as the env applies it), ``rewards`` (T,) float64,
    ``terminations`` / ``truncations`` (T,) bool, and ``infos``: the numeric entries of the info
    dicts, (T + 1, ...) arrays (reset first; ``diverged`` is False at reset). The robot JSON of the
    info, a string constant over the episode, is in the episode metadata
    (``dataset.storage.get_episode_metadata([k])``: ``seed``, ``robot``, reward statistics).
    The env spec (id, kwargs, max_episode_steps) is recorded: ``dataset.recover_environment()``.
    """
    if not isinstance(episodes, (int, np.integer)) or episodes < 1:
        raise ArgumentError(f"episodes: must be an integer >= 1, got {episodes!r}")
    if not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**63 - episodes:
        raise ArgumentError(f"seed: must be an integer in [0, 2**63 - episodes), got {seed!r}")
    _check_id(_minari(), dataset_id)
    env, owned = _make_env(env_id_or_env, max_episode_steps, env_kwargs)
    try:
        env_id = env.spec.id if env.spec is not None else None
        name = algorithm_name or ("random" if policy is None else getattr(policy, "__qualname__", type(policy).__name__))
        info = {"source": "rollouts", "env_id": env_id, "seed": int(seed), "policy": name, "aaria_version": _aaria_version()}
        stream = (_rollout(env, policy, int(seed) + k) for k in range(int(episodes)))
        return _write(
            dataset_id,
            stream,
            info,
            overwrite=overwrite,
            env=env,
            algorithm_name=name,
            author=author,
            author_email=author_email,
            code_permalink=code_permalink,
            description=description
            or f"{episodes} episodes of {env_id} under the {name} policy, seeds {seed}..{seed + episodes - 1} (Aaria {_aaria_version()})",
            requirements=[f"aaria=={_aaria_version()}"],
        )
    finally:
        if owned:
            env.close()


# ---------------------------------------------------------------------------------------------
# Datasets of `aaria generate`


def _shipped_env_id(spec: dict[str, Any]) -> str | None:
    """The registered Aaria env id whose shipped spec is `spec`, if any (specs without a task,
    such as thesis-swing, have none)."""
    from aaria.specs import load_spec, spec_names

    for env_id, env_spec in gymnasium.registry.items():
        name = env_spec.kwargs.get("spec")
        if str(env_spec.entry_point).startswith("aaria.") and isinstance(name, str) and name in spec_names():
            if load_spec(name) == spec:
                return env_id
    return None


def _dataset_episode(ds: Any, e: int, effort: list[int], robots: list[str]) -> tuple[Any, dict[str, Any]]:
    """Episode `e` of a dataset as a Minari EpisodeBuffer (T samples: T observations, T - 1
    transitions) and its metadata (seed, robot JSON, labels as ``labels/<name>``)."""
    minari = _minari()
    rows = np.array(ds.data[e], dtype=np.float32)  # (T, channels), a copy out of the memory map
    steps = len(rows) - 1
    truncations = np.zeros(steps, dtype=bool)
    truncations[-1] = True
    seed = int(ds.labels["seed"][e])
    buffer = minari.data_collector.EpisodeBuffer(
        seed=seed,
        observations=rows,
        actions=np.ascontiguousarray(rows[:-1][:, effort]),
        rewards=np.zeros(steps, dtype=np.float64),
        terminations=np.zeros(steps, dtype=bool),
        truncations=truncations,
        infos={},
    )
    meta: dict[str, Any] = {"robot": robots[e]}
    meta.update({f"labels/{name}": np.asarray(values[e]) for name, values in ds.labels.items()})
    return buffer, meta


def _dataset_info(ds: Any, effort: list[int], env_id: str | None) -> dict[str, Any]:
    """The dataset-level metadata ``"aaria"`` of an exported dataset directory."""
    manifest = ds.manifest
    return {
        "source": "dataset",
        "path": str(Path(ds.path).resolve()),
        "env_id": env_id,
        "spec": manifest["spec"],
        "seed": manifest["seed"],
        "rate_hz": manifest["rate_hz"],
        "channels": ds.channels,
        "units": ds.units,
        "action_channels": [ds.channels[i] for i in effort],
        "aaria_version": _aaria_version(),
    }


def export_dataset(
    path: str | Path,
    dataset_id: str,
    *,
    episodes: int | None = None,
    author: str | None = None,
    author_email: str | None = None,
    code_permalink: str | None = None,
    description: str | None = None,
    overwrite: bool = False,
) -> Any:
    """Converts the dataset directory `path` (of ``aaria generate``; ``aaria.datasets.load``) into
    the Minari dataset `dataset_id` and returns it (a ``minari.MinariDataset``). `episodes`: only
    the first that many (default all).

    The mapping, for dataset episode ``e`` of ``T`` samples -> Minari episode ``e`` of ``T - 1``
    steps, bit for bit:

    * ``observations`` (T, channels) float32 = ``ds.data[e]``: every channel row, in
      ``ds.channels`` order (each copy's ``tau``, ``q``, ``qd``, ``qdd`` per joint slot, then IMU
      channels), the measured signals (``data``, not ``clean``).
    * ``actions`` (T - 1, efforts) float32 = ``ds.data[e, :-1, effort]``: the effort channels
      (``<copy>.tau<i>``, N·m or N, in channel order), the input of the system at samples
      ``0 .. T - 2``, each followed by the next row; the last row's effort has no transition.
    * ``rewards`` zeros (float64); ``terminations`` False; ``truncations`` True at the last step.
    * ``infos`` empty; the episode metadata holds ``seed``, ``robot`` (concrete robot JSON) and
      every label as ``labels/<name>`` (``get_episode_metadata`` returns them as ``labels``).
    * Dataset metadata ``"aaria"``: the spec, seed, channels, units, rate, the action channels.

    The spaces are unbounded float32 Boxes of those widths. The env spec is the registered env
    of the dataset's spec when it is a shipped env spec (``aaria-v0`` -> ``Aaria-v0``), so
    ``recover_environment()`` makes the env that simulates those robots (its observations and
    normalised actions are the env's, not the dataset's channels); otherwise (e.g.
    ``thesis-swing``, a spec without a task) it is None: no env can be recovered.
    """
    from aaria.datasets import load

    ds = load(path)
    total = len(ds) if episodes is None else int(episodes)
    if not 1 <= total <= len(ds):
        raise ArgumentError(f"episodes: must be in 1..{len(ds)} (the dataset's episodes), got {episodes!r}")
    effort = [i for i, name in enumerate(ds.channels) if EFFORT_CHANNEL.search(name)]
    if not effort or ds.data.shape[1] < 2:
        raise DatasetError(f"{path}: needs effort channels (<copy>.tau<i>) and 2 samples or more to export")
    env_id = _shipped_env_id(ds.manifest["spec"])
    spaces = gymnasium.spaces
    obs_space = spaces.Box(-np.inf, np.inf, (len(ds.channels),), dtype=np.float32)
    act_space = spaces.Box(-np.inf, np.inf, (len(effort),), dtype=np.float32)
    name = ds.manifest["spec"].get("name", "spec")
    info = _dataset_info(ds, effort, env_id)
    robots = ds.robots()
    stream = (_dataset_episode(ds, e, effort, robots) for e in range(total))
    return _write(
        dataset_id,
        stream,
        info,
        overwrite=overwrite,
        env=None if env_id is None else gymnasium.spec(env_id),
        observation_space=obs_space,
        action_space=act_space,
        algorithm_name=f"aaria generate {name} (open-loop excitation)",
        author=author,
        author_email=author_email,
        code_permalink=code_permalink,
        description=description or f"{total} episodes of the Aaria dataset {name}: channel rows at {ds.manifest['rate_hz']:g} Hz, actions the effort channels",
        requirements=[f"aaria=={_aaria_version()}"],
    )


# ---------------------------------------------------------------------------------------------
# The `aaria export` subcommand


def export_command(args: argparse.Namespace) -> int:
    """Runs ``aaria export SOURCE --minari ID`` (arguments from :mod:`aaria.export`): rollouts of
    the random policy of an env id, or a dataset directory, to a Minari dataset; prints what was
    written."""
    if Path(args.source).is_dir():
        if args.seed is not None or args.max_episode_steps is not None:
            raise ArgumentError("--seed, --max-episode-steps: only for an env id (a dataset's episodes are recorded)")
        dataset = export_dataset(args.source, args.minari, episodes=args.episodes, overwrite=args.overwrite)
    else:
        episodes = 10 if args.episodes is None else args.episodes
        seed = 0 if args.seed is None else args.seed
        dataset = export_rollouts(args.source, args.minari, episodes, seed=seed, max_episode_steps=args.max_episode_steps, overwrite=args.overwrite)
    env = dataset.spec.env_spec.id if dataset.spec.env_spec is not None else "none"
    print(f"{args.minari}: {dataset.total_episodes} episodes, {dataset.total_steps} steps, env {env}, at {Path(dataset.spec.data_path).parent}")
    print(f"load it: minari.load_dataset({args.minari!r})")
    return 0
