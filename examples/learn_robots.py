"""One learned model for every morphology of `aaria-v0`: `aaria.learn`'s in-context estimator
reads one passive record of a random 1–6-joint robot (the shipped random-torque excitation, 5 s
at 100 Hz, efforts, joint states and 12 IMUs) with the robot's joint types as context, and states
its payload mass, link masses and link lengths.

Scored as the identification leaderboard scores (docs/envs.md, `aaria.leaderboards.sysid.group_errors`): the
mean |estimate − truth| / prior range per group and overall, on the held-out robots of the
dataset seeded 50 000 (the leaderboard's robots are its first 256), beside the prior's middle.
Trained once per training-set size (the first N episodes of the training dataset, seed 0), so the
error's dependence on the data shows; one row per size and training seed.

Run: python examples/learn_robots.py [--sizes 1000 8000 32000] [--fresh 8000] [--test 1000]
         [--budget 600 | --epochs 240 30 12] [--seeds 0] [--classical] [--workers 2] [--out data] [--docs]

`--fresh N` adds a model trained on N robots never seen in every epoch (`aaria.learn.fit`'s
``fresh_robots``, drawn into memory): a fixed set of robots is learned by heart within a few
epochs, new ones every epoch are not. The records carry the tool position
(``sensing.tool_position``, as the environments' observations do).

`--classical` adds the classical row on the same robots, their records generated again with the
tool position (``sensing.tool_position``): the MDH table by kinematic calibration from the joint
angles and the tool position (`aaria.calibration.geometric_fit`), the densities, payload mass
and damping by least squares on its regressor.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import aaria
import aaria.leaderboards.sysid
import aaria.learn
import aaria.specs

ROOT = Path(__file__).resolve().parents[1]
TARGETS = ["payload_mass", "mass", "length"]  # the columns of Aaria-v1's 13 estimates, in order
TEST_SEED = aaria.leaderboards.sysid.HELD_OUT_SEED
#: The recipe of the in-context rows, chosen on validation robots of the training seeds (episodes
#: 30 000-30 999 of the training data, never trained on), never on the held-out ones: whole records
#: (random windows did worse), the second-moment branch and each drawn set trained on twice.
CROP, MOMENTS, WEIGHT_DECAY, FRESH_PASSES = 1.0, 32, 1e-4, 2


def prior_range() -> tuple[np.ndarray, np.ndarray]:
    """Aaria-v1's prior range of each of its 13 estimates (``info["prior_low"]``, ``prior_high``)."""
    _, info = gym.make("Aaria-v1").reset(seed=0)
    return np.asarray(info["prior_low"]), np.asarray(info["prior_high"])


def score(estimate: np.ndarray, truth: np.ndarray, mask: np.ndarray, low: np.ndarray, high: np.ndarray) -> dict[str, float]:
    """Group errors (:func:`aaria.leaderboards.sysid.group_errors`), each with its standard error over robots."""
    errors = aaria.leaderboards.sysid.group_errors(estimate, truth, mask.astype(float), low, high)
    return {k: (float(v.mean()), float(v.std(ddof=1) / np.sqrt(v.size))) for k, v in errors.items()}


def row(name: str, errors: dict[str, tuple[float, float]], cells: list[str]) -> str:
    groups = ["payload", "link masses", "link lengths", "overall"]
    return "| " + " | ".join([name, *[f"{errors[g][0]:.3f} ± {errors[g][1]:.3f}" for g in groups], *cells]) + " |"


def classical(dataset: aaria.datasets.Dataset, episodes: np.ndarray, spec: dict) -> np.ndarray:
    """The classical estimate of Aaria-v1's 13 quantities for each episode: the MDH table by
    kinematic calibration from the joint angles and the tool position, then the link densities,
    payload mass and damping by least squares on the regressor of that table; masses from the
    densities, lengths from the table. Only the record and the spec's fixed values (link
    sections, the ranges of the drawn values) are read, no label."""
    import aaria.calibration
    import aaria.identify

    section = {k: v for k, v in spec["robot"]["joints"][0]["link"].items() if k != "density"}
    bounds = {"a": (0.1, 0.5), "d": (0.0, 0.3)}  # the ranges the spec draws a (and the tool's a) and d from
    estimates = np.zeros((len(episodes), 13))
    for row, e in enumerate(episodes):
        types = [{1: "revolute", 2: "prismatic"}[int(t)] for t in dataset.labels["joint_type"][e] if t in (1, 2)]
        n = len(types)
        record = dataset.data[e]
        q, qd, qdd, tau = (record[:, [dataset.channel(f"random.{x}{k}") for k in range(n)]].astype(np.float64) for x in ("q", "qd", "qdd", "tau"))
        tool = record[:, [dataset.channel(f"random.tool_{a}") for a in "xyz"]].astype(np.float64)
        limits = {"prismatic": {"limits": [-0.3, 0.3]}, "revolute": {}}  # the spec's prismatic limits
        template = {
            "joints": [{"type": t, "alpha": 0.0, "a": 0.2, "theta": 0.0, "d": 0.0, "link": {"density": 1.0, **section}, **limits[t]} for t in types],
            "tool": {"a": 0.2},
            "payload": {"mass": 0.0},
            "gravity": spec["robot"]["gravity"],
        }
        free = [("alpha", "a", "d") if t == "revolute" else ("alpha", "a") for t in types]
        rows = aaria.identify.away_from_limits(aaria.Robot.from_json(template), q)  # no limit force in these
        fitted = aaria.calibration.geometric_fit(template, q, qd, qdd, tau, tool, rows=rows, free=free, bounds=bounds).description
        unit, _ = aaria.identify.geometric_columns(fitted)
        density = np.array([j["link"]["density"] for j in fitted["joints"]])
        masses = density * unit[np.arange(n), 10 * np.arange(n)]
        lengths = [abs(fitted["joints"][k + 1]["a"]) for k in range(n - 1)] + [abs(fitted["tool"]["a"])]
        estimates[row, 0] = fitted["payload"]["mass"]
        estimates[row, 1 : 1 + n] = masses
        estimates[row, 7 : 7 + n] = lengths
    return estimates


def with_tool(episodes: int, out: Path, seed: int) -> aaria.datasets.Dataset:
    """`aaria generate aaria-v0` with the tool position recorded too (``sensing.tool_position``):
    for a seed, the same robots and motions as the shipped spec's, three channels more (the
    observations of the environments carry the tool position as well)."""
    spec = aaria.specs.load_spec("aaria-v0")
    spec["sensing"] = {**spec.get("sensing", {}), "tool_position": True}
    return aaria.datasets.load(aaria.datasets.generate(spec, episodes, out, seed=seed, progress=sys.stderr.isatty()))


def classical_rows(tool: aaria.datasets.Dataset, episodes: np.ndarray, workers: int) -> np.ndarray:
    """:func:`classical` over `episodes`, in `workers` processes."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    spec = aaria.specs.load_spec("aaria-v0")
    chunks = np.array_split(episodes, max(1, 4 * workers))
    # Fresh interpreters: a process forked from this one, whose native thread pools have run
    # (the dataset generation above), can inherit a lock held by a thread it does not have.
    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        parts = pool.map(_classical_chunk, [str(tool.path)] * len(chunks), chunks, [spec] * len(chunks))
        return np.concatenate(list(parts))


def _classical_chunk(path: str, episodes: np.ndarray, spec: dict) -> np.ndarray:
    return classical(aaria.datasets.load(path), episodes, spec)


def in_context_rows(args: argparse.Namespace, test: aaria.datasets.Dataset, episodes: np.ndarray, truth, mask, low, high) -> tuple[list[str], list]:
    """One trained model per training-set size and seed (and with `--fresh`, one per seed on new
    robots every epoch): the table rows and the curve of (distinct robots, errors, fresh)."""
    if not args.sizes and not args.fresh:
        return [], []
    if args.epochs is not None and len(args.epochs) != len(args.sizes) + bool(args.fresh):
        raise SystemExit("--epochs: give one per --sizes entry (and one more for --fresh)")
    train = with_tool(args.pool or max([*args.sizes, args.fresh or 0]), Path(args.out) / "aaria-v0-train-tool", seed=0)
    runs = [(size, None) for size in args.sizes] + ([(args.fresh, args.fresh)] if args.fresh else [])
    lines, curve = [], []
    for i, (size, fresh) in enumerate(runs):
        for seed in args.seeds:
            t = time.perf_counter()
            est = aaria.learn.fit(
                train,
                TARGETS,
                model="in-context",
                episodes=slice(0, size),
                seed=seed,
                budget=None if args.epochs else args.budget,
                epochs=args.epochs[i] if args.epochs else None,
                stride=args.stride,
                crop=args.crop,
                weight_decay=args.weight_decay,
                model_options={"moments": args.moments} if args.moments else None,
                fresh_noise=False,
                fresh_robots=fresh,
                fresh_passes=args.fresh_passes,
                progress=sys.stderr.isatty(),
            )
            errors = score(est.predict(test, episodes), truth, mask, low, high)
            seen = size if fresh is None else fresh * -(-est.history["epochs"] // args.fresh_passes)
            robots = f"{size:,}" if fresh is None else f"{seen:,} ({fresh:,} new every {args.fresh_passes} epochs)"
            lines.append(row(f"in-context, seed {seed}", errors, [robots, str(est.history["epochs"]), f"{time.perf_counter() - t:.0f} s"]))
            curve.append((seen, errors, fresh is not None))
            print(lines[-1], flush=True)
    return lines, curve


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="*", default=[1000, 8000, 32000], help="training-set sizes (none: no learned rows)")
    parser.add_argument("--pool", type=int, default=None, help="training episodes generated (default the largest size)")
    parser.add_argument("--test", type=int, default=1000, help="held-out robots (dataset seed 50 000)")
    parser.add_argument("--budget", type=float, default=600.0, help="seconds of training per model")
    parser.add_argument("--epochs", type=int, nargs="+", default=None, help="epochs per model, one per size (bounds the runs instead of --budget)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--stride", type=int, default=4, help="samples averaged into one network input")
    parser.add_argument("--fresh", type=int, default=None, help="also train on this many new robots every epoch (aaria.learn.fit's fresh_robots)")
    parser.add_argument("--fresh-passes", type=int, default=FRESH_PASSES, help="epochs each drawn set of --fresh robots is trained on")
    parser.add_argument("--crop", type=float, default=CROP, help="fraction of a record each training batch reads (random windows)")
    parser.add_argument("--moments", type=int, default=MOMENTS, help="per-sample features whose second moments the model pools (0: none)")
    parser.add_argument("--weight-decay", type=float, default=WEIGHT_DECAY, help="AdamW's weight decay")
    parser.add_argument("--classical", action="store_true", help="add the classical row (kinematic calibration, then least squares)")
    parser.add_argument("--workers", type=int, default=2, help="processes for the classical row")
    parser.add_argument("--out", default="data")
    parser.add_argument("--docs", action="store_true", help="write docs/learn-robots-results.md and docs/img/learn_robots.png")
    parser.add_argument("--replot", action="store_true", help="only redraw docs/img/learn_robots.png from docs/learn-robots-results.md")
    args = parser.parse_args()
    if args.replot:
        replot(ROOT / "docs" / "learn-robots-results.md", ROOT / "docs" / "img" / "learn_robots.png")
        return
    test = with_tool(args.test, Path(args.out) / "aaria-v0-test-tool", seed=TEST_SEED)
    low, high = prior_range()
    episodes = np.flatnonzero(aaria.learn.records.usable(test, np.arange(len(test))))
    truth, mask = aaria.learn.records.read_targets(test, TARGETS, episodes)
    lines = ["| method | payload | link masses | link lengths | overall | training robots | epochs | time |", "|---" * 8 + "|"]
    prior = score(np.broadcast_to((low + high) / 2, truth.shape), truth, mask, low, high)
    lines.append(row("prior's middle", prior, ["–", "–", "–"]))
    print(lines[-1], flush=True)
    if args.classical:
        t = time.perf_counter()
        estimates = classical_rows(test, episodes, args.workers)
        lines.append(row("classical: calibration + least squares", score(estimates, truth, mask, low, high), ["–", "–", f"{time.perf_counter() - t:.0f} s"]))
        print(lines[-1], flush=True)
    learned, curve = in_context_rows(args, test, episodes, truth, mask, low, high)
    lines += learned
    print("\n".join(lines))
    if args.docs:
        budget = f"--epochs {' '.join(map(str, args.epochs))}" if args.epochs else f"--budget {args.budget:g}"
        flags = " --classical" if args.classical else ""
        flags += f" --fresh {args.fresh} --fresh-passes {args.fresh_passes}" if args.fresh else ""
        command = f"python examples/learn_robots.py --sizes {' '.join(map(str, args.sizes))} --test {args.test} {budget} --seeds {' '.join(map(str, args.seeds))}{flags} --docs"
        (ROOT / "docs" / "learn-robots-results.md").write_text(f"<!-- written by {command} -->\n" + "\n".join(lines) + "\n")
        if curve:
            plot(curve, prior, ROOT / "docs" / "img" / "learn_robots.png")


def replot(results: Path, picture: Path) -> None:
    """The picture of the rows of `results` (a file `--docs` wrote): the prior's middle and every
    in-context row, at its count of distinct training robots."""
    groups = ["payload", "link masses", "link lengths", "overall"]
    prior, curve = None, []
    for line in results.read_text().splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) != 8 or not cells[1][:1].isdigit():
            continue
        errors = {g: (float(c.split("±")[0]), float(c.split("±")[1])) for g, c in zip(groups, cells[1:5])}
        if cells[0] == "prior's middle":
            prior = errors
        elif cells[0].startswith("in-context"):
            curve.append((int(cells[5].split()[0].replace(",", "")), errors, "new" in cells[5]))
    if prior is None or not curve:
        raise SystemExit(f"{results}: no prior's middle or in-context rows")
    plot(curve, prior, picture)


def plot(curve: list[tuple[int, dict[str, tuple[float, float]], bool]], prior: dict[str, tuple[float, float]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4))
    for group, colour in zip(["overall", "payload", "link masses", "link lengths"], ["k", "C0", "C1", "C2"]):
        fixed = sorted((n, e[group][0] / prior[group][0]) for n, e, fresh in curve if not fresh)
        if fixed:
            ax.plot(*zip(*fixed), "o-", color=colour, label=group)
        new = [(n, e[group][0] / prior[group][0]) for n, e, fresh in curve if fresh]
        if new:
            ax.plot(*zip(*new), "*", ms=12, color=colour, label="new robots drawn while training" if group == "overall" else None)
    ax.axhline(1.0, color="grey", lw=0.8, ls="--", label="prior's middle")
    ax.set_xscale("log")
    ax.set_xlabel("distinct training robots")
    ax.set_ylabel("error / prior's middle")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
