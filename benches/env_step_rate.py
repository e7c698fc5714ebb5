"""Steps per second of Aaria's envs as users step them: `gym.make(id)` one step at a time, and
`gym.make_vec(id, 64)` (the native vector env), zero actions, best of `--repeats` timed runs (the
2-core VM is noisy; the best run is the least disturbed). Run it under two installs to compare
builds (docs/benchmarks.md lists the benchmark commands).

Run: python benches/env_step_rate.py [--ids Aaria-v0 AariaReach-v0] [--repeats 5]
"""

from __future__ import annotations

import argparse
import json
import time
import warnings

import gymnasium as gym
import numpy as np

import aaria  # noqa: F401  (registers the ids)


def single_rate(env_id: str, steps: int, repeats: int) -> float:
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape, np.float32)
    best = 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        best = max(best, steps / (time.perf_counter() - start))
    return best


def vector_rate(env_id: str, num_envs: int, steps: int, repeats: int) -> float:
    envs = gym.make_vec(env_id, num_envs, vectorization_mode="vector_entry_point")
    envs.reset(seed=0)
    actions = np.zeros(envs.action_space.shape, np.float32)
    best = 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(steps):
            envs.step(actions)
        best = max(best, num_envs * steps / (time.perf_counter() - start))
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ids", nargs="+", default=["Aaria-v0", "AariaReach-v0"])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    rates = {}
    for env_id in args.ids:
        rates[env_id] = {
            "single steps/s": round(single_rate(env_id, 2000, args.repeats)),
            "make_vec 64 env-steps/s": round(vector_rate(env_id, 64, 100, args.repeats)),
        }
    print(json.dumps(rates, indent=1))


if __name__ == "__main__":
    main()
