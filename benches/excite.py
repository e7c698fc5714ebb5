"""The excitation leaderboard of AariaExcite-v0: how well the environment's least-squares estimate
predicts a robot's efforts at the end of an episode under each excitation, on the same held-out
robots (seeds 50 000–50 255), with the effort each method spends.

Methods:
- ``zero``: no effort; the robot moves under gravity and its damping only.
- ``random``: every effort uniform in [-1, 1], independently at every control step.
- ``bang``: every effort ±1 with a random sign at every control step (the most effort there is).
- ``feedback``: velocity feedback ``clip(5 q̇, ±1)`` that pumps energy into every joint (a
  hand-made state-feedback excitation: what a learned policy can find).
- ``fourier``: a five-harmonic Fourier excitation over the 2 s episode (identification practice),
  scaled to a peak of 1 on every joint.
- ``ppo``: SB3 PPO with ``MlpPolicy`` (the recipe of examples/ppo_excite.py), ``--ppo-steps`` per
  training seed, evaluated deterministically.

For each: the final error (mean ± standard error over 256 robots, median, geometric mean), the mean
squared action, the share of plain estimates that are physically consistent, and the error of the
physically consistent estimate (aaria.leaderboards.excite.consistent_estimate) on the first ``--consistent``
robots.

Run: python benches/excite.py [--methods zero,random,bang,fourier,feedback,ppo] [--ppo-steps 1000000]
     [--seeds 0 1] [--consistent 32]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import ppo_excite  # noqa: E402

import aaria.leaderboards.excite  # noqa: E402
import aaria.sb3  # noqa: E402


def bang_policy(seed: int = 0) -> aaria.leaderboards.excite.Policy:
    rng = np.random.default_rng(seed)
    return lambda obs: np.sign(rng.uniform(-1.0, 1.0, (obs.shape[0], 6))).astype(np.float32)


def feedback_policy(gain: float = 5.0) -> aaria.leaderboards.excite.Policy:
    """Velocity feedback that pumps energy in: every effort ``clip(gain · q̇_k, ±1)`` (+1 at rest)."""

    def act(obs: np.ndarray) -> np.ndarray:
        qd = obs[:, 6:12]
        return np.where(np.abs(qd) < 1e-3, 1.0, np.clip(gain * qd, -1.0, 1.0)).astype(np.float32)

    return act


def row(name: str, result: dict[str, np.ndarray], seconds: float) -> str:
    e = result["error"]
    se = e.std(ddof=1) / np.sqrt(e.size)
    diverged = int((result["steps"] < result["steps"].max()).sum())
    cells = [
        f"{e.mean():.4f} ± {se:.4f}",
        f"{np.median(e):.4f}",
        f"{np.exp(np.log(e).mean()):.4f}",
        f"{result['effort'].mean():.3f}",
        f"{result['consistent'].mean():.2f}",
        str(diverged),
    ]
    if "consistent_error" in result:
        c = result["consistent_error"]
        cells.append(f"{c.mean():.4f} (plain {e[: c.size].mean():.4f})")
    return f"| {name} | " + " | ".join(cells) + f" | {seconds:.0f} s |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--methods", default="zero,random,bang,fourier,feedback,ppo")
    parser.add_argument("--ppo-steps", type=int, default=1_000_000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--consistent", type=int, default=32, help="robots given the physically consistent estimate")
    args = parser.parse_args()
    print("| method | error mean ± se | median | geometric mean | mean a² | consistent share | diverged | consistent estimate | time |")
    print("|---|---|---|---|---|---|---|---|---|")
    fixed = {
        "zero": aaria.leaderboards.excite.zero_policy,
        "random": aaria.leaderboards.excite.random_policy(),
        "bang": bang_policy(),
        "fourier": aaria.leaderboards.excite.FourierExcitation(),
        "feedback": feedback_policy(),
    }
    for method in args.methods.split(","):
        if method in fixed:
            start = time.perf_counter()
            result = aaria.leaderboards.excite.score(fixed[method], consistent=args.consistent)
            print(row(method, result, time.perf_counter() - start), flush=True)
        elif method == "ppo":
            for seed in args.seeds:
                start = time.perf_counter()
                model = ppo_excite.train(args.ppo_steps, seed)
                result = aaria.leaderboards.excite.score(aaria.sb3.model_policy(model), consistent=args.consistent)
                print(row(f"PPO {args.ppo_steps:,} steps, seed {seed}", result, time.perf_counter() - start), flush=True)
        else:
            raise SystemExit(f"unknown method {method!r}")


if __name__ == "__main__":
    main()
