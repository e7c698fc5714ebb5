"""How the leaderboards of docs/envs.md score a policy, on the held-out robots the project never
trains on: :mod:`aaria.leaderboards.sysid` (identification, ``Aaria-v0`` and ``Aaria-v1``) and
:mod:`aaria.leaderboards.excite` (excitation for least squares, ``AariaExcite-v0``)."""
