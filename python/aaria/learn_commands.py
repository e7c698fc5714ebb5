"""``aaria fit`` and ``aaria evaluate``: train a learned estimator on a dataset directory and
score it on held-out episodes (:mod:`aaria.learn`; torch is imported only when they run)."""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

from aaria.errors import ArgumentError


def episode_range(text: str) -> slice:
    """``"0:10000"``, ``"10000:"``, ``":500"`` → a slice of episodes."""
    parts = text.split(":")
    try:
        if len(parts) != 2:
            raise ValueError
        start, stop = (int(p) if p.strip() else None for p in parts)
    except ValueError:
        raise ArgumentError(f"--episodes: a range start:stop such as 0:10000 or 10000:, got {text!r}") from None
    return slice(start, stop)


def _sensing(text: str | None) -> dict[str, Any] | None:
    if text is None:
        return None
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ArgumentError(f"--sensing: not JSON: {exc}") from exc
    if not isinstance(value, dict):
        raise ArgumentError("--sensing: a JSON object, a sensing section")
    return value


def fit(args: argparse.Namespace) -> int:
    """Trains an estimator and writes it to --out."""
    import aaria.learn

    ds = aaria.datasets.load(args.dataset)
    aaria.learn.check_writable(args.out)
    est = aaria.learn.fit(
        ds,
        args.targets,
        seed=args.seed,
        model=args.model,
        channels=args.channels,
        stride=args.stride,
        episodes=episode_range(args.episodes),
        epochs=args.epochs,
        budget=args.budget,
        sensing=_sensing(args.sensing),
        fresh_robots=args.fresh_robots,
        fresh_passes=args.fresh_passes,
        crop=args.crop,
        model_options={"moments": args.moments} if args.moments else None,
        progress=not args.quiet,
    )
    path = aaria.learn.save(est, args.out)
    h = est.history
    print(f"{path}: {est.kind} estimator of {', '.join(est.columns)} from {len(est.inputs.channels)} channels")
    best = min(h["val_loss"])
    print(f"{h['epochs']} epochs on {h['train_episodes']} episodes in {h['seconds']:.0f} s; best validation loss {best:.3g} (epoch {h['best_epoch']})")
    return 0


def evaluate(args: argparse.Namespace) -> int:
    """Scores an estimator on a dataset's episodes and prints the table."""
    import aaria.learn

    start = time.perf_counter()
    est = aaria.learn.load(args.model)
    ds = aaria.datasets.load(args.dataset)
    est.check(ds)
    episodes = episode_range(args.episodes)
    sensing = _sensing(args.sensing) if args.sensing is not None else json.loads(est.history.get("sensing", "null"))
    data = None if sensing is None else ds.measure(episodes, sensing=sensing)
    ev = aaria.learn.evaluate(est, ds, episodes, data=data, by=args.by)
    print(f"{len(ev.episodes)} episodes of {ds.path} in {time.perf_counter() - start:.1f} s")
    print(ev.table())
    return 0


def add_fit_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("dataset", help="a dataset directory (aaria generate)")
    p.add_argument("--targets", nargs="+", required=True, help="labels to estimate, e.g. length mass")
    p.add_argument("--out", default="aaria-estimator.pt", help="estimator file to write (default ./aaria-estimator.pt)")
    p.add_argument("--model", choices=["cnn", "in-context"], default="cnn", help="cnn (timed excitations) or in-context (every morphology)")
    p.add_argument("--channels", nargs="+", default=None, help="channel names or shell patterns (default all), e.g. '*.q0' '*.tau0'")
    p.add_argument("--stride", type=int, default=4, help="samples averaged into one network input (default 4)")
    p.add_argument("--episodes", default=":", help="training episodes start:stop (default all); a tenth is held out for validation")
    p.add_argument("--epochs", type=int, default=None, help="epochs (default: as many as the budget allows)")
    p.add_argument("--budget", type=float, default=None, help="seconds of training (default 600 without --epochs, none with it)")
    p.add_argument("--seed", type=int, default=0, help="seed of the initialisation, the split and the batches (default 0)")
    p.add_argument("--sensing", default=None, help="a JSON sensing section: train on the records measured so, fresh noise every epoch")
    p.add_argument("--fresh-robots", type=int, default=None, help="train every epoch on this many new robots of the dataset's spec, drawn into memory")
    p.add_argument("--fresh-passes", type=int, default=1, help="epochs each drawn set of --fresh-robots is trained on (default 1)")
    p.add_argument("--crop", type=float, default=1.0, help="fraction of a record each training batch reads, at a random offset (default 1: all)")
    p.add_argument("--moments", type=int, default=0, help="in-context model: per-sample features whose second moments it pools (default 0: none)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=fit)


def add_evaluate_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", help="an estimator file (aaria fit)")
    p.add_argument("dataset", help="a dataset directory of the spec the estimator was trained on")
    p.add_argument("--episodes", default=":", help="episodes to score, start:stop (default all)")
    p.add_argument("--by", default=None, help="label whose quartiles the table splits by (default the first target)")
    p.add_argument("--sensing", default=None, help="a JSON sensing section to measure the records with (default: the estimator's training sensing)")
    p.set_defaults(func=evaluate)
