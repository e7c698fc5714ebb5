"""Scoring excitation policies on ``AariaExcite-v0`` the way its leaderboard does (docs/envs.md,
*Excitation leaderboard*): one episode on each held-out robot (env seeds 50 000–50 255), the
relative effort-prediction error of the environment's least-squares estimate at the episode's end.

>>> result = aaria.leaderboards.excite.score(aaria.leaderboards.excite.random_policy())      # doctest: +SKIP
>>> result["error"].mean()                                          # doctest: +SKIP

Besides the plain (prior-regularised) least squares the environment runs, :func:`consistent_estimate`
gives the physically consistent estimate of the same data: the parameters closest to it in the
posterior's metric whose every body has a positive definite pseudo-inertia (a positive mass and a
rotational inertia that satisfies the triangle inequality) and whose damping is not negative.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium
import numpy as np

from aaria._optional import require
from aaria.envs import AariaVectorEnv
from aaria.errors import ArgumentError

#: The first held-out robot and how many there are: env seeds 50 000 … 50 255.
HELD_OUT_SEED, HELD_OUT = 50_000, 256

#: The excitation id.
ENV_ID = "AariaExcite-v0"

#: Standard inertial parameters per body: m, m·c (3), the inertia about the joint frame's origin
#: (xx, xy, xz, yy, yz, zz).
PARAMS_PER_BODY = 10

Policy = Callable[[np.ndarray], np.ndarray]


def random_policy(seed: int = 0, joints: int = 6) -> Policy:
    """Every effort uniform in [-1, 1], independently at every control step, seeded; `joints`
    efforts (the env's joint slots: 6 for the shipped specs, 7 for ``robot="panda"``)."""
    rng = np.random.default_rng(seed)
    return lambda obs: rng.uniform(-1.0, 1.0, (obs.shape[0], joints)).astype(np.float32)


class FourierExcitation:
    """The excitation trajectory of identification practice (Swevers et al. 1997) as efforts: for
    joint k, ``a_k(t) = s · Σ_{h=1..H} (A_kh sin(2π h f t) + B_kh cos(2π h f t))`` with the base
    frequency `f` = 1 / `period`, coefficients drawn once from `seed` and ``s`` such that the
    largest |a_k| over a period is `peak`. Call it once per control step of a run that starts
    at step 0 (:meth:`reset` starts again). `joints` efforts: the env's joint slots (6 for the
    shipped specs, 7 for ``robot="panda"``)."""

    def __init__(self, harmonics: int = 5, period: float = 2.0, peak: float = 1.0, control_dt: float = 0.01, seed: int = 0, joints: int = 6) -> None:
        if harmonics < 1 or not period > 0 or not 0 < peak <= 1 or joints < 1:
            raise ArgumentError("FourierExcitation: need harmonics >= 1, period > 0, 0 < peak <= 1 and joints >= 1")
        rng = np.random.default_rng(seed)
        self.coefficients = rng.normal(size=(2, joints, harmonics)) / np.arange(1, harmonics + 1)
        self.frequency, self.control_dt = 1.0 / period, control_dt
        grid = np.arange(0.0, period, control_dt / 4)
        self.scale = peak / np.abs(self._raw(grid)).max(axis=1)
        self.step = 0

    def _raw(self, t: np.ndarray) -> np.ndarray:
        phase = 2 * np.pi * self.frequency * np.outer(np.arange(1, self.coefficients.shape[2] + 1), np.atleast_1d(t))
        return self.coefficients[0] @ np.sin(phase) + self.coefficients[1] @ np.cos(phase)

    def reset(self) -> None:
        self.step = 0

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        a = (self.scale * self._raw(np.array([self.step * self.control_dt]))[:, 0]).astype(np.float32)
        self.step += 1
        return np.tile(a, (obs.shape[0], 1))


def zero_policy(obs: np.ndarray, joints: int = 6) -> np.ndarray:
    """No effort: the robot moves under gravity and its damping only (`joints` zero efforts)."""
    return np.zeros((obs.shape[0], joints), np.float32)


def pseudo_inertia(pi: np.ndarray) -> np.ndarray:
    """The 4 × 4 pseudo-inertia ``[[½ tr(I)·1 − I, h], [hᵀ, m]]`` of one body's 10 parameters."""
    m, h = pi[0], pi[1:4]
    inertia = np.array([[pi[4], pi[5], pi[6]], [pi[5], pi[7], pi[8]], [pi[6], pi[8], pi[9]]])
    out = np.empty((4, 4))
    out[:3, :3] = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    out[:3, 3] = out[3, :3] = h
    out[3, 3] = m
    return out


def _parameters_of(pseudo: np.ndarray) -> np.ndarray:
    sigma = pseudo[:3, :3]
    inertia = np.trace(sigma) * np.eye(3) - sigma
    return np.array([pseudo[3, 3], *pseudo[:3, 3], inertia[0, 0], inertia[0, 1], inertia[0, 2], inertia[1, 1], inertia[1, 2], inertia[2, 2]])


def is_consistent(theta: np.ndarray, n_bodies: int) -> bool:
    """Every body's pseudo-inertia positive definite and every damping ≥ 0."""
    bodies = theta[: PARAMS_PER_BODY * n_bodies].reshape(n_bodies, PARAMS_PER_BODY)
    return bool(all(np.linalg.eigvalsh(pseudo_inertia(b))[0] > 0 for b in bodies) and (theta[PARAMS_PER_BODY * n_bodies :] >= 0).all())


def consistent_estimate(estimator: dict[str, Any], max_evaluations: int = 2000) -> np.ndarray:
    """The physically consistent parameters nearest the plain estimate in the posterior's metric,
    ``argmin (θ − θ̂)ᵀ A (θ − θ̂)`` (A: ``estimator["information"]``) over bodies ``J = L·Lᵀ``
    (Cholesky factors of the pseudo-inertias) and damping ``d²``, started at the prior mean (the
    nominal robot), by Levenberg-Marquardt for at most `max_evaluations` evaluations (the problem is
    badly conditioned where the data leave directions to the prior: the result is consistent by
    construction, but not always the exact minimiser). Needs scipy (``pip install "aaria[identify]"``)."""
    optimize = require("scipy.optimize", "aaria.leaderboards.excite.consistent_estimate")
    nb, estimate = int(estimator["n_bodies"]), np.asarray(estimator["estimate"])
    root = np.linalg.cholesky(np.asarray(estimator["information"])).T
    lower = np.tril_indices(4)

    def factors(x: np.ndarray) -> list[np.ndarray]:
        out = []
        for b in range(nb):
            factor = np.zeros((4, 4))
            factor[lower] = x[10 * b : 10 * b + 10]
            out.append(factor)
        return out

    def theta_of(x: np.ndarray) -> np.ndarray:
        bodies = [_parameters_of(f @ f.T) for f in factors(x)]
        return np.concatenate([*bodies, x[10 * nb :] ** 2])

    def jacobian(x: np.ndarray) -> np.ndarray:
        d_theta = np.zeros((x.size, x.size))
        for b, factor in enumerate(factors(x)):
            for col, (i, j) in enumerate(zip(*lower)):
                unit = np.zeros((4, 4))
                unit[i, j] = 1.0
                d_theta[10 * b : 10 * b + 10, 10 * b + col] = _parameters_of(unit @ factor.T + factor @ unit.T)
        tail = np.arange(10 * nb, x.size)
        d_theta[tail, tail] = 2 * x[10 * nb :]
        return root @ d_theta

    prior = np.asarray(estimator["prior_mean"])
    start = [np.linalg.cholesky(pseudo_inertia(prior[10 * b : 10 * b + 10]) + 1e-12 * np.eye(4))[lower] for b in range(nb)]
    x0 = np.concatenate([*start, np.sqrt(np.maximum(prior[10 * nb :], 0.0))])
    result = optimize.least_squares(lambda x: root @ (theta_of(x) - estimate), x0, jac=jacobian, method="lm", xtol=1e-10, ftol=1e-10, max_nfev=max_evaluations)
    return theta_of(result.x)


def effort_error(theta: np.ndarray, estimator: dict[str, Any]) -> float:
    """The environment's error measure for parameters `theta`: ‖Φ_val(θ − θ_true)‖ / ‖Φ_val θ_true‖."""
    gram, truth = np.asarray(estimator["validation_gram"]), np.asarray(estimator["truth"])
    d = theta - truth
    return float(np.sqrt(d @ gram @ d / (truth @ gram @ truth)))


def score(policy: Policy, env_id: str = ENV_ID, seed: int = HELD_OUT_SEED, episodes: int = HELD_OUT, consistent: int = 0) -> dict[str, np.ndarray]:
    """Runs `policy` (a batch of observations → a batch of efforts; its ``reset()``, if it has one,
    is called first) for one episode on each robot ``seed, seed + 1, …`` of `env_id` and returns
    per robot: ``error`` (the least-squares estimate's error at the end), ``start_error`` (the
    prior's), ``effort`` (mean squared action over the robot's joints and the episode),
    ``consistent`` (whether the plain estimate is physically consistent) and, for the first
    `consistent` robots, ``consistent_error`` (the error of :func:`consistent_estimate`; a few
    seconds per robot)."""
    spec = gymnasium.spec(env_id)
    # NextStep: a robot whose simulation diverges ends early; its estimate is kept when it ends.
    venv = AariaVectorEnv(num_envs=episodes, autoreset_mode="NextStep", **spec.kwargs)
    if venv.estimator(0) is None:
        raise ArgumentError(f"env_id: {env_id!r} is not an excitation id (its spec's task is not 'excite')")
    if hasattr(policy, "reset"):
        policy.reset()
    obs, _ = venv.reset(seed=seed)
    dof = np.array([venv.labels(i)["dof"] for i in range(episodes)])
    start = np.array([venv.labels(i)["estimate_error"] for i in range(episodes)])
    mask = np.arange(venv.single_action_space.shape[0])[None, :] < dof[:, None]
    effort, steps = np.zeros(episodes), np.zeros(episodes)
    estimators: list[dict[str, Any] | None] = [None] * episodes
    while any(e is None for e in estimators):
        running = np.array([e is None for e in estimators])
        actions = np.clip(np.asarray(policy(obs), dtype=np.float32), -1.0, 1.0)
        effort += np.where(running, (actions**2 * mask).sum(1) / dof, 0.0)
        steps += running
        obs, _, terminated, truncated, _ = venv.step(actions)
        for i in np.flatnonzero(running & (terminated | truncated)):
            estimators[i] = venv.estimator(int(i))
    venv.close()
    done = [e for e in estimators if e is not None]
    out = {
        "error": np.array([e["error"] for e in done]),
        "start_error": start,
        "effort": effort / steps,
        "steps": steps,
        "consistent": np.array([is_consistent(np.asarray(e["estimate"]), int(e["n_bodies"])) for e in done]),
    }
    if consistent:
        out["consistent_error"] = np.array([effort_error(consistent_estimate(e), e) for e in done[:consistent]])
    return out
