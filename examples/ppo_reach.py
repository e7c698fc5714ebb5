"""Train PPO on AariaReach-v0 (one policy for many random robot bodies) and compare it with a
random policy on the same held-out robots.

Run: python examples/ppo_reach.py [--timesteps 300000] [--envs 32] [--observation kinematic|all]

``kinematic`` (default) observes joint positions and velocities, the joint mask, tool and target;
``all`` adds the efforts and the 24 IMUs of the default layout.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

import aaria.sb3

KINEMATIC = ["q", "qd", "mask", "tool", "target"]


def train(timesteps: int, envs: int, observation: list[str] | None, seed: int = 0) -> PPO:
    """PPO with observation and reward normalisation; 32 × 64 steps per update."""
    torch.manual_seed(seed)
    env = aaria.sb3.make_vec_env("AariaReach-v0", n_envs=envs, seed=seed, observation=observation)
    env = VecNormalize(env, gamma=0.98)
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=512, learning_rate=1e-3, gamma=0.98, seed=seed, device="cpu")
    model.learn(total_timesteps=timesteps)
    env.training = False
    return model


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--timesteps", type=int, default=300_000)
    parser.add_argument("--envs", type=int, default=32)
    parser.add_argument("--observation", choices=["kinematic", "all"], default="kinematic")
    parser.add_argument("--episodes", type=int, default=64, help="held-out robots to score on")
    args = parser.parse_args()
    observation = KINEMATIC if args.observation == "kinematic" else None
    start = time.perf_counter()
    model = train(args.timesteps, args.envs, observation)
    seconds = time.perf_counter() - start
    held_out = {"episodes": args.episodes, "seed": 50_000, "observation": observation}
    random = aaria.sb3.episode_returns(aaria.sb3.random_policy(6), "AariaReach-v0", **held_out)
    zero = aaria.sb3.episode_returns(lambda obs: np.zeros((obs.shape[0], 6), np.float32), "AariaReach-v0", **held_out)
    trained = aaria.sb3.episode_returns(aaria.sb3.model_policy(model), "AariaReach-v0", **held_out)
    gain = trained - random
    print(f"PPO {args.timesteps} steps in {seconds:.0f} s, observation {args.observation}, {args.episodes} held-out robots")
    print(f"random policy  mean return {random.mean():8.1f}")
    print(f"zero action    mean return {zero.mean():8.1f}")
    print(
        f"trained PPO    mean return {trained.mean():8.1f}  (gain over random {gain.mean():.1f} ± {gain.std(ddof=1) / np.sqrt(gain.size):.1f}, better on {np.mean(gain > 0):.0%} of robots)"
    )


if __name__ == "__main__":
    main()
