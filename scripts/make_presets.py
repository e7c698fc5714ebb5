"""Writes the robot presets, crates/robot/presets/*.json, from their published tables.

Run: python scripts/make_presets.py   (needs `pip install example-robot-data` for the UR5's URDF)

Each preset is a spec file: `name`, `description` (what it is and where every number comes from)
and `robot`, the concrete robot as Aaria's MDH description (docs/spec.md). The tables below are
the sources' numbers as published; where a source is not a physical body (a link inertia that
violates the triangle inequality) the change made is stated in the description. Robots given in
standard DH (the PUMA 560) are written as a URDF of their DH frames and converted with
`aaria.Robot.from_urdf`, whose MDH rows are exact (docs/urdf.md); tests/physics/test_presets.py checks each
preset against an independent model (Pinocchio built from the source table, or from the URDF).
"""

from __future__ import annotations

import json
import math
from importlib.metadata import distribution
from pathlib import Path
from typing import Any

import aaria

OUT = Path(__file__).resolve().parents[1] / "crates" / "robot" / "presets"
PI = math.pi

# --- Franka Emika Panda -------------------------------------------------------------------------
# Kinematics: Franka's MDH table (Craig's convention; Franka Control Interface documentation,
# "Robot and interface specifications"), rows (alpha_{i-1}, a_{i-1}, d_i), theta_i = q_i; the
# flange 0.107 m along z_7. Dynamics: C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano,
# A. De Luca, "Dynamic Identification of the Franka Emika Panda Robot With Retrieval of Feasible
# Parameters Using Penalty-Based Optimization", IEEE RA-L 4(4), 2019, supplementary material
# Tables VIII (masses, centres of mass in the link frames) and IX (inertia about the centre of
# mass, link-frame axes: Ixx, Ixy, Ixz, Iyy, Iyz, Izz). Limits: Franka's datasheet.
PANDA_MDH = [
    (0.0, 0.0, 0.333),
    (-PI / 2, 0.0, 0.0),
    (PI / 2, 0.0, 0.316),
    (PI / 2, 0.0825, 0.0),
    (-PI / 2, -0.0825, 0.384),
    (PI / 2, 0.0, 0.0),
    (PI / 2, 0.088, 0.0),
]
PANDA_MASS = [4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 7.35522e-01]
PANDA_COM = [
    (3.875e-03, 2.081e-03, 0.0),
    (-3.141e-03, -2.872e-02, 3.495e-03),
    (2.7518e-02, 3.9252e-02, -6.6502e-02),
    (-5.317e-02, 1.04419e-01, 2.7454e-02),
    (-1.1953e-02, 4.1065e-02, -3.8437e-02),
    (6.0149e-02, -1.4117e-02, -1.0517e-02),
    (1.0517e-02, -4.252e-03, 6.1597e-02),
]
PANDA_INERTIA = [
    (7.0337e-01, -1.3900e-04, 6.7720e-03, 7.0661e-01, 1.9169e-02, 9.1170e-03),
    (7.9620e-03, -3.9250e-03, 1.0254e-02, 2.8110e-02, 7.0400e-04, 2.5995e-02),
    (3.7242e-02, -4.7610e-03, -1.1396e-02, 3.6155e-02, -1.2805e-02, 1.0830e-02),
    (2.5853e-02, 7.7960e-03, -1.3320e-03, 1.9552e-02, 8.6410e-03, 2.8323e-02),
    (3.5549e-02, -2.1170e-03, -4.0370e-03, 2.9474e-02, 2.2900e-04, 8.6270e-03),
    (1.9640e-03, 1.0900e-04, -1.1580e-03, 4.3540e-03, 3.4100e-04, 5.4330e-03),
    (1.2516e-02, -4.2800e-04, -1.1960e-03, 1.0027e-02, -7.4100e-04, 4.8150e-03),
]
PANDA_LIMITS = [(-2.8973, 2.8973), (-1.7628, 1.7628), (-2.8973, 2.8973), (-3.0718, -0.0698), (-2.8973, 2.8973), (-0.0175, 3.7525), (-2.8973, 2.8973)]
PANDA_EFFORT = [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]


def sym(xx: float, xy: float, xz: float, yy: float, yz: float, zz: float) -> list[list[float]]:
    return [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]


def panda() -> dict[str, Any]:
    joints = []
    for (alpha, a, d), m, com, inertia, limits, effort in zip(PANDA_MDH, PANDA_MASS, PANDA_COM, PANDA_INERTIA, PANDA_LIMITS, PANDA_EFFORT):
        joints.append(
            {
                "type": "revolute",
                "alpha": alpha,
                "a": a,
                "theta": 0.0,
                "d": d,
                "mass": m,
                "com": list(com),
                "inertia": sym(*inertia),
                "effort_limit": effort,
                "limits": list(limits),
            }
        )
    robot = {"gravity": [0.0, 0.0, -9.81], "joints": joints, "tool": {"alpha": 0.0, "a": 0.0, "theta": 0.0, "d": 0.107}}
    description = (
        "Franka Emika Panda, 7 joints, tool frame at the flange. Kinematics: Franka's modified-DH table (Craig's "
        "convention; Franka Control Interface documentation, robot and interface specifications). Dynamics: Gaz, "
        "Cognetti, Oliva, Robuffo Giordano, De Luca, 'Dynamic Identification of the Franka Emika Panda Robot With "
        "Retrieval of Feasible Parameters Using Penalty-Based Optimization', IEEE RA-L 4(4), 2019, supplementary "
        "material Tables VIII (masses, centres of mass) and IX (inertias about the centres of mass), link frames = "
        "the MDH frames. Joint limits and torque limits: Franka's datasheet. Not included: the paper's friction "
        "model (a sigmoid of the velocity, which Aaria's viscous + Coulomb joints do not hold) and the motors' "
        "inertia (identified lumped into the link inertias)."
    )
    return {"name": "panda", "description": description, "robot": robot}


# --- PUMA 560 -----------------------------------------------------------------------------------
# P. Corke and B. Armstrong-Helouvry, "A search for consensus among model parameters reported for
# the PUMA 560 robot", ICRA 1994, as tabulated in Corke's Robotics Toolbox (Puma560, standard DH):
# per link (d, a, alpha), mass, centre of mass r in link frame i, inertia about it
# (Lxx, Lyy, Lzz; products zero), joint limits (Wang & Chen 1991). Link 1's mass is 0 and its
# inertia only Lyy = 0.35 (Armstrong et al. 1986 found no other value; link 1 turns about its y
# axis only, so Lxx and Lzz do not enter the dynamics).
PUMA = [
    # d, a, alpha, m, r, (Lxx, Lyy, Lzz), qlim (deg)
    (0.672, 0.0, PI / 2, 0.0, (0.0, 0.0, 0.0), (0.0, 0.35, 0.0), (-160, 160)),
    (0.0, 0.4318, 0.0, 17.4, (-0.3638, 0.006, 0.2275), (0.13, 0.524, 0.539), (-45, 225)),
    (0.15005, 0.0203, -PI / 2, 4.8, (-0.0203, -0.0141, 0.070), (0.066, 0.086, 0.0125), (-225, 45)),
    (0.4318, 0.0, PI / 2, 0.82, (0.0, 0.019, 0.0), (1.8e-3, 1.3e-3, 1.8e-3), (-110, 170)),
    (0.0, 0.0, -PI / 2, 0.34, (0.0, 0.0, 0.0), (0.3e-3, 0.4e-3, 0.3e-3), (-100, 100)),
    (0.0, 0.0, 0.0, 0.09, (0.0, 0.0, 0.032), (0.15e-3, 0.15e-3, 0.04e-3), (-266, 266)),
]


def physical_moments(link: int, moments: tuple[float, float, float]) -> tuple[float, float, float]:
    """The published moments, made a physical body where they are not: link 1's Lxx = Lzz =
    Lyy/2 (they do not enter its dynamics); link 3's Lxx raised from 0.066 to 0.0735, the least
    change of one moment that meets the triangle inequality (0.066 + 0.0125 < 0.086)."""
    lxx, lyy, lzz = moments
    if link == 0:
        return lyy / 2, lyy, lyy / 2
    if lxx + lzz < lyy:
        return lyy - lzz, lyy, lzz
    return lxx, lyy, lzz


def standard_dh_urdf(rows: list[tuple[Any, ...]]) -> str:
    """A URDF whose link i is standard-DH frame i: joint i turns about z_{i-1}, then the fixed
    Tz(d)·Tx(a)·Rx(alpha) to frame i, where link i's inertial is."""
    parts = ['<robot name="dh">', '<link name="frame0"/>']
    for i, (d, a, alpha, m, r, moments, _) in enumerate(rows, start=1):
        lxx, lyy, lzz = physical_moments(i - 1, moments)
        parts += [
            f'<link name="turn{i}"/>',
            f'<joint name="joint{i}" type="revolute"><parent link="frame{i - 1}"/><child link="turn{i}"/>'
            f'<axis xyz="0 0 1"/><limit lower="{math.radians(rows[i - 1][6][0])!r}" upper="{math.radians(rows[i - 1][6][1])!r}" effort="0" velocity="1"/></joint>',
            f'<link name="frame{i}"><inertial><origin xyz="{r[0]!r} {r[1]!r} {r[2]!r}"/><mass value="{m!r}"/>'
            f'<inertia ixx="{lxx!r}" ixy="0" ixz="0" iyy="{lyy!r}" iyz="0" izz="{lzz!r}"/></inertial></link>',
            f'<joint name="dh{i}" type="fixed"><parent link="turn{i}"/><child link="frame{i}"/><origin xyz="{a!r} 0 {d!r}" rpy="{alpha!r} 0 0"/></joint>',
        ]
    return "\n".join(parts + ["</robot>"])


def puma560() -> dict[str, Any]:
    robot = json.loads(aaria.Robot.from_urdf(standard_dh_urdf(PUMA), tip="frame6").to_json())
    description = (
        "Unimation PUMA 560, 6 joints, tool frame = Corke's standard-DH frame 6. Kinematic and dynamic parameters: "
        "Corke & Armstrong-Helouvry, 'A search for consensus among model parameters reported for the PUMA 560 robot', "
        "ICRA 1994 (Armstrong, Khatib & Burdick 1986 and others), as tabulated in Corke's Robotics Toolbox (Puma560, "
        "standard DH, joint limits from Wang & Chen 1991), converted exactly to modified DH. Changed to be a physical "
        "body: link 1's Lxx = Lzz = 0.175 (published: Lyy = 0.35 only, the others do not enter its dynamics) and link "
        "3's Lxx = 0.0735 (published 0.066, which with Lzz = 0.0125 violates the triangle inequality against "
        "Lyy = 0.086). Not included: the motors' inertia (Jm·G², e.g. 0.78 kg·m² at joint 1) and friction."
    )
    return {"name": "puma560", "description": description, "robot": robot}


# --- Universal Robots UR5 -----------------------------------------------------------------------
def ur5() -> dict[str, Any]:
    robots = Path(str(distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots")))
    robot = json.loads(aaria.Robot.from_urdf(robots / "ur_description/urdf/ur5_robot.urdf", tip="tool0").to_json())
    description = (
        "Universal Robots UR5 (CB series), 6 joints, tool frame = tool0 (the flange). Imported with Robot.from_urdf "
        "from ROS-Industrial's ur_description ur5_robot.urdf as example-robot-data 6.0.0 ships it: Universal Robots' "
        "DH geometry (d1 = 0.089159, a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823 m) and link "
        "masses (3.7, 8.393, 2.275, 1.219, 1.219, 0.1879 kg), with ur_description's centres of mass and inertias "
        "(cylinders about the link axes), joint limits (±2π, the elbow ±π) and torque limits (150, 150, 150, 28, 28, 28 N·m)."
    )
    return {"name": "ur5", "description": description, "robot": robot}


def main() -> None:
    OUT.mkdir(exist_ok=True)
    for preset in (panda(), puma560(), ur5()):
        aaria.Robot.from_json(preset["robot"])  # a valid robot
        path = OUT / f"{preset['name']}.json"
        path.write_text(json.dumps(preset, indent=1) + "\n", encoding="utf-8")
        print(f"wrote {path.relative_to(OUT.parents[2])}: {len(preset['robot']['joints'])} joints")


if __name__ == "__main__":
    main()
