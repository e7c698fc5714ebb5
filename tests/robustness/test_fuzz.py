"""Property-based fuzzing of every input boundary, with hypothesis: mutated robot JSON,
mutated robot specs and whole env specs, distributions with hostile bounds, arbitrary text and
bytes, arbitrary arrays into the dynamics, arbitrary actions into the envs. The property is the
same everywhere: Aaria either works (and its outputs are finite) or raises an ``aaria.AariaError``
(a refused spec naming its field) — never another exception, a panic, a hang or a crash.

Bounded for CI (``AARIA_FUZZ_EXAMPLES`` per property, default 60, derandomized so a run is
reproducible); ``AARIA_FUZZ_EXAMPLES=3000 AARIA_FUZZ_RANDOM=1`` runs a campaign of fresh cases as
docs/reliability.md reports."""

from __future__ import annotations

import copy
import json
import math
import os
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import aaria

EXAMPLES = int(os.environ.get("AARIA_FUZZ_EXAMPLES", "60"))
settings.register_profile(
    "aaria",
    max_examples=EXAMPLES,
    deadline=None,
    derandomize="AARIA_FUZZ_RANDOM" not in os.environ,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
FUZZ = settings.get_profile("aaria")

Json = Any

# Numbers a hostile or careless user writes: huge, tiny, negative, zero, integral, non-finite.
NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([0, -0.0, 1e-300, -1e-300, 1e308, -1e308, 1e15, 2**53 + 1, 0.5, 1, 2, 6, 7, 1e6]),
)
SCALARS = st.one_of(st.none(), st.booleans(), NUMBERS, st.text(max_size=8))
VALUES = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4), max_leaves=8)
DISTRIBUTIONS = st.one_of(
    st.fixed_dictionaries({"uniform": st.lists(NUMBERS, min_size=0, max_size=3)}),
    st.fixed_dictionaries({"uniform": st.lists(NUMBERS, min_size=2, max_size=2), "resolution": NUMBERS}),
    st.fixed_dictionaries({"choice": st.lists(VALUES, max_size=4)}),
    st.fixed_dictionaries({"normal": st.lists(NUMBERS, max_size=3)}),
)


def paths_of(doc: Json, prefix: tuple[Any, ...] = ()) -> Iterator[tuple[Any, ...]]:
    """Every path into `doc` (the root included): keys of objects, indices of arrays."""
    yield prefix
    if isinstance(doc, dict):
        for key, value in doc.items():
            yield from paths_of(value, (*prefix, key))
    elif isinstance(doc, list):
        for index, value in enumerate(doc):
            yield from paths_of(value, (*prefix, index))


def leaves_of(doc: Json) -> list[Json]:
    """The scalar values of `doc` (a mutation often moves one to another field)."""
    found = []
    for path in paths_of(doc):
        value = at(doc, path)
        if not isinstance(value, (dict, list)):
            found.append(value)
    return found


def at(doc: Json, path: tuple[Any, ...]) -> Json:
    for key in path:
        doc = doc[key]
    return doc


@st.composite
def mutated(draw: st.DrawFn, doc: Json) -> Json:
    """`doc` with one to three of: a value replaced (by a hostile one, a distribution or another
    leaf of the document), a key or element deleted, an unknown key added."""
    doc = copy.deepcopy(doc)
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(list(paths_of(doc))))
        leaves = leaves_of(doc)
        replacement = draw(st.one_of(VALUES, DISTRIBUTIONS, *([st.sampled_from(leaves)] if leaves else [])))
        if not path:
            doc = replacement if draw(st.booleans()) else doc
            continue
        parent, key = at(doc, path[:-1]), path[-1]
        action = draw(st.sampled_from(["replace", "replace", "delete", "add"]))
        if action == "replace":
            parent[key] = replacement
        elif action == "delete":
            del parent[key]
        elif isinstance(parent, dict):
            parent[draw(st.text(min_size=1, max_size=8))] = replacement
        else:
            parent.append(replacement)
    return doc


def text_of(doc: Json) -> str:
    """JSON text of `doc`; Python writes NaN and Infinity, which strict JSON refuses."""
    return json.dumps(doc)


def refused_properly(exc: BaseException) -> None:
    """A refusal must be an AariaError; a refused spec names its field."""
    assert isinstance(exc, aaria.AariaError), f"{type(exc).__name__} is not an AariaError: {exc}"
    if isinstance(exc, aaria.SpecError):
        assert isinstance(exc.path, str) and exc.path, f"SpecError without a path: {exc}"


def sampled_or_refused(spec: Json, seed: int) -> None:
    """A robot spec samples a robot that works, or is refused properly."""
    try:
        robot = aaria.Robot.sample(spec, seed)
    except Exception as exc:  # noqa: BLE001  (the property: only AariaErrors)
        refused_properly(exc)
        return
    check_robot_works(robot)


def check_robot_works(robot: aaria.Robot) -> None:
    """An accepted robot computes finite dynamics at rest, or raises an AariaError."""
    zeros = np.zeros(robot.dof)
    try:
        qdd = robot.forward_dynamics(zeros, zeros, zeros)
        assert np.isfinite(qdd).all()
        assert np.isfinite(robot.mass_matrix(zeros)).all()
    except aaria.AariaError as exc:
        refused_properly(exc)


SPECS = {name: aaria.load_spec(name) for name in aaria.spec_names()}
ROBOT = json.loads(aaria.Robot.sample(SPECS["aaria-v0"]["robot"], 3).to_json())


@FUZZ
@given(mutated(ROBOT))
def test_mutated_robot_json_works_or_is_refused_with_a_path(doc: Json) -> None:
    try:
        robot = aaria.Robot.from_json(text_of(doc))
    except Exception as exc:  # noqa: BLE001  (the property: only AariaErrors)
        refused_properly(exc)
        return
    check_robot_works(robot)


@FUZZ
@given(st.sampled_from(sorted(SPECS)).flatmap(lambda name: mutated(SPECS[name]["robot"])), st.integers(0, 2**64 - 1))
def test_mutated_robot_specs_sample_or_are_refused_with_a_path(doc: Json, seed: int) -> None:
    sampled_or_refused(doc, seed)


@FUZZ
@given(DISTRIBUTIONS, st.sampled_from(["a", "d", "damping", "theta", "alpha"]), st.integers(0, 1000))
def test_any_distribution_in_any_field_samples_or_is_refused(distribution: Json, field: str, seed: int) -> None:
    spec = copy.deepcopy(SPECS["aaria-v0"]["robot"])
    spec["joints"][0][field] = distribution
    sampled_or_refused(spec, seed)


@FUZZ
@given(st.sampled_from(sorted(SPECS)).flatmap(lambda name: mutated(SPECS[name])))
def test_mutated_env_specs_run_or_are_refused_with_a_path(doc: Json) -> None:
    try:
        aaria.check_spec(text_of(doc))
    except Exception as exc:  # noqa: BLE001
        refused_properly(exc)
        return
    try:
        env = aaria.AariaEnv(spec=doc)
        env.reset(seed=0)
        _, reward, *_ = env.step(np.zeros(env.action_space.shape, np.float32))
        assert math.isfinite(reward)
        env.close()
    except Exception as exc:  # noqa: BLE001  (a spec check_spec accepts may still fail, typed)
        refused_properly(exc)


@FUZZ
@given(st.one_of(st.text(max_size=200), st.binary(max_size=200).map(lambda b: b.decode("latin-1"))))
def test_arbitrary_text_is_refused_as_a_spec(text: str) -> None:
    for parse in (aaria.Robot.from_json, aaria.check_spec):
        try:
            parse(text)
        except Exception as exc:  # noqa: BLE001
            refused_properly(exc)


ROBOT_OBJ = aaria.Robot.from_json(json.dumps(ROBOT))
DOF = ROBOT_OBJ.dof
ARRAYS = st.one_of(
    hnp.arrays(
        dtype=st.sampled_from([np.float64, np.float32, np.int64, np.int8, np.bool_, np.complex128, np.float16]),
        shape=hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=DOF + 1),
        elements=None,
    ),
    hnp.arrays(dtype=np.float64, shape=st.sampled_from([(DOF,), (3, DOF), (1, DOF)]), elements=st.floats(allow_nan=True, allow_infinity=True)),
    st.lists(NUMBERS, max_size=DOF + 1),
    st.text(max_size=4),
    st.none(),
)


@FUZZ
@given(st.sampled_from(["forward_dynamics", "inverse_dynamics", "regressor"]), ARRAYS, ARRAYS, ARRAYS)
def test_arbitrary_arrays_give_finite_dynamics_or_a_typed_error(method: str, a: Any, b: Any, c: Any) -> None:
    try:
        out = getattr(ROBOT_OBJ, method)(a, b, c)
    except Exception as exc:  # noqa: BLE001
        refused_properly(exc)
        return
    assert all(np.isfinite(part).all() for part in (out if isinstance(out, tuple) else (out,)))


@FUZZ
@given(st.sampled_from(["mass_matrix", "forward_kinematics", "tool_pose"]), ARRAYS)
def test_arbitrary_configurations_give_finite_results_or_a_typed_error(method: str, q: Any) -> None:
    try:
        out = getattr(ROBOT_OBJ, method)(q)
    except Exception as exc:  # noqa: BLE001
        refused_properly(exc)
        return
    assert np.isfinite(out).all()


ACTIONS = st.one_of(
    hnp.arrays(
        dtype=st.sampled_from([np.float32, np.float64, np.int64, np.complex64, np.bool_]),
        shape=hnp.array_shapes(min_dims=0, max_dims=3, max_side=8),
        elements=None,
    ),
    hnp.arrays(dtype=np.float32, shape=st.just((6,)), elements=st.floats(width=32, allow_nan=True, allow_infinity=True)),
    st.lists(NUMBERS, max_size=8),
    st.text(max_size=3),
    st.none(),
)


@pytest.fixture(scope="module")
def envs() -> Iterator[tuple[aaria.AariaEnv, aaria.AariaVectorEnv]]:
    single, vector = aaria.AariaEnv(spec="aaria-v0"), aaria.AariaVectorEnv(num_envs=2, spec="aaria-v0")
    yield single, vector
    single.close()
    vector.close()


@FUZZ
@given(ACTIONS, ACTIONS)
def test_arbitrary_actions_step_or_raise_a_typed_error(envs: tuple[Any, Any], action: Any, vector_action: Any) -> None:
    single, vector = envs
    single.reset(seed=0)
    vector.reset(seed=0)
    for env, a in ((single, action), (vector, vector_action)):
        try:
            obs, reward, *_ = env.step(a)
        except Exception as exc:  # noqa: BLE001
            refused_properly(exc)
            continue
        assert np.isfinite(obs).all() and np.isfinite(reward).all()
