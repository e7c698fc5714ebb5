"""Specs reject what they do not understand: unknown keys at any level, with the name meant; the
JSON Schema in docs/ and the parser agree on every shipped spec and on mutations of them."""

from __future__ import annotations

import copy
import json
import random
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import jsonschema
import pytest

import aaria

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = json.loads((ROOT / "docs" / "spec.schema.json").read_text())
SHIPPED = aaria.spec_names()
Path_ = tuple[str | int, ...]


def objects(node: Any, path: Path_ = ()) -> Iterator[Path_]:
    """Paths of every JSON object in `node` (the document first)."""
    if isinstance(node, dict):
        yield path
        for key, value in node.items():
            yield from objects(value, (*path, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from objects(value, (*path, i))


def at(node: Any, path: Path_) -> Any:
    for part in path:
        node = node[part]
    return node


def schema_accepts(spec: dict[str, Any]) -> bool:
    return jsonschema.Draft202012Validator(SCHEMA).is_valid(spec)


def parser_accepts(spec: dict[str, Any]) -> bool:
    try:
        aaria.check_spec(spec)
    except aaria.SpecError:
        return False
    return True


def typo(key: str) -> str:
    """`key` with two letters swapped (or one doubled), never another real key."""
    return key[1] + key[0] + key[2:] if len(key) > 1 and key[0] != key[1] else key + key[-1]


def test_every_object_of_the_schema_is_closed() -> None:
    def walk(node: Any, where: str) -> Iterator[str]:
        if isinstance(node, dict):
            if node.get("type") == "object" or "properties" in node:
                if node.get("additionalProperties") is not False:
                    yield where
            for key, value in node.items():
                yield from walk(value, f"{where}/{key}")
        elif isinstance(node, list):
            for i, value in enumerate(node):
                yield from walk(value, f"{where}[{i}]")

    assert list(walk(SCHEMA, "#")) == []


@pytest.mark.parametrize("name", SHIPPED)
def test_schema_and_parser_accept_every_shipped_spec(name: str) -> None:
    spec = aaria.load_spec(name)
    assert schema_accepts(spec)
    aaria.check_spec(spec)


def test_a_misspelt_section_is_an_error_naming_the_section_meant() -> None:
    spec = aaria.load_spec("thesis-swing")
    spec["simulaton"] = spec.pop("simulation")
    with pytest.raises(aaria.SpecError, match="did you mean `simulation`") as info:
        aaria.check_spec(spec)
    assert info.value.path == "simulaton"
    # Every consumer refuses it, not only the checker.
    with pytest.raises(aaria.SpecError, match="simulaton"):
        aaria.datasets.generate(spec, 1, "unused-out-dir-never-written", progress=False)
    with pytest.raises(aaria.SpecError, match="simulaton"):
        aaria.Robot.sample(spec, seed=0)
    env_spec = aaria.load_spec("aaria-v0")
    env_spec["tsak"] = env_spec.pop("task")
    with pytest.raises(aaria.SpecError, match="did you mean `task`"):
        aaria.AariaEnv(spec=env_spec)


@pytest.mark.parametrize(
    ("where", "bad", "meant"),
    [
        (("simulation",), "substep", "substeps"),
        (("action",), "revolute_efort", "revolute_effort"),
        (("robot", "joints", 0), "dampnig", "damping"),
        (("imu",), "presett", "preset"),
    ],
)
def test_unknown_fields_suggest_the_closest_name(where: Path_, bad: str, meant: str) -> None:
    spec = aaria.load_spec("aaria-v0")
    at(spec, where)[bad] = 1
    with pytest.raises(aaria.SpecError, match=f"did you mean `{meant}`") as info:
        aaria.check_spec(spec)
    assert bad in info.value.path


def test_an_unknown_observation_part_suggests_the_closest() -> None:
    with pytest.raises(aaria.SpecError, match="did you mean `effort`"):
        aaria.AariaEnv(spec="aaria-v0", observation=["q", "efort"])


def test_no_suggestion_when_nothing_is_close() -> None:
    spec = aaria.load_spec("aaria-v0")
    spec["zzzz"] = 1
    with pytest.raises(aaria.SpecError, match="unknown field `zzzz`") as info:
        aaria.check_spec(spec)
    assert "did you mean" not in str(info.value)


def mutations(spec: dict[str, Any]) -> Iterator[tuple[str, dict[str, Any]]]:
    """An unknown key added to every object, and every key of every object misspelt."""
    for path in objects(spec):
        mutated = copy.deepcopy(spec)
        at(mutated, path)["not_a_field"] = 0
        yield f"{path}+not_a_field", mutated
        for key in at(spec, path):
            if typo(key) in at(spec, path):
                continue
            mutated = copy.deepcopy(spec)
            node = at(mutated, path)
            node[typo(key)] = node.pop(key)
            yield f"{path}.{key}->{typo(key)}", mutated


MUTATIONS_PER_SPEC = 120


@pytest.mark.parametrize("name", SHIPPED)
def test_schema_and_parser_agree_on_mutated_specs(name: str) -> None:
    """On a fixed random sample of the mutations (all of them take ~30 s per spec)."""
    spec = aaria.load_spec(name)
    every = list(mutations(spec))
    rng = random.Random(name)
    chosen = every if len(every) <= MUTATIONS_PER_SPEC else rng.sample(every, MUTATIONS_PER_SPEC)
    disagreements = []
    count = 0
    for label, mutated in chosen:
        count += 1
        schema, parser = schema_accepts(mutated), parser_accepts(mutated)
        if schema != parser:
            disagreements.append(f"{label}: schema {'accepts' if schema else 'rejects'}, parser {'accepts' if parser else 'rejects'}")
    assert count > 20
    assert disagreements == []
