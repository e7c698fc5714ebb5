"""SB3 PPO (MlpPolicy, the recipe of examples/ppo_sysid.py) learns to identify on Aaria-v1 in a
short run: on 128 held-out robots of the leaderboard (seeds 50 000–50 127) its last-step estimates
of the link masses beat the prior's middle robot by robot by more than 4 standard errors. The
link masses are what PPO identifies first (docs/envs.md, the leaderboard: at 2 M steps their error
falls from 0.265 to 0.196–0.200 while the payload and the lengths barely move). The run is 600 k
steps: at 300 k the gain sat on the steep part of the learning curve and moved with any change of
the observation's bits (0.227, 0.247 and 0.259 in three runs of seeds 0, 0 after the compact IMU
noise, and 1), down to 2–3 standard errors."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
import ppo_sysid  # noqa: E402

import aaria.leaderboards.sysid  # noqa: E402
import aaria.sb3  # noqa: E402

TIMESTEPS = 600_000


def test_ppo_identifies_link_masses_better_than_the_prior_middle() -> None:
    model = ppo_sysid.train(TIMESTEPS, seed=0)
    trained = aaria.leaderboards.sysid.score(aaria.sb3.model_policy(model), episodes=128)
    prior = aaria.leaderboards.sysid.score(aaria.leaderboards.sysid.prior_middle, episodes=128)
    gain = prior["link masses"] - trained["link masses"]
    stderr = gain.std(ddof=1) / np.sqrt(gain.size)
    message = f"link masses: PPO {trained['link masses'].mean():.3f} vs prior middle {prior['link masses'].mean():.3f}"
    print(message + f" (gain {gain.mean():.3f} ± {stderr:.3f})")  # shown with -s, and in a failure's report
    assert gain.mean() > 4 * stderr, message + f" (gain {gain.mean():.3f} ± {stderr:.3f})"
    assert np.isfinite(trained["overall"]).all() and (trained["overall"] < 1).all()


def test_the_score_of_the_prior_middle_is_the_documented_baseline() -> None:
    prior = aaria.leaderboards.sysid.score(aaria.leaderboards.sysid.prior_middle)
    assert abs(prior["overall"].mean() - 0.269) < 0.001 and abs(prior["payload"].mean() - 0.263) < 0.001
    random = aaria.leaderboards.sysid.score(aaria.leaderboards.sysid.random_policy(0), episodes=64)
    assert random["overall"].mean() > prior["overall"][:64].mean() + 0.05, "random estimates are worse than the middle"


def test_group_errors_count_only_the_quantities_a_robot_has() -> None:
    low, high = np.zeros(13), np.full(13, 2.0)
    truth = np.ones((2, 13))
    mask = np.zeros((2, 13))
    mask[:, [0, 1, 7]] = 1  # a one-joint robot: payload, one link mass, one link length
    mask[1, [2, 8]] = 1  # a two-joint robot
    estimates = truth.copy()
    estimates[:, 1] = 2.0  # link mass 0 off by half the range
    estimates[:, 12] = 9.0  # a quantity neither robot has
    errors = aaria.leaderboards.sysid.group_errors(estimates, truth, mask, low, high)
    np.testing.assert_allclose(errors["link masses"], [0.5, 0.25])
    np.testing.assert_allclose(errors["payload"], [0.0, 0.0])
    np.testing.assert_allclose(errors["overall"], [0.5 / 3, 0.5 / 5])
    actions = np.zeros((1, 19))
    actions[0, 6:] = [-1.0, 1.0, 3.0] + [0.0] * 10
    np.testing.assert_allclose(aaria.leaderboards.sysid.decode(actions, low, high)[0, :3], [0.0, 2.0, 2.0])
