"""Property-based fuzzing of the URDF importer: a valid arm's URDF with attribute values replaced
by hostile numbers and text, elements deleted or repeated, wrapped in deep nesting, or grown into
long chains of fixed links. The property: ``Robot.from_urdf`` gives a robot whose dynamics are
finite, or raises an ``aaria.SpecError`` naming the URDF element — never another exception, a
crash or a hang (nesting and size are bounded before the XML parser runs; the walks are linear).

Bounded for CI as tests/robustness/test_fuzz.py (``AARIA_FUZZ_EXAMPLES``); the campaign of
docs/reliability.md runs it longer."""

from __future__ import annotations

import re

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from test_fuzz import FUZZ, NUMBERS, refused_properly

import aaria

LINK = '<link name="{name}"><inertial><origin xyz="0 0 0.1"/><mass value="1.5"/><inertia ixx="0.01" iyy="0.01" izz="0.005" ixy="0" ixz="0" iyz="0"/></inertial></link>'
JOINT = (
    '<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
    '<origin xyz="0 0.05 0.2" rpy="0 0.3 0"/><axis xyz="0 0 1"/>'
    '<limit lower="-2" upper="2" effort="50" velocity="2"/><dynamics damping="0.1" friction="0.2"/></joint>'
)


def arm(fixed_between: int = 0) -> str:
    """A three-joint arm, with `fixed_between` fixed links after each movable joint."""
    links, joints, previous = [LINK.format(name="base")], [], "base"
    for j in range(3):
        chain = [(f"j{j}", "revolute" if j != 1 else "prismatic")] + [(f"f{j}_{k}", "fixed") for k in range(fixed_between)]
        for name, kind in chain:
            child = f"l_{name}"
            links.append(LINK.format(name=child))
            joints.append(JOINT.format(name=name, kind=kind, parent=previous, child=child))
            previous = child
    return '<robot name="fuzz">' + "".join(links + joints) + "</robot>"


ATTRIBUTE = re.compile(r'(\w+)="([^"]*)"')
ELEMENT = re.compile(r"<(link|joint|origin|axis|limit|dynamics|inertial|mass|inertia|parent|child)\b[^>]*?(/>|>.*?</\1>)", re.S)
HOSTILE_TEXT = st.one_of(
    NUMBERS.map(str),
    st.sampled_from(["", "nan", "inf", "-inf", "1e400", "1 2", "0 0 0 0", "a b c", "l_j0", "base", "floating", "planar", "continuous", "&amp;", "0x10"]),
    st.text(max_size=6),
)


@st.composite
def mutated_urdfs(draw: st.DrawFn) -> str:
    """The arm with a few mutations of its attributes and elements, maybe deeply nested."""
    text = arm(draw(st.sampled_from([0, 0, 1, 3, 200, 3000])))
    for _ in range(draw(st.integers(0, 4))):
        kind = draw(st.sampled_from(["attribute", "attribute", "delete", "repeat"]))
        if kind == "attribute":
            spots = list(ATTRIBUTE.finditer(text))
            spot = spots[draw(st.integers(0, len(spots) - 1))]
            value = draw(HOSTILE_TEXT).replace('"', "").replace("<", "").replace("&", "")
            text = text[: spot.start(2)] + value + text[spot.end(2) :]
        else:
            spots = list(ELEMENT.finditer(text))
            spot = spots[draw(st.integers(0, len(spots) - 1))]
            middle = "" if kind == "delete" else spot.group(0) * 2
            text = text[: spot.start()] + middle + text[spot.end() :]
    depth = draw(st.sampled_from([0, 0, 0, 10, 255, 300, 100_000]))
    if depth:
        text = text.replace("</robot>", "<x>" * depth + "</x>" * depth + "</robot>")
    return text


@FUZZ
@given(mutated_urdfs())
def test_mutated_deep_and_long_urdfs_import_or_are_refused(text: str) -> None:
    try:
        robot = aaria.Robot.from_urdf(text)
    except Exception as exc:  # noqa: BLE001  (the property: only AariaErrors)
        refused_properly(exc)
        return
    q = np.zeros(robot.dof)
    assert np.isfinite(robot.mass_matrix(q)).all() and np.isfinite(robot.forward_dynamics(q, q, q)).all()
