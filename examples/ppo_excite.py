"""Train PPO (MlpPolicy) on AariaExcite-v0 — choose the torques that let least squares identify a
robot whose kinematics are known — and score it on the held-out robots beside the random-torque
and Fourier excitations: one row of the excitation leaderboard (docs/envs.md).

Run: python examples/ppo_excite.py [--timesteps 1500000] [--seed 0] [--log-std-init 0]

The score is the relative error of the efforts the environment's least-squares estimate predicts
at the episode's end (1 = predicts nothing, 0 = exact; the prior alone 0.26), mean ± standard
error over 256 robots, the median and the geometric mean (the reward sums the log of the error),
with the mean squared action each method spends.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import ppo_sysid
from stable_baselines3 import PPO

import aaria.leaderboards.excite
import aaria.sb3

ENV_ID = "AariaExcite-v0"


def train(timesteps: int, seed: int = 0, log_std_init: float = 0.0) -> PPO:
    """The recipe of examples/ppo_sysid.py on AariaExcite-v0, with SB3's initial exploration
    σ = 1 (log σ = 0): large torques are what excite, and a small σ keeps PPO from finding them
    (σ = 0.37, 500 k steps: error 0.0057, worse than random torques)."""
    return ppo_sysid.train(timesteps, seed, ENV_ID, log_std_init)


def describe(name: str, result: dict[str, np.ndarray]) -> str:
    e = result["error"]
    spread = e.std(ddof=1) / np.sqrt(e.size)
    geometric = np.exp(np.log(e).mean())
    return f"{name:10s} error {e.mean():.4f} ± {spread:.4f} (median {np.median(e):.4f}, geometric mean {geometric:.4f}), mean a² {result['effort'].mean():.3f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--timesteps", type=int, default=1_500_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--log-std-init", type=float, default=0.0, help="initial log σ of the exploration noise")
    args = parser.parse_args()
    start = time.perf_counter()
    model = train(args.timesteps, args.seed, args.log_std_init)
    print(f"PPO, {args.timesteps:,} steps, training seed {args.seed}: {time.perf_counter() - start:.0f} s")
    print(describe("random", aaria.leaderboards.excite.score(aaria.leaderboards.excite.random_policy())))
    print(describe("Fourier", aaria.leaderboards.excite.score(aaria.leaderboards.excite.FourierExcitation())))
    print(describe("PPO", aaria.leaderboards.excite.score(aaria.sb3.model_policy(model))))


if __name__ == "__main__":
    main()
