"""Active identification on AariaActive-v0: train the in-context estimator on the environment's own
records (new robots every second epoch, under random excitations of every bandwidth from 0.5 to
50 Hz), then train SB3 PPO to choose the torques whose record that estimator reads best, and score
every policy on the leaderboard's 256 held-out robots (env seeds 50 000-50 255) beside the prior's
middle: rows of the identification leaderboard (docs/envs.md).

Run: python examples/active_identification.py [--estimator-epochs 24] [--fresh 8000]
         [--timesteps 1000000] [--ppo generic tuned] [--seeds 0] [--out data] [--retrain]
     python examples/active_identification.py --compare-excitations   (~16 min)

The estimator is written to OUT/active-estimator.pt and reused by later runs (``--retrain``
trains it again). Every score is the estimator's overall normalised error on one episode's record
of the policy (0 = exact; the prior's middle about 0.27), mean ± standard error over the robots.
"""

from __future__ import annotations

import argparse
import functools
import sys
import time
from pathlib import Path

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

import aaria
import aaria.active
import aaria.leaderboards.sysid
import aaria.learn
import aaria.sb3

#: The estimator's recipe: examples/learn_robots.py's in-context one (whole records, the
#: second-moment branch, each drawn set trained on twice).
MOMENTS, FRESH_PASSES = 32, 2
#: Env seeds of the estimator's base records (normalisation and the validation robots).
BASE_SEED, BASE_EPISODES = 0, 4000
#: PPO set-ups: the issue's generic one (SB3 defaults but the update shape), and one whose
#: discount reaches the episode's end (the reward comes on the 500th step).
PPO_SETUPS = {
    "generic": {"n_steps": 128, "batch_size": 1024, "learning_rate": 3e-4},
    "tuned": {"n_steps": 512, "batch_size": 2048, "learning_rate": 3e-4, "gamma": 0.999, "gae_lambda": 0.98},
}


def train_estimator(path: Path, epochs: int, fresh: int, seed: int = 0) -> aaria.learn.Estimator:
    base = aaria.active.record(episodes=BASE_EPISODES, seed=BASE_SEED)
    est = aaria.learn.fit(
        base,
        list(aaria.active.TARGETS),
        model="in-context",
        seed=seed,
        epochs=epochs,
        model_options={"moments": MOMENTS},
        fresh_robots=fresh,
        fresh_passes=FRESH_PASSES,
        draw=aaria.active.record,
        progress=sys.stderr.isatty(),
    )
    aaria.learn.save(est, path)
    return est


def train_ppo(estimator: aaria.learn.Estimator, setup: str, timesteps: int, seed: int) -> tuple[aaria.active.Policy, aaria.active.Policy]:
    """PPO's deterministic policy (the mean action) and its sampled one (the exploration it
    trained with)."""
    torch.manual_seed(seed)
    env = aaria.active.make_vec_env(estimator, n_envs=32, seed=seed)
    update = PPO_SETUPS[setup]
    if setup == "tuned":
        env = VecNormalize(env, gamma=update["gamma"])
    model = PPO("MlpPolicy", env, seed=seed, device="cpu", **update)
    model.learn(total_timesteps=timesteps)
    if isinstance(env, VecNormalize):
        env.training = False

    def sampled(obs: np.ndarray) -> np.ndarray:
        if isinstance(env, VecNormalize):
            obs = env.normalize_obs(obs)
        return np.asarray(model.predict(obs, deterministic=False)[0], np.float32)

    return aaria.sb3.model_policy(model), sampled


def compare_excitations(seed: int = 0) -> None:
    """Does excitation help a learned estimator? Small estimators (2 000 base records, 2 000 new
    robots an epoch, 6 epochs), each trained and scored (512 robots of env seeds 70 000 on) on
    records of one excitation, at the shipped motor speed and at four times it."""
    for speed in (2 * np.pi, 8 * np.pi):
        spec = aaria.load_spec(aaria.active.SPEC)
        spec["excitation"]["no_load_speed"] = {"revolute": speed, "prismatic": speed / (2 * np.pi)}
        for name, policy in (("no excitation", lambda obs: np.zeros((len(obs), 6), np.float32)), ("RandomExcitation", None)):
            draw = functools.partial(_record_with, policy=policy)
            t = time.perf_counter()
            est = aaria.learn.fit(
                draw(spec, 2000, seed=0), list(aaria.active.TARGETS), model="in-context", seed=seed, epochs=6, fresh_robots=2000, draw=draw, progress=False
            )
            errors = aaria.active.record_errors(est, draw(spec, 512, seed=70_000))
            stats = f"{errors['overall'].mean():.3f} ± {errors['overall'].std(ddof=1) / np.sqrt(512):.3f}"
            print(f"| {name} | ω₀ = {speed:.2f} rad/s | {stats} | {errors['prior'].mean():.3f} | {time.perf_counter() - t:.0f} s |", flush=True)


def _record_with(spec: dict, episodes: int, seed: int = 0, *, policy: aaria.active.Policy | None) -> aaria.datasets.Dataset:
    return aaria.active.record(spec, episodes, seed, policy=policy)


def row(name: str, errors: dict[str, np.ndarray], cells: list[str]) -> str:
    groups = ["payload", "link masses", "link lengths", "overall"]
    stats = [f"{errors[g].mean():.3f} ± {errors[g].std(ddof=1) / np.sqrt(errors[g].size):.3f}" for g in groups]
    ratio = errors["overall"].mean() / errors["prior"].mean()
    return "| " + " | ".join([name, *stats, f"{ratio:.2f}×", *cells]) + " |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--estimator-epochs", type=int, default=24)
    parser.add_argument("--fresh", type=int, default=8000, help="new robots per drawn set")
    parser.add_argument("--timesteps", type=int, default=1_000_000)
    parser.add_argument("--ppo", nargs="*", default=["generic", "tuned"], choices=sorted(PPO_SETUPS))
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--out", default="data")
    parser.add_argument("--retrain", action="store_true")
    parser.add_argument("--compare-excitations", action="store_true", help="only the small no-excitation / random-excitation estimators")
    args = parser.parse_args()
    torch.set_num_threads(1)
    if args.compare_excitations:
        compare_excitations()
        return
    path = Path(args.out) / "active-estimator.pt"
    path.parent.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    if args.retrain or not path.exists():
        estimator = train_estimator(path, args.estimator_epochs, args.fresh)
        print(f"estimator: {estimator.history['epochs']} epochs, {time.perf_counter() - start:.0f} s -> {path}", flush=True)
    estimator = aaria.learn.load(path)
    print("| policy | payload | link masses | link lengths | overall | / prior | training | wall time |")
    print("|---|---|---|---|---|---|---|---|")
    slots = 6
    held_out = aaria.active.record(episodes=aaria.leaderboards.sysid.HELD_OUT, seed=aaria.leaderboards.sysid.HELD_OUT_SEED)
    prior = aaria.active.prior_errors(held_out)
    print(row("prior's middle", {**prior, "prior": prior["overall"]}, ["none", "–"]), flush=True)
    print(row("random excitation (the estimator's training family)", aaria.active.record_errors(estimator, held_out), ["none", "–"]), flush=True)
    baselines = {
        "no excitation": lambda obs: np.zeros((len(obs), slots), np.float32),
        "random actions (uniform, every step)": aaria.sb3.random_policy(slots, seed=0),
    }
    for name, policy in baselines.items():
        t = time.perf_counter()
        print(row(name, aaria.active.score(policy, estimator), ["none", f"{time.perf_counter() - t:.0f} s"]), flush=True)
    for setup in args.ppo:
        for seed in args.seeds:
            t = time.perf_counter()
            mean, sampled = train_ppo(estimator, setup, args.timesteps, seed)
            cells = [f"{args.timesteps:,} steps", f"{time.perf_counter() - t:.0f} s"]
            print(row(f"PPO {setup}, seed {seed}, mean action", aaria.active.score(mean, estimator), cells), flush=True)
            print(row(f"PPO {setup}, seed {seed}, sampled actions", aaria.active.score(sampled, estimator), cells), flush=True)


if __name__ == "__main__":
    main()
