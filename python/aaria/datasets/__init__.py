"""Synthetic datasets: ``generate`` writes a dataset directory, ``load`` opens one, ``draw``
makes one in memory (module ``memory``).

``generate`` (module ``generation``: sharded, resumable, local cores or Ray), ``format`` (the files
and their atomic writes, the manifest's versions, label packing; shared with ``aaria teleop``),
``load`` (module ``loading``: ``Dataset``, memory-mapped, checked against the manifest).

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

from aaria.datasets.format import FORMAT
from aaria.datasets.generation import BACKENDS, DEFAULT_SHARD_EPISODES, compute_shard, generate
from aaria.datasets.loading import Dataset, load
from aaria.datasets.memory import draw

__all__ = ["BACKENDS", "DEFAULT_SHARD_EPISODES", "FORMAT", "Dataset", "compute_shard", "draw", "generate", "load"]
