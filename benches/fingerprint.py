"""Fingerprints of what Aaria computes: SHA-256 digests of the vector envs' observations, rewards,
flags and infos over seeded random actions (every registered id, real arms by preset and by URDF,
an observation override), of small datasets' records and labels (every shipped spec that makes
one), and of the resolved spec texts (canonical JSON). A change that must keep behaviour, seeds
and recorded bytes (a restructuring) is checked by writing the fingerprint before it and
checking it after:

    python benches/fingerprint.py --write before.json   # on the old code
    python benches/fingerprint.py --check before.json   # on the new: exit 1 and the keys that differ

Run: python benches/fingerprint.py [--steps 600] [--envs 4] [--episodes 6]  (about a minute)
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

import aaria
from aaria.envs import ENV_IDS, AariaVectorEnv
from aaria.specs import spec_names, spec_text

#: Vector envs beyond the registered ids: (key, spec, keyword arguments of AariaVectorEnv).
EXTRA_ENVS = (
    ("reach:ur5", "aaria-reach-v0", {"robot": "ur5"}),
    ("sysid:panda-randomised", "aaria-v1", {"robot": {"preset": "panda", "randomise": {"mass": 0.1}}}),
    ("sysid:observation", "aaria-v0", {"observation": ["q", "qd", "effort"]}),
)


def digest(*arrays: Any) -> str:
    """SHA-256 of the arrays' dtypes, shapes and bytes, in order."""
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def info_arrays(info: dict[str, Any]) -> list[np.ndarray]:
    """The infos' numeric arrays in key order (Gymnasium's `_key` masks included)."""
    out = []
    for key in sorted(info):
        value = info[key]
        if isinstance(value, dict):
            out.extend(info_arrays(value))
        elif isinstance(value, np.ndarray) and value.dtype != object:
            out.append(value)
    return out


def env_fingerprint(spec: Any, kwargs: dict[str, Any], envs: int, steps: int) -> str:
    """Digest of `steps` steps of `envs` sub-envs under seeded uniform actions, with autoreset."""
    env = AariaVectorEnv(envs, spec=spec, **kwargs)
    env.action_space.seed(0)
    h = hashlib.sha256()
    obs, info = env.reset(seed=7)
    h.update(digest(obs, *info_arrays(info)).encode())
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        h.update(digest(obs, reward, terminated, truncated, *info_arrays(info)).encode())
    env.close()
    return h.hexdigest()


def dataset_fingerprint(spec: Any, episodes: int, robot: Any = None) -> str:
    """Digest of a small dataset's records (exact and measured) and labels, seed 3."""
    with tempfile.TemporaryDirectory() as folder:
        ds = aaria.datasets.load(aaria.datasets.generate(spec, episodes, Path(folder) / "d", seed=3, progress=False, robot=robot))
        labels = [np.asarray(v) for _, v in sorted(ds.labels.items()) if np.asarray(v).dtype != object]
        return digest(np.asarray(ds.clean), np.asarray(ds.data), *labels, np.frombuffer("\n".join(ds.robots()).encode(), np.uint8))


def spec_fingerprint(spec: str, **kwargs: Any) -> str:
    """Digest of the resolved spec as canonical JSON (key order and number spelling aside)."""
    return hashlib.sha256(json.dumps(json.loads(spec_text(spec, **kwargs)), sort_keys=True).encode()).hexdigest()


def urdf_spec(folder: Path) -> Path:
    """A spec file in `folder` whose robot is a URDF beside it, named by a relative path."""
    (folder / "arm.urdf").write_text(aaria.Robot.preset("puma560").to_urdf())
    spec = aaria.specs.load_spec("aaria-v1")
    spec["robot"] = {"urdf": "arm.urdf", "randomise": {"mass": 0.05}}
    spec["imu"] = {**spec["imu"], "placement": "fractions", "values": [1 / 3, 2 / 3]}
    (folder / "spec.json").write_text(json.dumps(spec))
    return folder / "spec.json"


def with_integrator(name: str, integrator: str) -> dict[str, Any]:
    """Shipped spec `name` under another integrator (the scalar engine's paths)."""
    spec = aaria.specs.load_spec(name)
    spec["simulation"] = {**spec["simulation"], "integrator": integrator}
    return spec


def fingerprint(envs: int, steps: int, episodes: int) -> dict[str, str]:
    out: dict[str, str] = {}
    for integrator in ("rk4", "semi_implicit_euler"):
        for name in ("aaria-v0", "aaria-reach-v0"):
            out[f"env:{name}:{integrator}"] = env_fingerprint(with_integrator(name, integrator), {}, envs, steps)
        out[f"dataset:aaria-v0:{integrator}"] = dataset_fingerprint(with_integrator("aaria-v0", integrator), episodes)
        out[f"dataset:thesis-swing:{integrator}"] = dataset_fingerprint(with_integrator("thesis-swing", integrator), episodes)
    with tempfile.TemporaryDirectory() as folder:
        path = urdf_spec(Path(folder))
        out["env:sysid:urdf"] = env_fingerprint(str(path), {}, envs, steps)
        out["spec:sysid:urdf"] = spec_fingerprint(str(path))
    for env_id, spec, _ in ENV_IDS:
        out[f"env:{env_id}"] = env_fingerprint(spec, {}, envs, steps)
    for key, spec, kwargs in EXTRA_ENVS:
        out[f"env:{key}"] = env_fingerprint(spec, kwargs, envs, steps)
    for name in spec_names():
        out[f"spec:{name}"] = spec_fingerprint(name)
        try:
            out[f"dataset:{name}"] = dataset_fingerprint(name, episodes)
        except aaria.SpecError:
            pass  # a spec of an env-only task: no dataset
    for key, _, kwargs in EXTRA_ENVS:
        out[f"spec:{key}"] = spec_fingerprint("aaria-v0", **kwargs)
        if "robot" in kwargs:
            out[f"dataset:{key}"] = dataset_fingerprint("aaria-v0", episodes, kwargs["robot"])
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=600)
    parser.add_argument("--envs", type=int, default=4)
    parser.add_argument("--episodes", type=int, default=6)
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--write", type=Path, help="write the fingerprint to this JSON file")
    group.add_argument("--check", type=Path, help="compare with this JSON file; exit 1 if a digest differs")
    args = parser.parse_args(argv)
    now = fingerprint(args.envs, args.steps, args.episodes)
    if args.write:
        args.write.write_text(json.dumps(now, indent=1, sort_keys=True) + "\n")
    if not args.check:
        print(json.dumps(now, indent=1, sort_keys=True))
        return 0
    before = json.loads(args.check.read_text())
    differ = sorted(k for k in before.keys() | now.keys() if before.get(k) != now.get(k))
    for key in differ:
        print(f"differs: {key}")
    print(f"{len(now) - len(differ)} of {len(before.keys() | now.keys())} fingerprints identical")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
