"""Aaria's Gymnasium environments and the ids they are registered under.

| Module | What it holds |
|---|---|
| ``single`` | ``AariaEnv``: one environment over a native batch of one |
| ``vector`` | ``AariaVectorEnv``: many environments stepped together in native code |
| ``tasks`` | one class per registered id, each with its Gymnasium-style docstring |
| ``options`` | the ``options`` of ``reset`` |
| ``native`` | spaces, control rate and seeds, as the native batch gives them |
| ``docs``, ``docs_sysid``, ``docs_excite`` | the docstrings (checked by ``tests/envs/test_env_docstrings.py``) |
"""

from __future__ import annotations

from aaria.envs.single import AariaEnv
from aaria.envs.tasks import AariaActiveEnv, AariaExciteEnv, AariaReachEnv, AariaSysidEnv, AariaSysidV1Env
from aaria.envs.vector import AariaVectorEnv

#: The registered ids: (Gymnasium id, shipped spec, class in this package).
ENV_IDS = (
    ("Aaria-v0", "aaria-v0", "AariaSysidEnv"),
    ("Aaria-v1", "aaria-v1", "AariaSysidV1Env"),
    ("AariaExcite-v0", "aaria-excite-v0", "AariaExciteEnv"),
    ("AariaActive-v0", "aaria-active-v0", "AariaActiveEnv"),
    ("AariaReach-v0", "aaria-reach-v0", "AariaReachEnv"),
)


def register() -> None:
    """Registers :data:`ENV_IDS` with Gymnasium (``import aaria`` does it), each with the episode
    length of its spec as ``max_episode_steps``."""
    import gymnasium

    from aaria import _core
    from aaria.specs import spec_text

    for env_id, spec, cls in ENV_IDS:
        gymnasium.register(
            id=env_id,
            entry_point=f"aaria.envs:{cls}",
            vector_entry_point="aaria.envs:AariaVectorEnv",
            max_episode_steps=_core.Batch.spec_episode_steps(spec_text(spec)),
            kwargs={"spec": spec},
        )


__all__ = ["ENV_IDS", "AariaActiveEnv", "AariaEnv", "AariaExciteEnv", "AariaReachEnv", "AariaSysidEnv", "AariaSysidV1Env", "AariaVectorEnv", "register"]
