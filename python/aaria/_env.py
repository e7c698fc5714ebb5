"""The env classes' module before they moved to :mod:`aaria.envs`: kept so that envs pickled by
earlier versions load and old imports keep working. New code imports from ``aaria.envs``."""

from aaria.envs import AariaEnv, AariaExciteEnv, AariaReachEnv, AariaSysidEnv, AariaSysidV1Env, AariaVectorEnv

__all__ = ["AariaEnv", "AariaExciteEnv", "AariaReachEnv", "AariaSysidEnv", "AariaSysidV1Env", "AariaVectorEnv"]
