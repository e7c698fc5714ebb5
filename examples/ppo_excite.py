"""Train PPO (MlpPolicy) on AariaExcite-v0 — choose the torques that let least squares identify a
robot whose kinematics are known — and score it on the held-out robots beside the random-torque
and Fourier excitations: one row of the excitation leaderboard (docs/envs.md).

Run: python examples/ppo_excite.py [--timesteps 1000000] [--seed 0]

The score is the relative error of the efforts the environment's least-squares estimate predicts
at the episode's end (1 = predicts nothing, 0 = exact; the prior alone 0.26), mean ± standard
error over 256 robots, with the mean squared action each method spends.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from ppo_sysid import train

import aaria.excite
import aaria.sb3

ENV_ID = "AariaExcite-v0"


def describe(name: str, result: dict[str, np.ndarray]) -> str:
    e = result["error"]
    return f"{name:10s} error {e.mean():.4f} ± {e.std(ddof=1) / np.sqrt(e.size):.4f} (median {np.median(e):.4f}), mean a² {result['effort'].mean():.3f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--timesteps", type=int, default=1_000_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--log-std-init", type=float, default=0.0, help="initial log σ of the exploration noise")
    args = parser.parse_args()
    start = time.perf_counter()
    model = train(args.timesteps, args.seed, ENV_ID, args.log_std_init)
    print(f"PPO, {args.timesteps:,} steps, training seed {args.seed}: {time.perf_counter() - start:.0f} s")
    print(describe("random", aaria.excite.score(aaria.excite.random_policy())))
    print(describe("Fourier", aaria.excite.score(aaria.excite.FourierExcitation())))
    print(describe("PPO", aaria.excite.score(aaria.sb3.model_policy(model))))


if __name__ == "__main__":
    main()
