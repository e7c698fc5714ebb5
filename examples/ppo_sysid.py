"""Train PPO (MlpPolicy) on Aaria-v1 — excite a robot never seen and state its payload mass, link
masses and link lengths — and score it on the leaderboard's held-out robots beside the trivial
baseline: one row of the identification leaderboard (docs/envs.md).

Run: python examples/ppo_sysid.py [--timesteps 2000000] [--seed 0]

The score is the normalised error of the last step's estimates (0 = exact; stating the prior's
middle scores about 0.27), per group and overall, mean ± standard error over 256 robots.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

import aaria.leaderboards.sysid
import aaria.sb3

ENV_ID = "Aaria-v1"


def train(timesteps: int, seed: int = 0, env_id: str = ENV_ID, log_std_init: float = -1.0, recurrent: bool = False) -> PPO:
    """PPO with a 256 × 256 MlpPolicy under VecNormalize, 32 native envs × 64 steps per update; the
    exploration noise starts at σ = e^log_std_init (default e⁻¹ ≈ 0.37; SB3: 1, half the action
    range, which biases the clipped estimates and drowns each estimate's share of the reward).
    With `recurrent`: sb3-contrib's RecurrentPPO with its default ``MlpLstmPolicy`` and the same
    update shape."""
    torch.manual_seed(seed)
    torch.set_num_threads(1)
    env = VecNormalize(aaria.sb3.make_vec_env(env_id, n_envs=32, seed=seed), gamma=0.98)
    update = {"n_steps": 64, "batch_size": 512, "learning_rate": 3e-4, "gamma": 0.98, "seed": seed, "device": "cpu"}
    if recurrent:
        from sb3_contrib import RecurrentPPO

        model = RecurrentPPO("MlpLstmPolicy", env, **update)
    else:
        model = PPO("MlpPolicy", env, policy_kwargs={"net_arch": [256, 256], "log_std_init": log_std_init}, **update)
    model.learn(total_timesteps=timesteps)
    env.training = False
    return model


def describe(name: str, errors: dict[str, np.ndarray]) -> str:
    cells = [f"{k} {v.mean():.3f} ± {v.std(ddof=1) / np.sqrt(v.size):.3f}" for k, v in errors.items()]
    return f"{name:13s} " + ", ".join(cells)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--timesteps", type=int, default=2_000_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    start = time.perf_counter()
    model = train(args.timesteps, args.seed)
    print(f"PPO, {args.timesteps:,} steps, training seed {args.seed}: {time.perf_counter() - start:.0f} s")
    print(describe("prior middle", aaria.leaderboards.sysid.score(aaria.leaderboards.sysid.prior_middle, ENV_ID)))
    print(describe("PPO", aaria.leaderboards.sysid.score(aaria.sb3.model_policy(model), ENV_ID)))


if __name__ == "__main__":
    main()
