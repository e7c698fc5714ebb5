"""The registered environments: one class per task id, each with its Gymnasium-style docstring."""

from __future__ import annotations

from typing import Any

from aaria.envs import docs, docs_active, docs_excite, docs_sysid
from aaria.envs.single import AariaEnv
from aaria.errors import ArgumentError


class AariaSysidEnv(AariaEnv):
    __doc__ = docs_sysid.AARIA_V0

    def __init__(self, spec: Any = "aaria-v0", **kwargs: Any) -> None:
        super().__init__(spec, **kwargs)


class AariaSysidV1Env(AariaEnv):
    __doc__ = docs_sysid.AARIA_V1

    def __init__(self, spec: Any = "aaria-v1", **kwargs: Any) -> None:
        super().__init__(spec, **kwargs)


class AariaExciteEnv(AariaEnv):
    __doc__ = docs_excite.AARIA_EXCITE_V0

    def __init__(self, spec: Any = "aaria-excite-v0", **kwargs: Any) -> None:
        super().__init__(spec, **kwargs)

    def estimator(self) -> dict[str, Any]:
        """The environment's least-squares estimate now: ``estimate``, ``truth``, ``prior_mean``
        (``(n,)``: 10 inertial parameters per body, then one damping per joint), ``information``
        and ``validation_gram`` (``(n, n)``), ``n_bodies``, ``dof``, ``samples``, ``error``."""
        found = self._batch.estimator(0)
        if found is None:
            raise ArgumentError("estimator(): the spec's task is not 'excite'")
        return found


class AariaActiveEnv(AariaEnv):
    __doc__ = docs_active.AARIA_ACTIVE_V0

    def __init__(self, spec: Any = "aaria-active-v0", **kwargs: Any) -> None:
        super().__init__(spec, **kwargs)


class AariaReachEnv(AariaEnv):
    __doc__ = docs.AARIA_REACH_V0

    def __init__(self, spec: Any = "aaria-reach-v0", **kwargs: Any) -> None:
        super().__init__(spec, **kwargs)
