"""``aaria export``: a robot to MuJoCo (MJCF) or ROS/Pinocchio (URDF), env rollouts or a dataset
directory to Minari.

    aaria export aaria-v0 --seed 3 --mjcf arm.xml --urdf arm.urdf   # the spec's robot of seed 3
    aaria export robot.json --mjcf arm.xml                          # a concrete robot (Robot.to_json)
    aaria export Aaria-v0 --minari aaria/random-v0                  # see aaria.minari

The robot files are ``Robot.to_mjcf()`` and ``Robot.to_urdf()`` (docs/dynamics.md).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from aaria import _core
from aaria.datasets.format import atomic_write
from aaria.errors import ArgumentError, SpecError
from aaria.specs import load_spec, spec_names


def robot_of(source: str, seed: int) -> _core.Robot:
    """The robot a source names: a shipped spec's name or a spec file (drawn with `seed`), or a
    file holding one concrete robot (``Robot.to_json()``, or a line of a dataset's
    ``robots.jsonl``, whose ``robot`` entry is concrete)."""
    if source in spec_names():
        return _core.Robot.sample(load_spec(source), seed=seed)
    path = Path(source)
    if not path.is_file():
        raise SpecError(f"{source}: neither a shipped spec ({', '.join(spec_names())}) nor a file")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise SpecError(f"{source}: not JSON: {exc}") from exc
    if isinstance(data, dict) and "robot" in data:
        try:
            return _core.Robot.from_json(data["robot"])
        except SpecError:
            return _core.Robot.sample(data, seed=seed)
    return _core.Robot.from_json(data)


def write_text(path: str, text: str) -> None:
    """Writes `text` (UTF-8) whole or not at all."""
    atomic_write(Path(path), lambda f: f.write(text.encode("utf-8")))


def add_export_arguments(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``aaria export SOURCE (--mjcf PATH | --urdf PATH | --minari ID) ...``."""
    parser.add_argument("source", help="robot: a spec name or file (drawn with --seed) or a robot JSON file; minari: an env id or a dataset directory")
    parser.add_argument("--mjcf", metavar="PATH", default=None, help="write the robot as MJCF for MuJoCo")
    parser.add_argument("--urdf", metavar="PATH", default=None, help="write the robot as URDF")
    parser.add_argument("--timestep", type=float, default=1e-3, help="MJCF: the simulation step in <option>, s (default 0.001)")
    parser.add_argument(
        "--minari",
        metavar="DATASET_ID",
        default=None,
        help="write a Minari dataset of this id, (namespace/)name-vN, under $MINARI_DATASETS_PATH (default ~/.minari/datasets)",
    )
    parser.add_argument("--episodes", type=int, default=None, help="minari, env: episodes to run (default 10); dataset: the first N (default all)")
    parser.add_argument(
        "--seed", type=int, default=None, help="robot: the spec's draw (default 0); minari, env: seed of episode 0, episode k uses seed + k (default 0)"
    )
    parser.add_argument("--max-episode-steps", type=int, default=None, help="minari, env: cut episodes to this many steps (recorded in the env spec)")
    parser.add_argument("--overwrite", action="store_true", help="minari: replace a Minari dataset of the same id")
    parser.set_defaults(func=export_command)


def export_command(args: argparse.Namespace) -> int:
    """Runs ``aaria export``; prints what was written."""
    robot_outputs = args.mjcf is not None or args.urdf is not None
    if robot_outputs == (args.minari is not None):
        raise ArgumentError("aaria export: name the outputs: --mjcf PATH and/or --urdf PATH (a robot), or --minari DATASET_ID")
    if args.minari is not None:
        from aaria.minari import export_command as minari_export

        return minari_export(args)
    robot = robot_of(args.source, 0 if args.seed is None else args.seed)
    if args.mjcf is not None:
        write_text(args.mjcf, robot.to_mjcf(timestep=args.timestep))
        print(f"{args.mjcf}: MJCF of a {robot.dof}-joint robot (mujoco.MjModel.from_xml_path)")
    if args.urdf is not None:
        write_text(args.urdf, robot.to_urdf())
        print(f"{args.urdf}: URDF of a {robot.dof}-joint robot")
    return 0
