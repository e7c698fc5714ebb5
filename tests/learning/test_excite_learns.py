"""SB3 PPO (MlpPolicy, the recipe of examples/ppo_excite.py) learns to excite on AariaExcite-v0 in
a short run: on 64 held-out robots of the leaderboard (seeds 50 000–50 063) the least-squares
estimate its torques give ends better than without excitation (the trivial baseline, which the
untrained deterministic policy is close to), robot by robot on the log of the error (what the
reward sums), by more than 4 standard errors, and within 2× of random torques. Beating random and
Fourier excitation takes about 1 M steps (docs/envs.md, the excitation leaderboard): too long for
the suite."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
import ppo_excite  # noqa: E402

import aaria.leaderboards.excite  # noqa: E402
import aaria.sb3  # noqa: E402

TIMESTEPS = 150_000


def geometric_mean(errors: np.ndarray) -> float:
    return float(np.exp(np.log(errors).mean()))


def test_ppo_learns_to_excite() -> None:
    model = ppo_excite.train(TIMESTEPS, seed=0)
    trained = aaria.leaderboards.excite.score(aaria.sb3.model_policy(model), episodes=64)
    still = aaria.leaderboards.excite.score(aaria.leaderboards.excite.zero_policy, episodes=64)
    random = aaria.leaderboards.excite.score(aaria.leaderboards.excite.random_policy(), episodes=64)
    gain = np.log(still["error"]) - np.log(trained["error"])
    stderr = gain.std(ddof=1) / np.sqrt(gain.size)
    message = f"geometric mean error: PPO {geometric_mean(trained['error']):.4f}, no effort {geometric_mean(still['error']):.4f}, random {geometric_mean(random['error']):.4f}"
    assert gain.mean() > 4 * stderr, message + f" (log gain {gain.mean():.3f} ± {stderr:.3f})"
    assert geometric_mean(trained["error"]) < 2 * geometric_mean(random["error"]), message
