"""The thesis experiment, reproduced: generate the three-beam dataset, train a 1-D CNN to
estimate beam length and mass from torque, angle, velocity and acceleration, set it beside least
squares on the dynamics regressor, with exact signals and with realistic sensing.

Run: python examples/thesis_swing/run.py [--train 10000] [--test 2000] [--epochs 40] [--seeds 2]
Prints the results table (mean relative error overall and by inertia quartile; one CNN row per
training seed) and writes it, with prediction-against-truth plots of the first seed, to docs/
(docs/thesis-swing-results.md and docs/img/thesis_*.png).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import experiment as ex  # noqa: E402

import aaria  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]

# A real robot's sensing: a 16-bit encoder with a little noise, velocity and acceleration
# differentiated from it at the 100 Hz output rate, torque sensing at 1 % of the 50 N·m peak.
REALISTIC = {
    "encoder_resolution": 2 * np.pi / 2**16,
    "encoder_noise": 5e-5,
    "derivatives": "differentiated",
    "effort_noise": 0.5,
}
# Both methods re-derive velocity and acceleration from the measured angle with a cubic
# Savitzky–Golay filter of this many samples (70 ms; longer windows blur the step's edges).
SG_WINDOW = 7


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--train", type=int, default=10_000)
    parser.add_argument("--test", type=int, default=2_000)
    parser.add_argument("--epochs", type=int, default=40)
    parser.add_argument("--seeds", type=int, default=2, help="CNN training seeds (one row each)")
    parser.add_argument("--out", default="data/thesis-swing", help="dataset directory")
    parser.add_argument("--docs", action="store_true", help="write docs/thesis-swing.md and the plots")
    args = parser.parse_args()
    n = args.train + args.test
    start = time.perf_counter()
    ds = aaria.datasets.load(aaria.datasets.generate("thesis-swing", n, args.out, seed=0))
    print(f"dataset: {n} episodes in {time.perf_counter() - start:.0f} s (or loaded)")
    truth, inertia = ex.targets(ds), ds.labels["axis_inertia"][:, 0]
    test = slice(args.train, n)
    noisy = ds.measure(sensing=REALISTIC)
    rows = []
    for sensing, data, window in (("exact", None, None), ("realistic", noisy, SG_WINDOW)):
        t = time.perf_counter()
        ls = ex.least_squares(ds, data, test, window=window)
        rows.append(("least squares", sensing, ex.quartile_table(ex.relative_errors(ls, truth[test]), inertia[test]), time.perf_counter() - t))
        x = ex.inputs(ds, data, window=window)
        fresh = None
        if data is not None:
            seeds = ds.labels["noise_seed"][: args.train]

            def fresh(epoch: int, seeds: np.ndarray = seeds) -> np.ndarray:
                noisy = ds.measure(slice(0, args.train), sensing=REALISTIC, noise_seeds=seeds + 7919 * epoch)
                return ex.inputs(ds, noisy, window=SG_WINDOW)

        for seed in range(args.seeds):
            t = time.perf_counter()
            trained = ex.train_cnn(x[: args.train], truth[: args.train], args.epochs, seed=seed, fresh_inputs=fresh)
            pred = trained.predict(x[test])
            rows.append((f"CNN, seed {seed}", sensing, ex.quartile_table(ex.relative_errors(pred, truth[test]), inertia[test]), time.perf_counter() - t))
            print(ex.table_row(list(rows[-1][:2]), rows[-1][2], rows[-1][3]), flush=True)
            if args.docs and seed == 0:
                plot(pred, truth[test], f"CNN, {sensing} sensing, {args.train} training beams", ROOT / "docs" / "img" / f"thesis_cnn_{sensing}.png")
    header = "| method | sensing | length, all | mass, all | length Q1 (lightest) | mass Q1 | length Q4 | mass Q4 | time |"
    lines = [header, "|---|---|---|---|---|---|---|---|---|"]
    for method, sensing, table, seconds in rows:
        lines.append(ex.table_row([method, sensing], table, seconds))
    print("\n".join(lines))
    if args.docs:
        (ROOT / "docs" / "thesis-swing-results.md").write_text(
            f"<!-- written by examples/thesis_swing/run.py --train {args.train} --test {args.test} --epochs {args.epochs} --seeds {args.seeds} --docs -->\n"
            + "\n".join(lines)
            + "\n"
        )


if __name__ == "__main__":
    main()
