"""SB3 PPO learns AariaReach-v0 in a short run (about a minute here): on 64 held-out robots, the
trained policy's return is clearly above a random policy's, robot by robot (the same seeds give
the same robots). The run observes the kinematic parts only (`observation=`), as
examples/ppo_reach.py does by default."""

from __future__ import annotations

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

import aaria.sb3

TIMESTEPS = 300_000
KINEMATIC = ["q", "qd", "mask", "tool", "target"]


def test_ppo_beats_a_random_policy_on_held_out_robots() -> None:
    torch.manual_seed(0)
    env = VecNormalize(aaria.sb3.make_vec_env("AariaReach-v0", n_envs=32, seed=0, observation=KINEMATIC), gamma=0.98)
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=512, learning_rate=1e-3, gamma=0.98, seed=0, device="cpu")
    model.learn(total_timesteps=TIMESTEPS)
    env.training = False
    held_out = {"episodes": 64, "seed": 50_000, "observation": KINEMATIC}
    trained = aaria.sb3.episode_returns(aaria.sb3.model_policy(model), "AariaReach-v0", **held_out)
    random = aaria.sb3.episode_returns(aaria.sb3.random_policy(6), "AariaReach-v0", **held_out)
    gain = trained - random
    stderr = gain.std(ddof=1) / np.sqrt(gain.size)
    message = f"trained {trained.mean():.1f} vs random {random.mean():.1f} (gain {gain.mean():.1f} ± {stderr:.1f})"
    assert gain.mean() > 4 * stderr, message
    assert gain.mean() > 0.2 * abs(random.mean()), message
