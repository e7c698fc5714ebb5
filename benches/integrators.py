"""Error of every integrator on the thesis beams against an independent integration.

    python benches/integrators.py        # needs scipy; prints the table of docs/dynamics.md

For the lightest and the heaviest beam of envs/thesis-swing.json, each integrator and step: the
worst error of q, qd and qdd over the three excitations (ramp, filtered step, sine; 10 s at
100 Hz), as a fraction of each channel's range, against scipy's Radau at rtol 1e-10 with
`Robot.forward_dynamics` as the right-hand side (the helpers of tests/physics/test_trajectory_oracle.py).
Then the same for random 6-joint `aaria-v0` robots (limits and friction off, 5 s of random
torques held over each 10 ms control step). Then the step the shipped env specs use, chosen by
accuracy: the error of one 10 ms control step from the exact state under the envs' own efforts
(uniform actions times the effort limits, 20 N·m and 100 N) on `aaria-v0` robots of every shape
(`python benches/integrators.py --env` runs only this table).
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

import numpy as np

import aaria

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "physics"))
from test_trajectory_oracle import channel_errors, piecewise_radau, radau, thesis_torque  # noqa: E402

BEAMS = [("lightest (I = 0.0043 kg·m²)", 1000.0, 0.2), ("heaviest (I = 4.27 kg·m²)", 8000.0, 1.0)]
SCHEMES = [("euler", 1e-3), ("rk4", 1e-3), ("exponential", 1e-2), ("exponential", 5e-3), ("exponential", 2e-3), ("exponential", 1e-3), ("exponential", 5e-4)]


def worst_errors(density: float, length: float, integrator: str, dt: float, out: Path) -> dict[str, float]:
    spec = aaria.load_spec("thesis-swing")
    spec["robot"]["joints"][0]["link"]["density"] = density
    spec["robot"]["tool"]["a"] = length
    spec["simulation"].update(dt=dt, substeps=int(round(0.01 / dt)), integrator=integrator)
    ds = aaria.datasets.load(aaria.datasets.generate(spec, 1, out, seed=0, progress=False))
    record = json.loads((out / "robots.jsonl").read_text().splitlines()[0])
    robot = aaria.Robot.from_json(record.get("robot", record))
    times = np.arange(ds.data.shape[1]) / ds.manifest["rate_hz"]
    worst = {"q": 0.0, "qd": 0.0, "qdd": 0.0}
    for copy in ("ramp", "step", "sine"):
        tau = thesis_torque(copy)
        ref = radau(robot, lambda t, tau=tau: np.array([tau(t)]), times, np.zeros(1), np.zeros(1))
        for name in worst:
            got = ds.data[0, :, ds.channel(f"{copy}.{name}0")].astype(np.float64)
            worst[name] = max(worst[name], float(np.abs(got - ref[name][:, 0]).max() / np.ptp(ref[name])))
    return worst


def six_joint_robots(count: int) -> list[aaria.Robot]:
    """The first `count` 6-joint robots of the aaria-v0 spec's seeds, limits and friction off."""
    spec, robots, seed = aaria.load_spec("aaria-v0"), [], 0
    while len(robots) < count:
        desc = json.loads(aaria.Robot.sample(spec, seed=seed).to_json())
        seed += 1
        if len(desc["joints"]) != 6:
            continue
        for joint in desc["joints"]:
            joint.pop("limits", None)
            joint["friction"] = 0.0
        robots.append(aaria.Robot.from_json(desc))
    return robots


def random_robot_table(count: int = 3) -> None:
    print("\n| robots | integrator | dt | q | q̇ | q̈ |\n|---|---|---|---|---|---|")
    control, steps = 0.01, 500
    rng = np.random.default_rng(0)
    cases = []
    for robot in six_joint_robots(count):
        torques = rng.uniform(-5.0, 5.0, (steps, 6)) * np.sin(np.linspace(0, 6, steps))[:, None]
        times = np.arange(steps + 1) * control
        cases.append((robot, torques, piecewise_radau(robot, torques, times)))
    for integrator, dt in SCHEMES:
        worst = dict.fromkeys(("q", "qd", "qdd"), 0.0)
        for robot, torques, ref in cases:
            run = robot.simulate(np.zeros(6), np.zeros(6), torques, steps, dt=dt, substeps=int(round(control / dt)), integrator=integrator)
            for name in worst:
                worst[name] = max(worst[name], float(channel_errors(run[name][1:], ref[name][1:]).max()))
        print(f"| {count} random 6-joint | {integrator} | {dt * 1e3:g} ms | {worst['q']:.1e} | {worst['qd']:.1e} | {worst['qdd']:.1e} |", flush=True)


ENV_SCHEMES = [("exponential", 1e-2), ("exponential", 5e-3), ("exponential", 2.5e-3), ("exponential", 2e-3), ("exponential", 1e-3), ("rk4", 1e-3)]


def env_effort_cases(count: int, steps: int = 300) -> list[tuple[aaria.Robot, np.ndarray, dict[str, np.ndarray]]]:
    """`count` aaria-v0 robots (seeds from 100; limits and friction off) with `steps` control
    steps of the envs' efforts, uniform actions times the effort limits, and their exact states."""
    spec, rng, cases, seed = aaria.load_spec("aaria-v0"), np.random.default_rng(0), [], 100
    effort = {"revolute": spec["action"]["revolute_effort"], "prismatic": spec["action"]["prismatic_effort"]}
    while len(cases) < count:
        desc = json.loads(aaria.Robot.sample(spec["robot"], seed=seed).to_json())
        seed += 1
        for joint in desc["joints"]:
            joint.pop("limits", None)
            joint["friction"] = 0.0
        robot = aaria.Robot.from_json(desc)
        torques = rng.uniform(-1, 1, (steps, robot.dof)) * np.array([effort[j["type"]] for j in desc["joints"]])
        cases.append((robot, torques, piecewise_radau(robot, torques, np.arange(steps + 1) * 0.01)))
    return cases


def env_effort_table(count: int = 8) -> None:
    """Worst error of one control step from the exact state, as a fraction of each channel's range
    over the run, per scheme."""
    print("\n| robots | integrator | dt | q | q̇ |\n|---|---|---|---|---|")
    cases = env_effort_cases(count)
    for integrator, dt in ENV_SCHEMES:
        worst = {"q": 0.0, "qd": 0.0}
        for robot, torques, ref in cases:
            ranges = {name: np.ptp(ref[name], axis=0) for name in worst}
            for k in range(len(torques)):
                run = robot.simulate(ref["q"][k], ref["qd"][k], torques[k], 1, dt=dt, substeps=int(round(0.01 / dt)), integrator=integrator)
                for name, r in ranges.items():
                    err = np.abs(run[name][1] - ref[name][k + 1]) / np.maximum(r, 1e-6 * r.max())
                    worst[name] = max(worst[name], float(err.max()))
        print(f"| {count} aaria-v0 robots, env efforts | {integrator} | {dt * 1e3:g} ms | {worst['q']:.1e} | {worst['qd']:.1e} |", flush=True)


def main() -> None:
    if "--env" in sys.argv:
        env_effort_table()
        return
    print("| beam | integrator | dt | q | q̇ | q̈ |\n|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for k, (beam, density, length) in enumerate(BEAMS):
            for j, (integrator, dt) in enumerate(SCHEMES):
                w = worst_errors(density, length, integrator, dt, Path(tmp) / f"{k}-{j}")
                print(f"| {beam} | {integrator} | {dt * 1e3:g} ms | {w['q']:.1e} | {w['qd']:.1e} | {w['qdd']:.1e} |", flush=True)
    random_robot_table()
    env_effort_table()


if __name__ == "__main__":
    main()
