"""Which summaries of an episode carry the evidence of a robot's masses and lengths: the probe
behind Aaria-v1's observation (docs/envs.md, *Aaria-v1*).

Random-excitation episodes of Aaria-v0 (torques uniform in [-1, 1] every control step), summarised
at the last step by each candidate feature set; an MLP (256 × 256, tanh, masked L1, 60 epochs)
fitted on the training robots maps the features to the normalised quantities; the score is the
leaderboard's mean normalised error on other robots (the prior's middle: about 0.265).

Run: python benches/sysid_features.py [--train 4000] [--test 1000]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from sysid import train_supervised  # noqa: E402

import aaria  # noqa: E402
import aaria.leaderboards.sysid  # noqa: E402

PARTS = ["q", "qd", "qdd", "effort", "mask", "tool", "imu", "imu_mask"]
MOMENT_PARTS = ["q", "qd", "effort", "tool", "imu"]


def joint_fit(a: np.ndarray, b: np.ndarray, samples: int) -> np.ndarray:
    """Per joint, the ridge least-squares coefficients of its effort on [qdd of every joint, its
    qd, 1, cos q, sin q] from the accumulated normal equations."""
    eye = 1e-3 * np.eye(a.shape[-1])
    return np.linalg.solve(a / samples + eye, (b / samples)[..., None])[..., 0].reshape(len(a), -1)


def collect(episodes: int, seed: int) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Feature sets at the last step of one random-excitation episode per robot, and labels."""
    venv = aaria.AariaVectorEnv(num_envs=episodes, spec="aaria-v0", observation=PARTS, autoreset_mode="Disabled")
    obs, _ = venv.reset(seed=seed)
    layout = venv.layout
    labels = [venv.labels(i) for i in range(episodes)]
    rng = np.random.default_rng(seed)
    a = np.zeros((episodes, 6, 10, 10))
    b = np.zeros((episodes, 6, 10))
    total = {p: np.zeros((episodes, layout[p][1] - layout[p][0])) for p in MOMENT_PARTS}
    total_sq = {p: np.zeros_like(v) for p, v in total.items()}
    done, samples = np.zeros(episodes, bool), 0
    while not done.all():
        action = np.zeros((episodes, 19), np.float32)
        action[:, :6] = rng.uniform(-1, 1, (episodes, 6))
        obs, _, terminated, truncated, _ = venv.step(action)
        done, samples = terminated | truncated, samples + 1
        part = {p: obs[:, slice(*layout[p])].astype(np.float64) for p in PARTS}
        for j in range(6):
            phi = np.concatenate(
                [part["qdd"], part["qd"][:, j : j + 1], np.ones((episodes, 1)), np.cos(part["q"][:, j : j + 1]), np.sin(part["q"][:, j : j + 1])], 1
            )
            phi *= part["mask"][:, j : j + 1]
            a[:, j] += phi[:, :, None] * phi[:, None, :]
            b[:, j] += phi * part["effort"][:, j : j + 1]
        for p in MOMENT_PARTS:
            total[p] += part[p]
            total_sq[p] += part[p] ** 2
    mean = {p: v / samples for p, v in total.items()}
    rms = {p: np.sqrt(v / samples) for p, v in total_sq.items()}
    cat = np.concatenate
    features = {
        "the last observation": obs,
        "mean and rms of the IMU channels": cat([mean["imu"], rms["imu"]], 1),
        "... and of the efforts and the tool": cat([mean["imu"], rms["imu"], rms["effort"], mean["tool"], rms["tool"]], 1),
        "per-joint effort fits, IMU, effort and tool moments": cat(
            [joint_fit(a, b, samples), mean["imu"], rms["imu"], rms["effort"], mean["tool"], rms["tool"]], 1
        ),
        "Aaria-v1's statistics (mean, rms of q, qd, effort, tool, imu)": cat([mean[p] for p in MOMENT_PARTS] + [rms[p] for p in MOMENT_PARTS], 1),
    }
    truth = np.array([lab["parameters"] for lab in labels])
    mask = np.array([lab["parameters_mask"] for lab in labels], dtype=float)
    bounds = {"low": np.asarray(labels[0]["prior_low"]), "high": np.asarray(labels[0]["prior_high"])}
    return {k: v.astype(np.float32) for k, v in features.items()}, {"truth": truth, "mask": mask, **bounds}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--train", type=int, default=4000)
    parser.add_argument("--test", type=int, default=1000)
    args = parser.parse_args()
    start = time.perf_counter()
    train_x, train = collect(args.train, 100_000)
    test_x, test = collect(args.test, aaria.leaderboards.sysid.HELD_OUT_SEED)
    low, high = test["low"], test["high"]
    middle = np.broadcast_to((low + high) / 2, test["truth"].shape)
    prior = aaria.leaderboards.sysid.group_errors(middle, test["truth"], test["mask"], low, high)["overall"].mean()
    print(f"{args.train} training / {args.test} test robots; prior's middle: {prior:.3f}")
    target = ((train["truth"] - low) / (high - low)).astype(np.float32)
    for name, x in train_x.items():
        predict = train_supervised(x, target, train["mask"].astype(np.float32), seed=0)
        estimates = low + np.clip(predict(test_x[name]), 0, 1) * (high - low)
        errors = aaria.leaderboards.sysid.group_errors(estimates, test["truth"], test["mask"], low, high)
        groups = ", ".join(f"{k} {v.mean():.3f}" for k, v in errors.items())
        print(f"{name}: {groups}")
    print(f"{time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
