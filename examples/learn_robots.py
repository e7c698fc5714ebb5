"""One learned model for every morphology of `aaria-v0`: `aaria.learn`'s in-context estimator
reads one passive record of a random 1–6-joint robot (the shipped random-torque excitation, 5 s
at 100 Hz, efforts, joint states and 12 IMUs) with the robot's joint types as context, and states
its payload mass, link masses and link lengths.

Scored as the identification leaderboard scores (docs/envs.md, `aaria.sysid.group_errors`): the
mean |estimate − truth| / prior range per group and overall, on the held-out robots of the
dataset seeded 50 000 (the leaderboard's robots are its first 256), beside the prior's middle.
Trained once per training-set size (the first N episodes of the training dataset, seed 0), so the
error's dependence on the data shows; one row per size and training seed.

Run: python examples/learn_robots.py [--sizes 1000 8000 32000] [--test 1000] [--budget 600]
         [--seeds 0] [--out data] [--docs]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import aaria
import aaria.learn
import aaria.sysid

ROOT = Path(__file__).resolve().parents[1]
TARGETS = ["payload_mass", "mass", "length"]  # the columns of Aaria-v1's 13 estimates, in order
TEST_SEED = aaria.sysid.HELD_OUT_SEED


def prior_range() -> tuple[np.ndarray, np.ndarray]:
    """Aaria-v1's prior range of each of its 13 estimates (``info["prior_low"]``, ``prior_high``)."""
    _, info = gym.make("Aaria-v1").reset(seed=0)
    return np.asarray(info["prior_low"]), np.asarray(info["prior_high"])


def score(estimate: np.ndarray, truth: np.ndarray, mask: np.ndarray, low: np.ndarray, high: np.ndarray) -> dict[str, float]:
    """Group errors (:func:`aaria.sysid.group_errors`), each with its standard error over robots."""
    errors = aaria.sysid.group_errors(estimate, truth, mask.astype(float), low, high)
    return {k: (float(v.mean()), float(v.std(ddof=1) / np.sqrt(v.size))) for k, v in errors.items()}


def row(name: str, errors: dict[str, tuple[float, float]], cells: list[str]) -> str:
    groups = ["payload", "link masses", "link lengths", "overall"]
    return "| " + " | ".join([name, *[f"{errors[g][0]:.3f} ± {errors[g][1]:.3f}" for g in groups], *cells]) + " |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 8000, 32000], help="training-set sizes")
    parser.add_argument("--pool", type=int, default=None, help="training episodes generated (default the largest size)")
    parser.add_argument("--test", type=int, default=1000, help="held-out robots (dataset seed 50 000)")
    parser.add_argument("--budget", type=float, default=600.0, help="seconds of training per model")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--stride", type=int, default=4, help="samples averaged into one network input")
    parser.add_argument("--out", default="data")
    parser.add_argument("--docs", action="store_true", help="write docs/learn-robots-results.md and docs/img/learn_robots.png")
    args = parser.parse_args()
    start = time.perf_counter()
    train = aaria.datasets.load(aaria.datasets.generate("aaria-v0", args.pool or max(args.sizes), Path(args.out) / "aaria-v0-train", seed=0))
    test = aaria.datasets.load(aaria.datasets.generate("aaria-v0", args.test, Path(args.out) / "aaria-v0-test", seed=TEST_SEED))
    print(f"data: {len(train)} + {len(test)} episodes in {time.perf_counter() - start:.0f} s", flush=True)
    low, high = prior_range()
    episodes = np.flatnonzero(aaria.learn.records.usable(test, np.arange(len(test))))
    truth, mask = aaria.learn.records.read_targets(test, TARGETS, episodes)
    lines = ["| method | payload | link masses | link lengths | overall | training robots | epochs | time |", "|---" * 8 + "|"]
    prior = score(np.broadcast_to((low + high) / 2, truth.shape), truth, mask, low, high)
    lines.append(row("prior's middle", prior, ["–", "–", "–"]))
    print(lines[-1], flush=True)
    curve = []
    for size in args.sizes:
        for seed in args.seeds:
            t = time.perf_counter()
            est = aaria.learn.fit(
                train,
                TARGETS,
                model="in-context",
                episodes=slice(0, size),
                seed=seed,
                budget=args.budget,
                stride=args.stride,
                fresh_noise=False,
                progress=sys.stderr.isatty(),
            )
            errors = score(est.predict(test, episodes), truth, mask, low, high)
            lines.append(row(f"in-context, seed {seed}", errors, [f"{size:,}", str(est.history["epochs"]), f"{time.perf_counter() - t:.0f} s"]))
            curve.append((size, errors))
            print(lines[-1], flush=True)
    print("\n".join(lines))
    if args.docs:
        command = f"python examples/learn_robots.py --sizes {' '.join(map(str, args.sizes))} --test {args.test} --budget {args.budget:g} --seeds {' '.join(map(str, args.seeds))} --docs"
        (ROOT / "docs" / "learn-robots-results.md").write_text(f"<!-- written by {command} -->\n" + "\n".join(lines) + "\n")
        plot(curve, prior, ROOT / "docs" / "img" / "learn_robots.png")


def plot(curve: list[tuple[int, dict[str, tuple[float, float]]]], prior: dict[str, tuple[float, float]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for group, colour in zip(["overall", "payload", "link masses", "link lengths"], ["k", "C0", "C1", "C2"]):
        sizes = [s for s, _ in curve]
        ax.plot(sizes, [e[group][0] / prior[group][0] for _, e in curve], "o-", color=colour, label=group)
    ax.axhline(1.0, color="grey", lw=0.8, ls="--", label="prior's middle")
    ax.set_xscale("log")
    ax.set_xlabel("training robots")
    ax.set_ylabel("error / prior's middle")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
