"""aaria.Robot.from_urdf against Pinocchio's own URDF parser (buildModelFromXML) on the serial
chains that the example-robot-data package ships: mass matrix, RNEA and forward dynamics to 1e-9
at random states, every joint's screw axis in the world and the tip frame's pose."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from collections import defaultdict
from importlib.metadata import distribution
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import aaria
from aaria.errors import SpecError

ROBOTS = Path(str(distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots")))
TOL = 1e-9
MOVABLE = {"revolute", "continuous", "prismatic"}

# (URDF under ROBOTS, base link or None for the root, tip link or None for the default).
CHAINS = [
    ("panda_description/urdf/panda.urdf", None, "panda_link8"),
    ("panda_description/urdf/panda.urdf", None, "panda_hand_tcp"),
    ("ur_description/urdf/ur5_robot.urdf", None, None),
    ("ur_description/urdf/ur5_joint_limited_robot.urdf", None, "tool0"),
    ("ur_description/urdf/ur10_robot.urdf", None, None),
    ("ur_description/urdf/ur3_robot.urdf", None, None),
    ("so_arm_description/urdf/so100.urdf", None, None),
    ("so_arm_description/urdf/so101.urdf", None, None),
    ("xarm_description/urdf/xarm7.urdf", None, None),
    ("z1_description/urdf/z1.urdf", None, None),
    ("kinova_description/robots/kinova.urdf", None, None),
    ("double_pendulum_description/urdf/double_pendulum.urdf", None, None),
    ("double_pendulum_description/urdf/double_pendulum_continuous.urdf", None, None),
    ("finger_edu_description/robots/finger_edu.urdf", None, None),
    ("asr_twodof_description/urdf/TwoDofs.urdf", None, None),
    ("talos_data/robots/talos_left_arm.urdf", None, None),
    ("tiago_description/robots/tiago_no_hand.urdf", None, None),
    # A humanoid's arm, cut out by name.
    ("talos_data/robots/talos_reduced.urdf", "torso_2_link", "arm_left_7_link"),
]


def chain_urdf(path: Path, base: str, tip: str) -> str:
    """The URDF reduced, independently of Aaria, to what the import keeps: the links from `base`
    to `tip` and the links hanging off them (past the first movable joint, before the tip) by
    fixed joints only."""
    root = ET.parse(path).getroot()
    joints = root.findall("joint")
    parent_of = {j.find("child").get("link"): j for j in joints}
    children: dict[str, list[ET.Element]] = defaultdict(list)
    for j in joints:
        children[j.find("parent").get("link")].append(j)
    chain, at = [], tip
    while at != base:
        chain.append(parent_of[at])
        at = chain[-1].find("parent").get("link")
    chain.reverse()
    keep_joints = set(map(id, chain))
    keep_links = {base} | {j.find("child").get("link") for j in chain}
    first = next(k for k, j in enumerate(chain) if j.get("type") in MOVABLE)
    for j in chain[first:]:
        link = j.find("child").get("link")
        stack = [] if link == tip else [k for k in children[link] if id(k) not in keep_joints]
        while stack:
            k = stack.pop()
            if k.get("type") == "fixed":
                keep_joints.add(id(k))
                keep_links.add(k.find("child").get("link"))
                stack.extend(children[k.find("child").get("link")])
    for element in list(root):
        if element.tag == "joint" and id(element) not in keep_joints:
            root.remove(element)
        elif element.tag == "link" and element.get("name") not in keep_links:
            root.remove(element)
    return ET.tostring(root, encoding="unicode")


def pin_q(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """Pinocchio's configuration of joint angles `q` (continuous joints take cos, sin)."""
    parts = []
    for joint, value in zip(model.joints[1:], q):
        parts.append([np.cos(value), np.sin(value)] if joint.nq == 2 else [value])
    return np.concatenate(parts)


def close(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.all(np.abs(a - b) <= TOL * (1.0 + np.abs(b))))


def without_passive(robot: aaria.Robot) -> aaria.Robot:
    """The same robot without damping and friction (Pinocchio's ABA and RNEA have neither)."""
    desc = json.loads(robot.to_json())
    for j in desc["joints"]:
        j.pop("damping", None)
        j.pop("friction", None)
    return aaria.Robot.from_json(desc)


@pytest.mark.parametrize(("urdf", "base", "tip"), CHAINS, ids=[f"{c[0].split('/')[-1]}:{c[2]}" for c in CHAINS])
def test_chain_matches_pinocchio(urdf: str, base: str | None, tip: str | None) -> None:
    path = ROBOTS / urdf
    robot = aaria.Robot.from_urdf(path, base=base, tip=tip)
    assert aaria.Robot.from_urdf(path.read_text(), base=base, tip=tip).to_json() == robot.to_json()
    root = ET.parse(path).getroot()
    links = {link.get("name") for link in root.findall("link")}
    children = {j.find("child").get("link") for j in root.findall("joint")}
    base = base or next(iter(links - children))
    if tip is None:
        tip = _default_tip(root, robot.dof)
    model = pin.buildModelFromXML(chain_urdf(path, base, tip))
    data = model.createData()
    n = robot.dof
    assert model.nv == n
    passive_free = without_passive(robot)
    tip_frame = model.getFrameId(tip)
    rng = np.random.default_rng(len(urdf))
    for _ in range(5):
        q, qd = rng.uniform(-1.5, 1.5, n), rng.uniform(-2, 2, n)
        tau, qdd = rng.uniform(-10, 10, n), rng.uniform(-5, 5, n)
        qp = pin_q(model, q)
        m = pin.crba(model, data, qp)
        assert close(robot.mass_matrix(q), np.triu(m) + np.triu(m, 1).T)
        assert close(passive_free.inverse_dynamics(q, qd, qdd), pin.rnea(model, data, qp, qd, qdd))
        assert close(passive_free.forward_dynamics(q, qd, tau), pin.aba(model, data, qp, qd, tau))
        pin.framesForwardKinematics(model, data, qp)
        assert close(robot.tool_pose(q), data.oMf[tip_frame].homogeneous)
        # Each joint's screw axis in the world (at the world origin) against Pinocchio's Jacobian.
        jacobian = pin.computeJointJacobians(model, data, qp)
        poses = robot.forward_kinematics(q)[-n:]  # the movable bodies (after any fixed base rows)
        desc = json.loads(robot.to_json())["joints"][-n:]
        for k, (pose, joint) in enumerate(zip(poses, desc)):
            z, origin = pose[:3, 2], pose[:3, 3]
            screw = np.concatenate([np.cross(origin, z), z]) if joint["type"] == "revolute" else np.concatenate([z, np.zeros(3)])
            assert close(screw, jacobian[:, k])


def _default_tip(root: ET.Element, dof: int) -> str:
    """The documented default tip, found independently: the leaf whose chain has the most
    movable joints (`dof`) if there is one such leaf, else the child of that chain's last
    movable joint (each URDF in CHAINS without a tip has one such chain)."""
    joints = root.findall("joint")
    parent_of = {j.find("child").get("link"): j for j in joints}
    parents = {j.find("parent").get("link") for j in joints}

    def movable_above(link: str) -> int:
        count = 0
        while link in parent_of:
            count += parent_of[link].get("type") in MOVABLE
            link = parent_of[link].find("parent").get("link")
        return count

    ends = [link for link in parent_of if link not in parents and movable_above(link) == dof]
    if len(ends) == 1:
        return ends[0]
    return next(link for link, j in parent_of.items() if j.get("type") in MOVABLE and movable_above(link) == dof)


def test_joint_properties_come_from_the_urdf() -> None:
    path = ROBOTS / "panda_description/urdf/panda.urdf"
    robot = aaria.Robot.from_urdf(path, tip="panda_link8")
    joints = json.loads(robot.to_json())["joints"]
    urdf = {j.get("name"): j for j in ET.parse(path).getroot().findall("joint")}
    for k, joint in enumerate(joints):
        source = urdf[f"panda_joint{k + 1}"]
        limit = source.find("limit")
        assert joint["limits"] == [float(limit.get("lower")), float(limit.get("upper"))]
        assert joint["effort_limit"] == float(limit.get("effort"))
        dynamics = source.find("dynamics")
        assert joint.get("damping", 0.0) == float(dynamics.get("damping", 0.0) if dynamics is not None else 0.0)
    assert len(joints) == 7 and robot.dof == 7


def test_the_docs_example_runs() -> None:
    text = (Path(__file__).resolve().parents[2] / "docs" / "urdf.md").read_text(encoding="utf-8")
    blocks = [part.split("```", 1)[0] for part in text.split("```python\n")[1:]]
    namespace: dict[str, object] = {}
    for block in blocks:
        exec(compile(block, "docs/urdf.md", "exec"), namespace)
    assert len(blocks) == 3
    assert namespace["panda"].dof == 7 and namespace["arm"].dof == 7  # type: ignore[attr-defined]


def test_pickles_and_reads_back_exactly() -> None:
    import pickle

    robot = aaria.Robot.from_urdf(ROBOTS / "so_arm_description/urdf/so100.urdf")
    again = pickle.loads(pickle.dumps(robot))
    q = np.linspace(-1, 1, robot.dof)
    assert np.array_equal(again.mass_matrix(q), robot.mass_matrix(q))


URDF = """<robot name="r">
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="c"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="j1" type="{t1}"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="{t2}"><parent link="{p2}"/><child link="c"/><axis xyz="{axis}"/>{extra}</joint>
</robot>"""


@pytest.mark.parametrize(
    ("fields", "path", "words"),
    [
        (dict(t2="floating"), 'urdf.joint["j2"]', "floating joints are not supported"),
        (dict(t2="spherical"), 'urdf.joint["j2"]', "not supported"),
        (dict(extra='<mimic joint="j1"/>'), 'urdf.joint["j2"]', "mimic"),
        (dict(axis="0 0 0"), 'urdf.joint["j2"]', "non-zero"),
        (dict(p2="nowhere"), 'urdf.joint["j2"]', "not in the URDF"),
        (dict(p2="a"), "tip", "pass tip="),
        (dict(t1="fixed", t2="fixed"), "urdf", "no movable joint"),
    ],
)
def test_bad_urdf_is_refused_naming_the_element(fields: dict[str, str], path: str, words: str) -> None:
    text = URDF.format(**{"t1": "revolute", "t2": "revolute", "p2": "b", "axis": "0 1 0", "extra": "", **fields})
    with pytest.raises(SpecError) as err:
        aaria.Robot.from_urdf(text)
    assert err.value.path == path and words in str(err.value)


def test_bad_arguments_are_refused() -> None:
    text = URDF.format(t1="revolute", t2="revolute", p2="b", axis="0 1 0", extra="")
    for kwargs, path in [({"base": "x"}, "base"), ({"tip": "panda"}, "tip"), ({"base": "c", "tip": "a"}, "tip")]:
        with pytest.raises(SpecError) as err:
            aaria.Robot.from_urdf(text, **kwargs)
        assert err.value.path == path
    with pytest.raises(SpecError, match="urdf"):
        aaria.Robot.from_urdf("<robot><link></robot>")
    with pytest.raises(SpecError, match="cannot read"):
        aaria.Robot.from_urdf("/no/such/file.urdf")
    assert aaria.Robot.from_urdf(text).dof == 2


LINK = '<link name="{0}"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>'


def test_loops_and_duplicate_names_are_refused() -> None:
    """A loop of joints below the root (each link with one parent) once made the chain search
    run forever; duplicate names made the result depend on hash order."""
    links = "".join(LINK.format(n) for n in "RABC")
    joint = '<joint name="{0}" type="revolute"><parent link="{1}"/><child link="{2}"/><axis xyz="0 0 1"/></joint>'
    loop = f'<robot name="r">{links}{joint.format("ab", "A", "B")}{joint.format("ba", "B", "A")}{joint.format("ac", "A", "C")}</robot>'
    with pytest.raises(SpecError, match="loop") as err:
        aaria.Robot.from_urdf(loop)
    assert err.value.path == "urdf"
    twice = f'<robot name="r">{links}{LINK.format("A")}{joint.format("ra", "R", "A")}</robot>'
    with pytest.raises(SpecError, match="same name"):
        aaria.Robot.from_urdf(twice)


def test_nearly_parallel_axes_of_a_rounded_pi_are_made_parallel() -> None:
    """`rpy="3.14159265 0 0"` turns the second axis 3.6e-9 rad off anti-parallel: the common
    normal was NaN (or kilometres away); the axes are now made exactly anti-parallel, which moves
    the dynamics by the URDF's own rounding."""
    links = "".join(LINK.format(n) for n in "abc")
    text = (
        f'<robot name="r">{links}'
        '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>'
        '<limit lower="-3" upper="3" effort="10" velocity="1"/></joint>'
        '<joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.3 0 0" rpy="3.14159265 0 0"/>'
        '<axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint></robot>'
    )
    robot = aaria.Robot.from_urdf(text)
    rows = json.loads(robot.to_json())["joints"]
    assert all(np.isfinite([j[k] for k in ("alpha", "a", "theta", "d")]).all() for j in rows)
    assert abs(rows[1]["a"] - 0.3) < 1e-6 and abs(abs(rows[1]["alpha"]) - np.pi) < 1e-6
    model = pin.buildModelFromXML(text)
    q = np.array([0.4, -0.7])
    m = pin.crba(model, model.createData(), q)
    np.testing.assert_allclose(robot.mass_matrix(q), np.triu(m) + np.triu(m, 1).T, rtol=1e-6, atol=1e-8)


def long_chain(links: int) -> str:
    """A URDF of `links` links in a chain of fixed joints, with one revolute joint in the middle."""
    parts = ['<robot name="long">'] + [
        f'<link name="l{i}"><inertial><mass value="0.01"/><inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        for i in range(links)
    ]
    for i in range(1, links):
        kind = "revolute" if i == links // 2 else "fixed"
        limit = '<limit lower="-1" upper="1" effort="10" velocity="1"/><axis xyz="0 0 1"/>' if kind == "revolute" else ""
        parts.append(f'<joint name="j{i}" type="{kind}"><parent link="l{i - 1}"/><child link="l{i}"/><origin xyz="0 0 0.001"/>{limit}</joint>')
    return "".join(parts + ["</robot>"])


def test_deep_and_large_urdfs_are_refused_or_read_without_a_crash() -> None:
    """Nesting beyond the importer's bound is a SpecError, not a stack overflow; a chain of
    100 000 links imports (the tree walks are linear in the links)."""
    deep = "<robot>" + "<a>" * 1_000_000 + "</a>" * 1_000_000 + "</robot>"
    with pytest.raises(SpecError, match="nest deeper"):
        aaria.Robot.from_urdf(deep)
    robot = aaria.Robot.from_urdf(long_chain(100_000))
    assert robot.dof == 1
    assert robot.mass_matrix(np.zeros(1))[0, 0] > 0


def test_urdf_and_json_texts_with_a_byte_order_mark_are_texts_not_paths(tmp_path: Path) -> None:
    urdf = long_chain(3)
    assert aaria.Robot.from_urdf("\ufeff" + urdf).dof == 1
    (tmp_path / "arm.urdf").write_text("\ufeff" + urdf, encoding="utf-8")
    assert aaria.Robot.from_urdf(tmp_path / "arm.urdf").dof == 1
    spec = "\ufeff" + json.dumps(aaria.load_spec("aaria-v0"))
    assert aaria.Robot.sample(spec, seed=0).dof >= 1


def test_repr_names_fixed_joints() -> None:
    revolute = {"type": "revolute", "alpha": 0.0, "a": 0.2, "theta": 0.0, "d": 0.0, "mass": 1.0, "com": [0.1, 0, 0]}
    robot = aaria.Robot.from_json({"joints": [{"type": "fixed", "alpha": 0.0, "a": 0.1, "theta": 0.0, "d": 0.0}, revolute]})
    assert 'joints="FR"' in repr(robot)
