"""The identification leaderboard of Aaria-v1: how well each method states a robot's payload mass,
link masses and link lengths at the last step of an episode, on the same held-out robots (seeds
50 000–50 255), as the mean normalised error |estimate − truth| / (prior range) per group.

Methods:
- ``prior``: no excitation, every estimate at the middle of its prior range (the trivial baseline).
- ``random``: every action entry uniform in [-1, 1] (excitation and estimates).
- ``supervised``: the passive-data baseline: an MLP trained offline on ``aaria generate`` records
  of the aaria-v0 spec (random excitation), reading the mean and root mean square of every
  channel over the episode, the same statistics Aaria-v1 observes; tested on the records of the
  held-out robots (the dataset seeded 50 000 has them).
- ``ppo``: SB3 PPO with ``MlpPolicy`` on Aaria-v1 (``--ppo-steps`` per training seed).
- ``recurrent``: sb3-contrib ``RecurrentPPO`` with ``MlpLstmPolicy`` on the plain observation of
  Aaria-v0 (``--recurrent-steps`` per training seed).

Run: python benches/sysid.py [--methods prior,random,supervised,ppo,recurrent]
     [--ppo-steps 2000000] [--recurrent-steps 500000] [--seeds 0 1] [--train-episodes 8000]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import ppo_sysid as ppo_example  # noqa: E402

import aaria  # noqa: E402
import aaria.leaderboards.sysid  # noqa: E402

HELD_OUT_SEED, HELD_OUT = aaria.leaderboards.sysid.HELD_OUT_SEED, aaria.leaderboards.sysid.HELD_OUT
Policy = aaria.leaderboards.sysid.Policy


def train_ppo(steps: int, seed: int, env_id: str = "Aaria-v1") -> Policy:
    """The recipe of examples/ppo_sysid.py (PPO, 256 × 256 MlpPolicy, VecNormalize)."""
    import aaria.sb3

    return aaria.sb3.model_policy(ppo_example.train(steps, seed, env_id))


def train_recurrent(steps: int, seed: int, env_id: str = "Aaria-v0") -> Policy:
    """sb3-contrib RecurrentPPO with ``MlpLstmPolicy`` on the plain observation of `env_id`, the
    same update shape as :func:`train_ppo`; the returned policy carries the LSTM state through one
    evaluation episode (it starts a new episode on its first call)."""
    model = ppo_example.train(steps, seed, env_id, recurrent=True)
    env = model.get_env()
    memory: dict[str, object] = {"state": None}

    def act(obs: np.ndarray) -> np.ndarray:
        start = np.full(obs.shape[0], memory["state"] is None)
        actions, memory["state"] = model.predict(env.normalize_obs(obs), state=memory["state"], episode_start=start, deterministic=True)
        return np.asarray(actions, dtype=np.float32)

    return act


def record_features(spec: str, episodes: int, seed: int, out: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """``aaria generate`` records of `spec` reduced to per-episode features (mean and root mean
    square of every channel over the episode, and its last sample) and the identified quantities
    with their mask, as the env's ``info["parameters"]`` (episode `i` has the robot of env seed
    `seed + i`)."""
    path = aaria.datasets.generate(spec, episodes=episodes, seed=seed, out=out, progress=False)
    ds = aaria.datasets.load(path)
    parts = []
    for first in range(0, episodes, 256):  # 256 episodes at a time: the records stay float32 on disk
        block = np.asarray(ds.data[first : first + 256], dtype=np.float64)
        parts.append(np.concatenate([block.mean(1), np.sqrt((block**2).mean(1)), block[:, -1]], 1))
    features = np.concatenate(parts)
    labels = ds.labels
    joints = np.arange(6)[None, :] < labels["dof"][:, None]
    truth = np.concatenate([labels["payload_mass"][:, None], labels["mass"], labels["length"]], 1)
    mask = np.concatenate([np.ones((len(joints), 1), bool), joints, joints], 1)
    return features.astype(np.float32), {"parameters": truth, "parameters_mask": mask}


def train_supervised(features: np.ndarray, target: np.ndarray, mask: np.ndarray, seed: int, epochs: int = 60) -> Callable[[np.ndarray], np.ndarray]:
    """An MLP (256×256, tanh) from signed-log features to the normalised quantities, masked L1
    loss; returns the predictor (features → normalised quantities in [0, 1])."""
    import torch

    torch.manual_seed(seed)

    def squash(x: np.ndarray) -> np.ndarray:
        return np.sign(x) * np.log1p(np.abs(x))

    x = squash(features)
    mu, sd = x.mean(0), x.std(0) + 1e-6
    X, Y, W = (torch.tensor(a, dtype=torch.float32) for a in ((x - mu) / sd, target, mask))
    net = torch.nn.Sequential(torch.nn.Linear(X.shape[1], 256), torch.nn.Tanh(), torch.nn.Linear(256, 256), torch.nn.Tanh(), torch.nn.Linear(256, Y.shape[1]))
    opt = torch.optim.Adam(net.parameters(), 1e-3, weight_decay=1e-5)
    for _ in range(epochs):
        perm = torch.randperm(len(X))
        for i in range(0, len(X), 128):
            idx = perm[i : i + 128]
            loss = ((net(X[idx]) - Y[idx]).abs() * W[idx]).sum() / W[idx].sum()
            opt.zero_grad()
            loss.backward()
            opt.step()

    def predict(f: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return net(torch.tensor((squash(f) - mu) / sd, dtype=torch.float32)).numpy()

    return predict


def supervised_runs(train_episodes: int, seeds: list[int]) -> list[dict[str, np.ndarray]]:
    """The passive-data baseline trained with each of `seeds` on the same `train_episodes`
    records (dataset seed 0: robots of env seeds 0, 1, …) and scored on the held-out robots'
    records."""
    with tempfile.TemporaryDirectory() as tmp:
        train_x, train = record_features("aaria-v0", train_episodes, 0, Path(tmp) / "train")
        test_x, test = record_features("aaria-v0", HELD_OUT, HELD_OUT_SEED, Path(tmp) / "test")
    venv = aaria.AariaVectorEnv(1, spec="aaria-v0")
    low, high = (np.asarray(venv.labels(0)[k]) for k in ("prior_low", "prior_high"))
    target = ((train["parameters"] - low) / (high - low)).astype(np.float32)
    runs = []
    for seed in seeds:
        predict = train_supervised(train_x, target, train["parameters_mask"].astype(np.float32), seed)
        estimates = low + np.clip(predict(test_x), 0.0, 1.0) * (high - low)
        runs.append(aaria.leaderboards.sysid.group_errors(estimates, test["parameters"], test["parameters_mask"].astype(float), low, high))
    return runs


def row(name: str, runs: list[dict[str, np.ndarray]], seconds: float, budget: str) -> str:
    """A markdown row: mean ± standard error over robots (pooled over training seeds) per group."""
    cells = []
    for key in ["payload", "link masses", "link lengths", "overall"]:
        values = np.concatenate([r[key] for r in runs])
        cells.append(f"{values.mean():.3f} ± {values.std(ddof=1) / np.sqrt(values.size):.3f}")
    return f"| {name} | " + " | ".join(cells) + f" | {budget} | {seconds:.0f} s |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--methods", default="prior,random,supervised,ppo,recurrent")
    parser.add_argument("--ppo-steps", type=int, default=2_000_000)
    parser.add_argument("--recurrent-steps", type=int, default=500_000)
    parser.add_argument("--train-episodes", type=int, default=8000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--env", default="Aaria-v1")
    args = parser.parse_args()
    print("| method | payload | link masses | link lengths | overall | training budget | wall time |")
    print("|---|---|---|---|---|---|---|")
    for method in args.methods.split(","):
        start = time.perf_counter()
        if method == "prior":
            runs, budget = [aaria.leaderboards.sysid.score(aaria.leaderboards.sysid.prior_middle, args.env)], "none"
        elif method == "random":
            runs, budget = [aaria.leaderboards.sysid.score(aaria.leaderboards.sysid.random_policy(), args.env)], "none"
        elif method == "supervised":
            runs, budget = supervised_runs(args.train_episodes, args.seeds), f"{args.train_episodes} episodes × {len(args.seeds)} seeds"
        elif method == "ppo":
            runs = [aaria.leaderboards.sysid.score(train_ppo(args.ppo_steps, s, args.env), args.env) for s in args.seeds]
            budget = f"{args.ppo_steps:,} steps × {len(args.seeds)} seeds"
        elif method == "recurrent":
            runs = [aaria.leaderboards.sysid.score(train_recurrent(args.recurrent_steps, s), "Aaria-v0") for s in args.seeds]
            budget = f"{args.recurrent_steps:,} steps × {len(args.seeds)} seeds"
        else:
            raise SystemExit(f"unknown method {method!r}")
        print(row(method, runs, time.perf_counter() - start, budget), flush=True)


if __name__ == "__main__":
    main()
