"""Train PPO on Aaria-v0 (active identification: excite a random robot and estimate its payload
mass, link masses and link lengths) and compare it with a random policy and with always stating the
middle of the prior, on the same held-out robots.

Run: python examples/ppo_sysid.py [--timesteps 300000] [--envs 32]

The score is the mean return; ``info["estimate_error"]`` (mean normalised error of the estimates,
0 = exact) at the last step is printed too.
"""

from __future__ import annotations

import argparse
import time

import gymnasium
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

import aaria.sb3

ENV_ID = "Aaria-v0"


def train(timesteps: int, envs: int, seed: int = 0) -> PPO:
    torch.manual_seed(seed)
    env = VecNormalize(aaria.sb3.make_vec_env(ENV_ID, n_envs=envs, seed=seed), gamma=0.98)
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=512, learning_rate=1e-3, gamma=0.98, seed=seed, device="cpu")
    model.learn(total_timesteps=timesteps)
    env.training = False
    return model


def prior_middle(obs: np.ndarray) -> np.ndarray:
    """No excitation, every estimate at the middle of its prior range."""
    return np.zeros((obs.shape[0], 19), np.float32)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--timesteps", type=int, default=300_000)
    parser.add_argument("--envs", type=int, default=32)
    parser.add_argument("--episodes", type=int, default=64)
    args = parser.parse_args()
    start = time.perf_counter()
    model = train(args.timesteps, args.envs)
    seconds = time.perf_counter() - start
    held_out = {"episodes": args.episodes, "seed": 50_000}
    steps = gymnasium.spec(ENV_ID).max_episode_steps or 1
    print(f"PPO {args.timesteps} steps in {seconds:.0f} s, {args.episodes} held-out robots, {steps} steps each")
    for name, policy in [
        ("random policy", aaria.sb3.random_policy(19)),
        ("prior middle", prior_middle),
        ("trained PPO", aaria.sb3.model_policy(model)),
    ]:
        returns = aaria.sb3.episode_returns(policy, ENV_ID, **held_out)
        print(f"{name:14s} mean return {returns.mean():8.2f}  (mean normalised error per step {-returns.mean() / steps:.3f})")


if __name__ == "__main__":
    main()
