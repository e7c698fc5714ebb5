"""Recorded trajectories are those of the physical system: every recorded channel matches an
independent high-accuracy integration (scipy's Radau at rtol 1e-10, the right-hand side from the
dynamics that Pinocchio checks to 1e-14) within 1e-3 of its range, at the shipped spec's step."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate

import aaria

TOLERANCE = 1e-3  # of each channel's range over the episode


def thesis_torque(copy: str) -> Callable[[float], float]:
    """The thesis spec's excitations as functions of time (N·m): they are continuous inputs."""
    spec = {c["name"]: c["joints"] for c in aaria.load_spec("thesis-swing")["excitation"]["copies"]}[copy]
    peak = spec["peak"]
    if copy == "ramp":
        return lambda t: peak * min(t / spec["rise"], 1.0)
    if copy == "sine":
        return lambda t: peak * np.sin(spec["frequency"] * t)
    on, off, tc = spec["on"], spec["off"], spec["time_constant"]

    def step(t: float) -> float:
        if t < on:
            return 0.0
        top = peak * (1.0 - np.exp(-(min(t, off) - on) / tc))
        return top if t < off else top * np.exp(-(t - off) / tc)

    return step


def radau(robot: aaria.Robot, tau: Callable[[float], np.ndarray], times: np.ndarray, q0: np.ndarray, qd0: np.ndarray) -> dict[str, np.ndarray]:
    """q, qd and the instantaneous qdd of the physical system at `times`."""
    n = robot.dof

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        return np.concatenate([y[n:], robot.forward_dynamics(y[:n], y[n:], tau(t))])

    sol = integrate.solve_ivp(rhs, (times[0], times[-1]), np.concatenate([q0, qd0]), method="Radau", rtol=1e-10, atol=1e-12, t_eval=times, max_step=0.01)
    assert sol.success, sol.message
    q, qd = sol.y[:n].T, sol.y[n:].T
    qdd = np.array([robot.forward_dynamics(a, b, tau(t)) for t, a, b in zip(times, q, qd)])
    return {"q": q, "qd": qd, "qdd": qdd}


def relative_error(got: np.ndarray, ref: np.ndarray) -> float:
    return float(np.abs(got - ref).max() / max(np.ptp(ref), 1e-12))


def thesis_beams(out: Path, episodes: int, density: float | None = None, length: float | None = None) -> list[tuple[aaria.Robot, np.ndarray, list[str]]]:
    """Episodes of the thesis spec (the beam's density and length fixed when given):
    `(robot, record (T, channels), channel names)` each."""
    spec = aaria.load_spec("thesis-swing")
    if density is not None:
        spec["robot"]["joints"][0]["link"]["density"] = density
    if length is not None:
        spec["robot"]["tool"]["a"] = length
    ds = aaria.datasets.load(aaria.datasets.generate(spec, episodes, out, seed=0, progress=False))
    robots = [json.loads(line) for line in (Path(out) / "robots.jsonl").read_text().splitlines()]
    return [(aaria.Robot.from_json(r.get("robot", r)), np.asarray(ds.data[e]), ds.channels) for e, r in enumerate(robots)]


@pytest.fixture(scope="module")
def beams(tmp_path_factory: pytest.TempPathFactory) -> list[tuple[aaria.Robot, np.ndarray, list[str]]]:
    """Beams across the whole length and density range: the lightest and the heaviest the spec
    allows, and random draws between."""
    root = tmp_path_factory.mktemp("thesis")
    lightest = thesis_beams(root / "light", 1, density=1000.0, length=0.2)
    heaviest = thesis_beams(root / "heavy", 1, density=8000.0, length=1.0)
    return lightest + heaviest + thesis_beams(root / "random", 3)


def test_the_default_integrator_is_the_exponential_one() -> None:
    for name in aaria.spec_names():
        assert aaria.load_spec(name)["simulation"]["integrator"] == "exponential", name


@pytest.mark.parametrize("copy", ["ramp", "step", "sine"])
def test_thesis_beams_match_radau(beams: list[tuple[aaria.Robot, np.ndarray, list[str]]], copy: str) -> None:
    rate = 1.0 / (aaria.load_spec("thesis-swing")["simulation"]["dt"] * aaria.load_spec("thesis-swing")["simulation"]["substeps"])
    tau = thesis_torque(copy)
    inertias = []
    for e, (robot, record, channels) in enumerate(beams):
        times = np.arange(record.shape[0]) / rate
        inertias.append(robot.mass_matrix([0.0])[0, 0])
        ref = radau(robot, lambda t: np.array([tau(t)]), times, np.zeros(1), np.zeros(1))
        for name in ("q", "qd", "qdd"):
            got = record[:, channels.index(f"{copy}.{name}0")].astype(np.float64)
            err = relative_error(got, ref[name][:, 0])
            assert err < TOLERANCE, f"beam {e} (I = {inertias[-1]:.4f} kg·m², {copy}.{name}): {err:.1e} of the range"
    assert min(inertias) < 0.005 and max(inertias) > 4.0, "the lightest and heaviest beams are checked"


def piecewise_radau(robot: aaria.Robot, torques: np.ndarray, times: np.ndarray) -> dict[str, np.ndarray]:
    """The states at `times` (from rest) when `torques[k]` holds over `[times[k], times[k+1])`, and
    at each `times[r]` (r >= 1) the acceleration under the torque that held up to it."""
    n = robot.dof
    q, qd = [np.zeros(n)], [np.zeros(n)]
    for k in range(len(times) - 1):
        piece = radau(robot, lambda t, k=k: torques[k], times[k : k + 2], q[-1], qd[-1])
        q.append(piece["q"][-1])
        qd.append(piece["qd"][-1])
    held = np.concatenate([torques[:1], torques[: len(times) - 1]])
    qdd = robot.forward_dynamics(np.array(q), np.array(qd), held)
    return {"q": np.array(q), "qd": np.array(qd), "qdd": qdd}


def channel_errors(got: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Worst error of each channel (the last axis) over the time axis (the first) as a fraction
    of the channel's range; a channel that barely moves is measured against a millionth of the
    largest range of its group (the remaining axes)."""
    got, ref = got.reshape(len(got), -1), ref.reshape(len(ref), -1)
    ranges = np.ptp(ref, axis=0)
    return np.abs(got - ref).max(axis=0) / np.maximum(ranges, 1e-6 * ranges.max())


def test_random_robots_match_radau_over_5_s() -> None:
    """aaria-v0 robots (limits and friction off) under torques held over each control step:
    q, qd, qdd and the ideal readings of an IMU on every link."""
    spec = aaria.load_spec("aaria-v0")
    dt, substeps = spec["simulation"]["dt"], spec["simulation"]["substeps"]
    steps = int(round(5.0 / (dt * substeps)))
    rng = np.random.default_rng(0)
    for seed in range(2):
        desc = json.loads(aaria.Robot.sample(spec, seed=seed).to_json())
        for joint in desc["joints"]:
            joint.pop("limits", None)
            joint["friction"] = 0.0
        robot = aaria.Robot.from_json(desc)
        n = robot.dof
        torques = rng.uniform(-5.0, 5.0, (steps, n)) * np.sin(np.linspace(0, 6, steps))[:, None]
        run = robot.simulate(np.zeros(n), np.zeros(n), torques, steps, dt=dt, substeps=substeps, integrator="exponential")
        ref = piecewise_radau(robot, torques, run["t"])
        for name in ("q", "qd", "qdd"):
            worst = channel_errors(run[name][1:], ref[name][1:])
            assert worst.max() < TOLERANCE, f"robot {seed} {name}: {worst.max():.1e} of the range (joint {worst.argmax()})"
        mounts = robot.imu_mounts(placement="fractions", values=[0.5])
        imu_got = robot.ideal_imu(run["q"][1:], run["qd"][1:], run["qdd"][1:], mounts)
        imu_ref = robot.ideal_imu(ref["q"][1:], ref["qd"][1:], ref["qdd"][1:], mounts)
        for kind, got, want in zip(("gyro", "accelerometer"), imu_got, imu_ref):
            worst = channel_errors(got, want)
            assert worst.max() < TOLERANCE, f"robot {seed} {kind}: {worst.max():.1e} of the range"


def without_limits(value: object) -> None:
    """Removes every `limits` of a spec's joints in place (a limit's impact lands in the step it
    happens in, so its time depends on the step)."""
    if isinstance(value, dict):
        value.pop("limits", None)
        for v in value.values():
            without_limits(v)
    elif isinstance(value, list):
        for v in value:
            without_limits(v)


def back_emf(spec: dict, desc: dict) -> np.ndarray:
    """By dof, the spec's motor back-EMF coefficient: the effort scale of the joint's kind over its
    no-load speed (0 where the spec has no motor for the kind)."""
    speeds = spec.get("excitation", {}).get("no_load_speed", {})
    action = spec["action"]
    kinds = [j["type"] for j in desc["joints"] if j["type"] in ("revolute", "prismatic")]
    return np.array([action[f"{k}_effort"] / speeds[k] if k in speeds else 0.0 for k in kinds])


@pytest.mark.parametrize("motor", [False, True], ids=["ideal-source", "motor-line"])
def test_aaria_v0_dataset_episodes_match_radau(tmp_path: Path, motor: bool) -> None:
    """Episodes of the default dataset spec (robots of mixed structure stepped four at a time on
    the exponential integrator's lanes, IMUs on every link) under sine efforts, continuous inputs,
    applied by an ideal source or through the spec's motors (the joint receives the effort less
    the back-EMF, `(E/ω₀)·qd`): every joint channel matches Radau integrating the robot under the
    same efforts, and `tau` is what the joint receives."""
    spec = aaria.load_spec("aaria-v0")
    assert "no_load_speed" in spec["excitation"], "the default spec drives its joints through motors"
    if not motor:
        del spec["excitation"]["no_load_speed"]
    without_limits(spec["robot"])
    spec["simulation"]["duration"] = 1.0
    sine = {"kind": "sine", "peak": 3.0, "frequency": 5.0, "phase": 0.5}
    spec["excitation"]["copies"] = [{"name": "sine", "joints": sine}]
    ds = aaria.datasets.load(aaria.datasets.generate(spec, 5, tmp_path / "ds", seed=4, progress=False))
    robots = [json.loads(line) for line in (tmp_path / "ds" / "robots.jsonl").read_text().splitlines()]
    rate = 1.0 / (spec["simulation"]["dt"] * spec["simulation"]["substeps"])
    assert any(ch.startswith("sine.imu") for ch in ds.channels), "the spec's IMUs are recorded"
    dofs = set()
    for e, desc in enumerate(robots):
        desc = desc.get("robot", desc)
        robot = aaria.Robot.from_json(desc)
        n, record = robot.dof, np.asarray(ds.data[e], dtype=np.float64)
        b = back_emf(spec, desc)
        assert (b > 0).all() == motor
        dofs.add(n)
        times = np.arange(record.shape[0]) / rate
        effort = lambda t, n=n: np.full(n, sine["peak"] * np.sin(sine["frequency"] * t + sine["phase"]))  # noqa: E731
        ref = motor_radau(robot, effort, b, times)
        for name in ("q", "qd", "qdd"):
            got = record[:, [ds.channels.index(f"sine.{name}{k}") for k in range(n)]]
            worst = channel_errors(got[1:], ref[name][1:])
            assert worst.max() < TOLERANCE, f"episode {e} ({n} dof) {name}: {worst.max():.1e} of the range (joint {worst.argmax()})"
        tau_got = record[:, [ds.channels.index(f"sine.tau{k}") for k in range(n)]]
        tau_ref = np.array([effort(t) for t in times]) - b * ref["qd"]
        assert channel_errors(tau_got[1:], tau_ref[1:]).max() < TOLERANCE, f"episode {e}: the recorded efforts"
    assert len(dofs) > 1, "robots of different structure share the lanes"


def motor_radau(robot: aaria.Robot, effort: Callable[[float], np.ndarray], b: np.ndarray, times: np.ndarray) -> dict[str, np.ndarray]:
    """Radau from rest with the joint receiving `effort(t) − b·qd` (b = 0: an ideal source)."""
    n = robot.dof

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        return np.concatenate([y[n:], robot.forward_dynamics(y[:n], y[n:], effort(t) - b * y[n:])])

    sol = integrate.solve_ivp(rhs, (times[0], times[-1]), np.zeros(2 * n), method="Radau", rtol=1e-10, atol=1e-12, t_eval=times, max_step=0.01)
    assert sol.success, sol.message
    q, qd = sol.y[:n].T, sol.y[n:].T
    qdd = np.array([rhs(t, np.concatenate([a, v]))[n:] for t, a, v in zip(times, q, qd)])
    return {"q": q, "qd": qd, "qdd": qdd}
