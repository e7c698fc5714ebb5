"""The thesis experiment, reproduced and beaten: generate the three-beam dataset, train
`aaria.learn`'s 1-D CNN to estimate beam length and mass, set it beside least squares on the
dynamics regressor, with exact signals, with realistic sensing at the shipped 100 Hz, and from
the IMUs alone (two ADIS16485 per beam at fixed distances from the joint, with the commanded
torque; no joint encoder).

Every learned row is one training seed: trained on the first `--train` beams (a tenth of them
held out for validation), scored on the `--test` beams after them, never seen in training.

Run: python examples/thesis_swing/run.py [--train 10000] [--test 2000] [--budget 300] [--seeds 3]
         [--conditions exact realistic imu] [--docs]
Prints the results table (mean relative error overall and by inertia quartile) and with --docs
writes it to docs/thesis-swing-results.md, with prediction-against-truth plots of seed 0.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import experiment as ex  # noqa: E402
import imu_only  # noqa: E402

import aaria  # noqa: E402
import aaria.learn  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]

# A real robot's sensing: a 16-bit encoder with a little noise, velocity and acceleration
# differentiated from it at the 100 Hz output rate, torque sensing at 1 % of the 50 N·m peak.
REALISTIC = {
    "encoder_resolution": 2 * np.pi / 2**16,
    "encoder_noise": 5e-5,
    "derivatives": "differentiated",
    "effort_noise": 0.5,
}
# Least squares re-derives velocity and acceleration from the measured angle with a cubic
# Savitzky–Golay filter of this many samples (70 ms; longer windows blur the step's edges).
SG_WINDOW = 7
#: Per condition: the dataset's spec, the channels the network reads, the sensing it is measured with.
CONDITIONS: dict[str, dict[str, Any]] = {
    "exact": {"spec": "thesis-swing", "channels": None, "sensing": None},
    "realistic": {"spec": "thesis-swing", "channels": None, "sensing": REALISTIC},
    "imu": {"spec": "imu", "channels": ["*.tau0", "*.imu*"], "sensing": None},
}


def plot(pred: np.ndarray, truth: np.ndarray, title: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 4))
    for ax, k, name in zip(axes, range(2), ("length [m]", "mass [kg]")):
        ax.plot(truth[:, k], pred[:, k], ".", ms=2, alpha=0.5)
        lo, hi = truth[:, k].min(), truth[:, k].max()
        ax.plot([lo, hi], [lo, hi], "k-", lw=0.8)
        ax.set_xlabel(f"true {name}")
        ax.set_ylabel(f"estimated {name}")
    fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def dataset(condition: str, n: int, out: Path) -> aaria.datasets.Dataset:
    """The condition's dataset of `n` beams (dataset seed 0), generated or loaded."""
    if CONDITIONS[condition]["spec"] == "imu":
        return aaria.datasets.load(aaria.datasets.generate(imu_only.imu_spec("distances"), n, out / "thesis-swing-imu-distances", seed=0))
    return aaria.datasets.load(aaria.datasets.generate("thesis-swing", n, out / "thesis-swing", seed=0))


def least_squares_row(ds: aaria.datasets.Dataset, condition: str, test: slice) -> tuple[str, str, list[tuple[str, float, float]], str, float]:
    t = time.perf_counter()
    sensing = CONDITIONS[condition]["sensing"]
    data = None if sensing is None else ds.measure(sensing=sensing)
    ls = ex.least_squares(ds, data, test, window=None if sensing is None else SG_WINDOW)
    table = ex.quartile_table(ex.relative_errors(ls, ex.targets(ds)[test]), ds.labels["axis_inertia"][test, 0])
    return ("least squares", condition, table, "—", time.perf_counter() - t)


def learned_row(ds: aaria.datasets.Dataset, condition: str, train: int, test: slice, budget: float, seed: int, plots: bool) -> tuple[Any, ...]:
    """Trains seed `seed` on the first `train` beams and scores it on `test`."""
    t = time.perf_counter()
    c = CONDITIONS[condition]
    est = aaria.learn.fit(
        ds, ["length", "mass"], episodes=slice(0, train), seed=seed, budget=budget, channels=c["channels"], sensing=c["sensing"], progress=sys.stderr.isatty()
    )
    episodes = np.arange(len(ds))[test]
    data = None if c["sensing"] is None else ds.measure(episodes, sensing=c["sensing"])
    ev = aaria.learn.evaluate(est, ds, episodes, data=data, by="axis_inertia")
    err = ev.relative_error()
    table = ex.quartile_table(err, ev.key)
    if plots and seed == 0:
        plot(ev.estimate, ev.truth, f"aaria.learn CNN, {condition}, {train} training beams", ROOT / "docs" / "img" / f"thesis_cnn_{condition}.png")
    return (f"CNN, seed {seed}", condition, table, str(est.history["epochs"]), time.perf_counter() - t)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--train", type=int, default=10_000)
    parser.add_argument("--test", type=int, default=2_000)
    parser.add_argument("--budget", type=float, default=300.0, help="seconds of training per seed")
    parser.add_argument("--seeds", type=int, default=3, help="training seeds (one row each)")
    parser.add_argument("--conditions", nargs="+", choices=list(CONDITIONS), default=list(CONDITIONS))
    parser.add_argument("--out", default="data", help="parent directory of the datasets")
    parser.add_argument("--docs", action="store_true", help="write docs/thesis-swing-results.md and the plots")
    args = parser.parse_args()
    n = args.train + args.test
    test = slice(args.train, n)
    header = "| method | sensing | length, all | mass, all | length Q1 (lightest) | mass Q1 | length Q4 | mass Q4 | epochs | time |"
    lines = [header, "|---" * 10 + "|"]
    for condition in args.conditions:
        ds = dataset(condition, n, Path(args.out))
        rows = [least_squares_row(ds, condition, test)] if condition != "imu" else []
        rows += [learned_row(ds, condition, args.train, test, args.budget, seed, args.docs) for seed in range(args.seeds)]
        for method, sensing, table, epochs, seconds in rows:
            lines.append(ex.table_row([method, sensing], table, seconds).replace(f" | {seconds:.0f} s |", f" | {epochs} | {seconds:.0f} s |"))
            print(lines[-1], flush=True)
    print("\n".join(lines))
    if args.docs:
        command = f"examples/thesis_swing/run.py --train {args.train} --test {args.test} --budget {args.budget:g} --seeds {args.seeds} --docs"
        (ROOT / "docs" / "thesis-swing-results.md").write_text(f"<!-- written by {command} -->\n" + "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
