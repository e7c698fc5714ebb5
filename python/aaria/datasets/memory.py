"""``draw``: episodes of a spec generated into memory, as a :class:`~aaria.datasets.Dataset`
with nothing written anywhere — fresh robots for a learner that wants new ones every epoch
(``aaria.learn.fit(..., fresh_robots=N)``) or a quick look at a spec.

Episode ``i`` is the robot of seed ``seed + i``, the same bytes ``generate`` writes for that
seed.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from aaria._core import DatasetGenerator
from aaria.datasets.format import split_labels
from aaria.datasets.generation import check_threads, complete_manifest, compute_shard, dataset_plan, is_integer
from aaria.datasets.loading import Dataset
from aaria.errors import ArgumentError
from aaria.specs import spec_text

#: The most episodes one call draws (the records of ``aaria-v0``: 0.2 MB each, twice with noise).
MAX_DRAWN = 100_000


def draw(spec: str | Path | dict[str, Any], episodes: int, seed: int = 0, *, threads: int | None = None, robot: Any = None) -> Dataset:
    """The `episodes` episodes of `spec` (a shipped spec name, a path or a dict; `robot` as for
    :func:`~aaria.datasets.generate`) seeded `seed`, in memory: ``data``, ``clean`` and
    ``labels`` are arrays, ``path`` is ``None`` (``robots()`` gives each episode's robot JSON)."""
    if not is_integer(episodes) or not 1 <= episodes <= MAX_DRAWN:
        raise ArgumentError(f"episodes: an integer from 1 to {MAX_DRAWN}, got {episodes!r}")
    if not is_integer(seed) or not 0 <= seed < 2**63 - episodes:
        raise ArgumentError(f"seed: an integer in [0, 2**63 - episodes), got {seed!r}")
    check_threads(threads)
    text = spec_text(spec, robot=robot)
    gen = DatasetGenerator(text)
    plan = dataset_plan(json.loads(text), gen, int(episodes), int(seed), int(episodes))
    shard = compute_shard(text, int(seed), 0, int(episodes), threads)
    labels = split_labels(plan["labels"], shard["ints"], shard["floats"])
    manifest = complete_manifest(plan, labels)
    data = shard["data"]
    robots = [str(r) for r in np.asarray(shard["robots"]).tolist()]
    return Dataset(path=None, manifest=manifest, data=data, clean=shard.get("clean", data), labels=labels, robot_texts=robots)
