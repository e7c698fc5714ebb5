"""What a vector env keeps per sub-env beside the native batch, kept compact: the episode-seed
generators and the batched spaces' bounds."""

from __future__ import annotations

import numpy as np
from gymnasium.spaces import Box
from gymnasium.utils import seeding
from gymnasium.vector.utils import batch_space

from aaria.envs.native import draw_seed

_MASK64 = (1 << 64) - 1


class SeedStreams:
    """One episode-seed generator per sub-env, as the single env's ``np_random``: after
    :meth:`seed` with ``s``, sub-env ``i`` draws the same episode seeds as an ``AariaEnv`` reset
    with ``seed=s``. Each generator is kept as its PCG64 state in two arrays (48 bytes per
    sub-env) and loaded into one shared generator to draw: a numpy ``Generator`` per sub-env
    took ~0.8 KiB of the vector env's memory per sub-env."""

    def __init__(self, num_envs: int) -> None:
        #: Per sub-env: state (high, low 64 bits), increment (high, low).
        self._pcg = np.zeros((num_envs, 4), dtype=np.uint64)
        #: Per sub-env: has_uint32, uinteger (the generator's buffered 32-bit half).
        self._buffered = np.zeros((num_envs, 2), dtype=np.uint64)
        self._bit_generator = np.random.PCG64()
        self._generator = np.random.Generator(self._bit_generator)
        for i in range(num_envs):
            self.seed(i, None)

    def seed(self, i: int, seed: int | None) -> None:
        """Sub-env `i`'s generator seeded as ``gymnasium.utils.seeding.np_random(seed)`` (fresh
        entropy when `seed` is None)."""
        self._store(i, seeding.np_random(seed)[0].bit_generator.state)

    def draw(self, i: int) -> int:
        """The next episode seed of sub-env `i` (as :func:`aaria.envs.native.draw_seed`)."""
        pcg, buffered = self._pcg[i], self._buffered[i]
        self._bit_generator.state = {
            "bit_generator": "PCG64",
            "state": {"state": int(pcg[0]) << 64 | int(pcg[1]), "inc": int(pcg[2]) << 64 | int(pcg[3])},
            "has_uint32": int(buffered[0]),
            "uinteger": int(buffered[1]),
        }
        value = draw_seed(self._generator)
        self._store(i, self._bit_generator.state)
        return value

    def _store(self, i: int, state: dict) -> None:
        s, inc = state["state"]["state"], state["state"]["inc"]
        self._pcg[i] = (s >> 64, s & _MASK64, inc >> 64, inc & _MASK64)
        self._buffered[i] = (state["has_uint32"], state["uinteger"])


def batched_box(single: Box, num_envs: int) -> Box:
    """``batch_space(single, num_envs)`` whose bounds (``low``, ``high``, ``bounded_below``,
    ``bounded_above``) are read-only views of `single`'s broadcast over the sub-envs instead of
    `num_envs` copies: the same space (equal, same samples and ``contains``) without ~10 bytes per
    observation value and sub-env (1.1 KiB per sub-env for ``Aaria-v0``'s 111 values)."""
    space = batch_space(single, num_envs)
    assert isinstance(space, Box)
    shape = (num_envs, *single.shape)
    space.low = np.broadcast_to(single.low, shape)
    space.high = np.broadcast_to(single.high, shape)
    space.bounded_below = np.broadcast_to(single.bounded_below, shape)
    space.bounded_above = np.broadcast_to(single.bounded_above, shape)
    return space
