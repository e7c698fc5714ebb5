"""Property-based fuzzing of the Python entry points' arguments: every argument of the public
calls given arbitrary Python values (None, bools, huge and negative integers, floats where
integers are meant, non-finite floats, text, bytes, numpy scalars and arrays, lists, dicts). The
property: the call works or raises an ``aaria.AariaError`` (a refused spec naming its field) —
never a ``TypeError``, ``OverflowError``, ``KeyError``, a parser's own exception or a crash.

Bounded for CI as tests/robustness/test_fuzz.py (``AARIA_FUZZ_EXAMPLES`` cases per entry point, derandomized);
``AARIA_FUZZ_EXAMPLES=3000 AARIA_FUZZ_RANDOM=1`` runs the campaign docs/reliability.md reports.
Calls whose valid values could start long work (dataset generation) draw only the arguments that
cannot."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from test_fuzz import FUZZ, NUMBERS, refused_properly

import aaria
from aaria import datasets, teleop

NUMPY_SCALARS = st.one_of(
    st.integers(-(2**63), 2**63 - 1).map(np.int64),
    st.integers(0, 2**64 - 1).map(np.uint64),
    st.floats(width=32).map(np.float32),
    st.floats().map(np.float64),
    st.booleans().map(np.bool_),
)
# What a careless or hostile caller passes for any one argument.
ANY_VALUE = st.recursive(
    st.one_of(st.none(), st.booleans(), NUMBERS, st.text(max_size=12), st.binary(max_size=12), NUMPY_SCALARS),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=3) | st.lists(NUMBERS, max_size=6).map(np.array),
    max_leaves=6,
)

ROBOT = aaria.Robot.sample("aaria-v0", seed=3)
ZEROS = np.zeros(ROBOT.dof)
URDF = '<robot name="r"><link name="a"/><link name="b"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link><joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'


def robot_calls() -> dict[str, Callable[[Any], Any]]:
    """Each entry: one argument of a `Robot` call replaced by the fuzzed value."""
    return {
        "sample spec": lambda v: aaria.Robot.sample(v, seed=0),
        "sample seed": lambda v: aaria.Robot.sample("aaria-v0", seed=v),
        "from_json": aaria.Robot.from_json,
        "from_urdf": aaria.Robot.from_urdf,
        "from_urdf base": lambda v: aaria.Robot.from_urdf(URDF, base=v),
        "from_urdf tip": lambda v: aaria.Robot.from_urdf(URDF, tip=v),
        "preset": aaria.Robot.preset,
        "simulate q0": lambda v: ROBOT.simulate(v, ZEROS, ZEROS, 3),
        "simulate steps": lambda v: ROBOT.simulate(ZEROS, ZEROS, ZEROS, v, substeps=1) if not _large(v, 10**4) else None,
        "simulate dt": lambda v: ROBOT.simulate(ZEROS, ZEROS, ZEROS, 3, dt=v),
        "simulate substeps": lambda v: ROBOT.simulate(ZEROS, ZEROS, ZEROS, 3, substeps=v),
        "simulate integrator": lambda v: ROBOT.simulate(ZEROS, ZEROS, ZEROS, 3, integrator=v),
        "imu_mounts placement": lambda v: ROBOT.imu_mounts(placement=v),
        "imu_mounts values": lambda v: ROBOT.imu_mounts(placement="distances", values=v),
        "imu_mounts sigma": lambda v: ROBOT.imu_mounts(misalignment_sigma=v),
        "imu_mounts seed": lambda v: ROBOT.imu_mounts(seed=v),
        "ideal_imu mounts": lambda v: ROBOT.ideal_imu(ZEROS, ZEROS, ZEROS, v),
        "energy qd": lambda v: ROBOT.energy(ZEROS, v),
        "hybrid u": lambda v: ROBOT.hybrid_dynamics(ZEROS, ZEROS, v),
        "to_mjcf timestep": ROBOT.to_mjcf,
    }


def other_calls() -> dict[str, Callable[[Any], Any]]:
    """Each entry: one argument of a spec, IMU, environment or teleop call replaced."""
    return {
        "check_spec": aaria.check_spec,
        "load_spec": aaria.load_spec,
        "Imu preset": lambda v: aaria.Imu(preset=v),
        "Imu rate": lambda v: aaria.Imu(rate_hz=v),
        "Imu seed": lambda v: aaria.Imu(seed=v),
        "Imu sensor": lambda v: aaria.Imu(sensor=v),
        "Imu components": lambda v: aaria.Imu(components=v),
        "Imu decimation": lambda v: aaria.Imu(decimation=v),
        "make spec": lambda v: gym.make("Aaria-v1", spec=v),
        "make observation": lambda v: gym.make("Aaria-v1", observation=v),
        "env render_mode": lambda v: aaria.AariaEnv("aaria-v1", render_mode=v),
        "make render_width": lambda v: gym.make("Aaria-v1", render_width=v),
        "make camera": lambda v: gym.make("Aaria-v1", camera=v),
        "make step_labels": lambda v: gym.make("Aaria-v1", step_labels=v),
        "make robot": lambda v: gym.make("Aaria-v1", robot=v),
        "make_vec num_envs": lambda v: gym.make_vec("Aaria-v1", v) if not _large(v, 64) else None,
        "reset seed": lambda v: gym.make("Aaria-v1").reset(seed=v),
        "reset options": lambda v: gym.make("Aaria-v1").reset(options=v),
        "reset options q": lambda v: gym.make("AariaReach-v0").reset(options={"q": v}),
        "reset options robot": lambda v: gym.make("AariaReach-v0").reset(options={"robot": v}),
        "Teleop rate": lambda v: teleop.Teleop(rate=v),
        "Teleop seed": lambda v: teleop.Teleop(seed=v),
    }


def _large(value: Any, bound: int) -> bool:
    """A valid count so large that the call would run long (the fuzz is of refusals)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)) and int(value) > bound


@pytest.fixture(scope="module")
def noisy(tmp_path_factory: pytest.TempPathFactory) -> Iterator[datasets.Dataset]:
    spec = aaria.load_spec("thesis-swing")
    spec["simulation"]["duration"] = 0.5
    spec["sensing"] = {"encoder_noise": 1e-4}
    yield datasets.load(datasets.generate(spec, 3, tmp_path_factory.mktemp("fuzz") / "ds", progress=False))


def dataset_calls(data: datasets.Dataset, home: Path) -> dict[str, Callable[[Any], Any]]:
    """Each entry: one argument of a dataset call replaced (generation only where no value can
    start a long run)."""
    return {
        "load": datasets.load,
        "measure episodes": data.measure,
        "measure sensing": lambda v: data.measure(sensing=v),
        "measure noise_seeds": lambda v: data.measure(0, noise_seeds=v),
        "channel": data.channel,
        "labels": lambda v: data.labels[v],
        "generate spec": lambda v: datasets.generate(v, 1, home / "spec", overwrite=True, progress=False),
        "generate out": lambda v: datasets.generate("thesis-swing", 1, v, progress=False) if not isinstance(v, (str, bytes)) else None,
        "generate seed": lambda v: datasets.generate(data.manifest["spec"], 1, home / "seed", seed=v, overwrite=True, progress=False),
        "generate threads": lambda v: datasets.generate(data.manifest["spec"], 1, home / "threads", threads=v, overwrite=True, progress=False),
    }


ROBOT_CALLS, OTHER_CALLS = robot_calls(), other_calls()


def works_or_is_refused(call: Callable[[Any], Any], value: Any) -> None:
    try:
        call(value)
    except Exception as exc:  # noqa: BLE001  (the property: only AariaErrors)
        refused_properly(exc)


@FUZZ
@given(name=st.sampled_from(sorted(ROBOT_CALLS)), value=ANY_VALUE)
def test_any_value_for_any_robot_argument_works_or_is_a_typed_error(name: str, value: Any) -> None:
    works_or_is_refused(ROBOT_CALLS[name], value)


@FUZZ
@given(name=st.sampled_from(sorted(OTHER_CALLS)), value=ANY_VALUE)
def test_any_value_for_any_spec_imu_env_or_teleop_argument_works_or_is_a_typed_error(name: str, value: Any) -> None:
    works_or_is_refused(OTHER_CALLS[name], value)


def test_any_value_for_any_dataset_argument_works_or_is_a_typed_error(noisy: datasets.Dataset, tmp_path_factory: pytest.TempPathFactory) -> None:
    calls = dataset_calls(noisy, tmp_path_factory.mktemp("generated"))

    @FUZZ
    @given(name=st.sampled_from(sorted(calls)), value=ANY_VALUE)
    def check(name: str, value: Any) -> None:
        works_or_is_refused(calls[name], value)

    check()
