"""The aaria command: simulate random robot manipulators, write datasets of their motion, fit
estimators that identify them, and draw, drive and export them."""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

import aaria
from aaria._json import is_json_text
from aaria.errors import ArgumentError


def _dh_table(robot: aaria.Robot) -> str:
    desc = json.loads(robot.to_json())
    lines = [f"{'#':>2} {'type':<9} {'control':<7} {'alpha':>7} {'a':>6} {'theta':>7} {'d':>6} {'damping':>8}"]
    for i, j in enumerate(desc["joints"], start=1):
        lines.append(
            f"{i:>2} {j['type']:<9} {j.get('control', 'torque'):<7} {j.get('alpha', 0.0):>7.3f} "
            f"{j.get('a', 0.0):>6.2f} {j.get('theta', 0.0):>7.3f} {j.get('d', 0.0):>6.2f} {j.get('damping', 0.0):>8.2f}"
        )
    tool = desc.get("tool", {})
    payload = desc.get("payload", {})
    lines.append(f"tool a = {tool.get('a', 0.0):.2f} m, payload {payload.get('mass', 0.0):.1f} kg")
    return "\n".join(lines)


def demo(args: argparse.Namespace) -> int:
    """Runs one episode of a spec's environment on a batch of random robots (the native vector
    env) and prints the first robot, its observation layout, its motion, scores and speed."""
    venv = aaria.AariaVectorEnv(num_envs=args.envs, spec=args.spec)
    obs, _ = venv.reset(seed=args.seed)
    labels = venv.labels(0)
    robot = aaria.Robot.from_json(labels["robot"])
    layout = venv.layout
    steps = venv.native.episode_steps
    control_dt = float(venv.native.control_dt)
    print(f"Aaria {aaria.__version__}: {args.envs} robots from {args.spec}, seeds {args.seed}..{args.seed + args.envs - 1}")
    print(f"robot {args.seed} ({robot.dof} joints):")
    print(_dh_table(robot))
    print("observation: " + ", ".join(f"{name} {start}:{end}" for name, (start, end) in layout.items()))
    dim = venv.single_action_space.shape[0]
    t = np.arange(steps)[:, None, None] * control_dt
    phase = np.random.default_rng(args.seed).uniform(0, 2 * np.pi, (1, args.envs, dim))
    actions = (0.5 * np.sin(2 * np.pi * 0.5 * t + phase)).astype(np.float32)  # a gentle excitation
    returns = np.zeros(args.envs)
    q_slice, tool_slice = slice(*layout["q"]), slice(*layout["tool"])
    print(f"\n{'t [s]':>6}  {'tool x y z [m]':>22}  q [rad or m] of robot {args.seed}")
    start = time.perf_counter()
    for k in range(steps):
        if k % max(1, steps // 10) == 0:
            x = " ".join(f"{v:+.3f}" for v in obs[0, tool_slice])
            q = " ".join(f"{v:+.3f}" for v in obs[0, q_slice][: robot.dof])
            print(f"{k * control_dt:6.2f}  {x:>22}  {q}")
        obs, reward, _, _, _ = venv.step(actions[k])
        returns += reward
    elapsed = time.perf_counter() - start
    print(f"\nmean return {returns.mean():.2f} (min {returns.min():.2f}, max {returns.max():.2f}) over {args.envs} robots")
    print(
        f"{steps * args.envs} env steps in {elapsed:.2f} s: {steps * args.envs / elapsed:,.0f} env steps/s, {steps * control_dt * args.envs / elapsed:,.0f}x real time"
    )
    return 0


def _robot_argument(text: str | None) -> Any:
    """`--robot`: a preset name, or a JSON robot section (``{"preset": ..., "randomise": ...}``)."""
    if text is None or not is_json_text(text):
        return text
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise ArgumentError(f"--robot: not JSON: {exc}") from exc


def _manifest_state(out: str) -> tuple[int, int] | None:
    """When `out` holds a complete dataset, its manifest's modification time and size (a rewrite
    changes them); otherwise None."""
    from pathlib import Path

    manifest = Path(out) / "manifest.json"
    try:
        if json.loads(manifest.read_text(encoding="utf-8")).get("status") != "complete":
            return None
        stat = manifest.stat()
    except (OSError, ValueError):
        return None
    return stat.st_mtime_ns, stat.st_size


def generate(args: argparse.Namespace) -> int:
    """Generates (or resumes) a dataset directory and prints what it holds."""
    start = time.perf_counter()
    spec, robot = args.spec, _robot_argument(args.robot)
    before = _manifest_state(args.out)
    if robot is None and spec in aaria.presets.preset_names() and spec not in aaria.spec_names():
        spec, robot = "aaria-v0", spec  # `aaria generate ur5`: the default spec on the preset
    out = aaria.datasets.generate(
        spec,
        args.episodes,
        args.out,
        seed=args.seed,
        shard_episodes=args.shard_episodes,
        backend=args.backend,
        threads=args.threads,
        overwrite=args.overwrite,
        progress=not args.quiet,
        robot=robot,
    )
    elapsed = time.perf_counter() - start
    ds = aaria.datasets.load(out)
    size = sum(p.stat().st_size for p in out.iterdir() if p.is_file())
    shape = f"{len(ds)} episodes x {ds.data.shape[1]} samples x {ds.data.shape[2]} channels at {ds.manifest['rate_hz']:g} Hz, {size / 1e6:.1f} MB"
    if before is not None and before == _manifest_state(out):
        print(f"{out}: already complete, nothing generated ({shape}; --overwrite to make it again)")
    else:
        print(f"{out}: {shape}, {elapsed:.1f} s")
    print("channels: " + ", ".join(ds.channels[:8]) + (", ..." if len(ds.channels) > 8 else ""))
    print("labels: " + ", ".join(ds.labels))
    print(f"load it: aaria.datasets.load({str(out)!r}).data")
    return 0


def view(args: argparse.Namespace) -> int:
    """Prints the DH tables of robots drawn from a spec and saves their pictures (or shows them
    one after another in a window with --window)."""
    from pathlib import Path

    from aaria import pictures

    out = Path(args.out)
    seeds = list(range(args.seed, args.seed + args.count))
    camera = None if args.own_framing or args.window else pictures.common_camera(args.spec, seeds)
    for seed in seeds:
        robot = aaria.Robot.sample(args.spec, seed=seed)
        print(f"seed {seed}: {robot.dof} joints")
        print(_dh_table(robot))
        if args.window:
            from aaria._render import RenderSettings

            frame = pictures.robot_frame(args.spec, seed, frames=args.frames, imus=args.imus)
            RenderSettings("human").show(frame, 1.0 / max(args.pause, 1e-3))
        else:
            path = pictures.robot_view(args.spec, seed, out / f"robot-{seed}.png", camera=camera, frames=args.frames, imus=args.imus)
            print(f"  -> {path}")
    return 0


def plot(args: argparse.Namespace) -> int:
    """Plots one episode's joint and IMU signals."""
    from aaria import pictures

    path = pictures.plot_episode(args.spec, args.seed, args.out, imus=args.imus)
    print(f"{path}")
    return 0


def teleop(args: argparse.Namespace) -> int:
    """Drives a robot with keyboard or gamepad in a window and records the inputs."""
    from aaria import _render
    from aaria import teleop as tele

    _render.require_display()
    path = tele.run_interactive(args.spec, args.seed, args.record, rate=args.rate)
    print(f"recorded {path}; replay it with: aaria replay {path}")
    return 0


def replay(args: argparse.Namespace) -> int:
    """Replays a teleop recording and reports (or saves) the run."""
    from aaria import teleop as tele

    run = tele.replay(args.file, episode_out=args.episode, overwrite=args.overwrite)
    print(f"{args.file}: {len(run['actions'])} steps replayed, return {run['rewards'].sum():.2f}")
    if args.episode:
        print(f"episode written to {args.episode}")
    return 0


EXAMPLES = {
    "demo": ["aaria demo", "aaria demo aaria-reach-v0 --envs 16"],
    "generate": [
        "aaria generate --episodes 200 --out aaria-dataset",
        "aaria generate thesis-swing --episodes 12000 --out data/thesis",
        "aaria generate ur5 --episodes 100 --out data/ur5   # the default spec on a preset",
    ],
    "view": ["aaria view --count 4 --out aaria-robots", "aaria view aaria-v1 --seed 7 --frames --imus"],
    "plot": ["aaria plot --seed 3 --out episode.png"],
    "teleop": ["aaria teleop aaria-reach-v0 --record drive.jsonl"],
    "replay": ["aaria replay drive.jsonl --episode data/drive"],
    "export": ["aaria export aaria-v0 --seed 3 --mjcf arm.xml --urdf arm.urdf", "aaria export Aaria-v1 --minari aaria/sysid-v0 --episodes 10"],
    "fit": ["aaria fit aaria-dataset --targets mass length payload_mass --out model.pt"],
    "evaluate": ["aaria evaluate model.pt data/held-out"],
}


def _epilog(command: str | None = None) -> str:
    """The help's closing text: examples (of `command`, or one per command) and the shipped specs."""
    lines = ["examples:"]
    for name, examples in EXAMPLES.items():
        if command in (None, name):
            lines += [f"  {e}" for e in (examples if command else examples[:1])]
    lines.append("")
    lines.append("shipped specs (a SPEC argument also takes a path to a spec file): " + ", ".join(aaria.spec_names()))
    if command is None:
        lines.append("run 'aaria COMMAND --help' for a command's options; docs: README.md and docs/ in the source")
    return "\n".join(lines)


def _add_command(sub: Any, name: str, summary: str, **kwargs: Any) -> argparse.ArgumentParser:
    """A subcommand with `summary` as its help and description and its examples as epilog."""
    return sub.add_parser(
        name,
        help=summary,
        description=summary[0].upper() + summary[1:] + ".",
        epilog=_epilog(name),
        formatter_class=argparse.RawDescriptionHelpFormatter,
        **kwargs,
    )


def _spec_argument(p: argparse.ArgumentParser, default: str = "aaria-v0", what: str = "spec") -> None:
    p.add_argument("spec", nargs="?", default=default, metavar="SPEC", help=f"shipped {what} name or path to a spec file (default {default})")


def build_parser() -> argparse.ArgumentParser:
    """The ``aaria`` command line: one subcommand per job."""
    parser = argparse.ArgumentParser(
        prog="aaria",
        description=__doc__,
        epilog=_epilog(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"aaria {aaria.__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = _add_command(sub, "demo", "run one episode of a spec's environment on a batch of random robots")
    _spec_argument(p)
    p.add_argument("--seed", type=int, default=0, help="seed of the first robot; robot i uses seed + i (default 0)")
    p.add_argument("--envs", type=int, default=64, help="robots stepped in parallel (default 64)")
    p.set_defaults(func=demo)
    p = _add_command(sub, "generate", "generate a dataset of random robots under the spec's excitations (resumes an interrupted run)")
    _spec_argument(p, what="spec or robot preset")
    p.add_argument("--episodes", type=int, default=1000, help="episodes (default 1000)")
    p.add_argument("--out", default="aaria-dataset", help="output directory (default ./aaria-dataset)")
    p.add_argument("--seed", type=int, default=0, help="seed of episode 0; episode i uses seed + i (default 0)")
    p.add_argument(
        "--shard-episodes",
        type=int,
        default=aaria.datasets.DEFAULT_SHARD_EPISODES,
        help=f"episodes per shard file, the unit of resuming (default {aaria.datasets.DEFAULT_SHARD_EPISODES})",
    )
    p.add_argument(
        "--backend", choices=sorted(aaria.datasets.BACKENDS), default="local", help="local cores or a Ray cluster (default local; the output is the same)"
    )
    p.add_argument("--threads", type=int, default=None, help="threads (default: all cores)")
    p.add_argument("--overwrite", action="store_true", help="replace a different dataset in --out")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--robot", default=None, help='a preset (aaria.Robot.presets()) or a JSON robot section, e.g. \'{"preset": "ur5", "randomise": {"mass": 0.1}}\''
    )
    p.set_defaults(func=generate)
    p = _add_command(sub, "view", "print the DH tables of robots drawn from a spec and draw them to PNGs (needs matplotlib)")
    _spec_argument(p)
    p.add_argument("--seed", type=int, default=0, help="seed of the first robot (default 0)")
    p.add_argument("--count", type=int, default=4, help="robots (default 4)")
    p.add_argument("--out", default="aaria-robots", help="directory of the PNGs (default ./aaria-robots)")
    p.add_argument("--frames", action="store_true", help="draw the MDH frames")
    p.add_argument("--imus", action="store_true", help="draw the IMUs")
    p.add_argument("--own-framing", action="store_true", help="frame each robot on its own (default: all at the scale of the largest)")
    p.add_argument("--window", action="store_true", help="show them one after another in a window instead (needs pygame and a display)")
    p.add_argument("--pause", type=float, default=2.0, help="seconds per robot in the window (default 2)")
    p.set_defaults(func=view)
    p = _add_command(sub, "plot", "plot one episode's joint and IMU signals (needs matplotlib)")
    _spec_argument(p)
    p.add_argument("--seed", type=int, default=0, help="the robot's seed (default 0)")
    p.add_argument("--out", default="aaria-episode.png", help="PNG to write (default aaria-episode.png)")
    p.add_argument("--imus", type=int, default=2, help="IMUs to plot (default 2)")
    p.set_defaults(func=plot)
    p = _add_command(sub, "teleop", "drive a motion-controlled robot with keyboard or gamepad, recording the inputs (needs pygame and a display)")
    _spec_argument(p, default="aaria-reach-v0", what="spec (with motion-controlled joints)")
    p.add_argument("--seed", type=int, default=0, help="the robot's seed (default 0)")
    p.add_argument("--record", default="aaria-teleop.jsonl", help="recording to write (default aaria-teleop.jsonl)")
    p.add_argument("--rate", type=float, default=1.0, help="target speed at full input, action units per second (default 1)")
    p.set_defaults(func=teleop)
    p = _add_command(sub, "replay", "replay a teleop recording bit for bit")
    p.add_argument("file", help="a recording from aaria teleop")
    p.add_argument("--episode", default=None, help="also write the run as a one-episode dataset directory (aaria.datasets.load)")
    p.add_argument("--overwrite", action="store_true", help="replace the dataset already at --episode")
    p.set_defaults(func=replay)
    from aaria.export import add_export_arguments

    add_export_arguments(
        _add_command(sub, "export", "write a robot as MJCF/URDF (--mjcf, --urdf), or env rollouts or a dataset directory as an offline-RL dataset (--minari)")
    )
    from aaria.learn_commands import add_evaluate_arguments, add_fit_arguments

    add_fit_arguments(_add_command(sub, "fit", "train a learned estimator of a dataset's labels (aaria.learn; needs torch)"))
    add_evaluate_arguments(_add_command(sub, "evaluate", "score an estimator on a dataset's held-out episodes (needs torch)"))
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except aaria.AariaError as exc:
        print(f"aaria: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a file not there, not readable, a full disk: say which
        print(f"aaria: error: {exc.strerror or exc}: {exc.filename}" if exc.filename else f"aaria: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        resumes = " (run the same command again to resume)" if args.command == "generate" else ""
        print(f"aaria: interrupted{resumes}", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
