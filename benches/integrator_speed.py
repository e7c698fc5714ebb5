"""Env-steps per second of the native vector env under each integrator, side by side.

    python benches/integrator_speed.py [--envs 64] [--steps 300] [--spec aaria-v0]

The shipped spec with only `simulation.integrator` changed; zero actions, after 20 warm-up steps.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import aaria


def rate(spec: dict, envs: int, steps: int) -> float:
    venv = aaria.AariaVectorEnv(num_envs=envs, spec=spec)
    venv.reset(seed=0)
    actions = np.zeros(venv.action_space.shape, dtype=np.float32)
    for _ in range(20):
        venv.step(actions)
    start = time.perf_counter()
    for _ in range(steps):
        venv.step(actions)
    return envs * steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--envs", type=int, default=64)
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--spec", default="aaria-v0")
    args = parser.parse_args()
    rates = {}
    for integrator in ("rk4", "exponential", "euler"):
        spec = aaria.load_spec(args.spec)
        spec["simulation"]["integrator"] = integrator
        rates[integrator] = rate(spec, args.envs, args.steps)
        print(f"{integrator:>12}: {rates[integrator]:>10,.0f} env-steps/s")
    print(f"exponential / rk4: {rates['exponential'] / rates['rk4']:.2f}x")


if __name__ == "__main__":
    main()
