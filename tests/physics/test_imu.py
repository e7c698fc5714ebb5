"""Simulated IMUs from Python: ideal readings at link mounts, and the noisy sensor."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest

import aaria

G = 9.81


def two_link() -> aaria.Robot:
    link = {"density": 2700, "width": 0.04, "height": 0.03, "radius": 0.02}
    return aaria.Robot.from_json(
        {
            "joints": [
                {"type": "revolute", "alpha": 0.0, "d": 0.1, "link": link},
                {"type": "revolute", "alpha": np.pi / 2, "a": 0.4, "link": link},
            ],
            "tool": {"a": 0.3},
        }
    )


def sensor_world_rotation(robot: aaria.Robot, q: np.ndarray, mounts: dict[str, Any]) -> np.ndarray:
    poses = robot.forward_kinematics(q)
    return np.stack([poses[b, :3, :3] @ r for b, r in zip(mounts["body"], mounts["rotation"])])


def test_thesis_mounts_are_four_per_link_on_the_link() -> None:
    robot = two_link()
    mounts = robot.imu_mounts(misalignment_sigma=0.01, seed=3)
    assert mounts["position"].shape == (8, 3) and mounts["rotation"].shape == (8, 3, 3)
    np.testing.assert_array_equal(mounts["body"], [0, 0, 0, 0, 1, 1, 1, 1])
    np.testing.assert_allclose(mounts["position"][:4, 0], [0.04, 0.16, 0.24, 0.36])  # 10/40/60/90 % of 0.4 m
    np.testing.assert_allclose(mounts["position"][4:, 0], [0.03, 0.12, 0.18, 0.27])
    faces = np.abs(mounts["position"][:4, 1:])
    assert np.allclose(faces.max(axis=1), [0.015, 0.02, 0.015, 0.02]), "different edges of the section"
    for r in mounts["rotation"]:
        np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    again = robot.imu_mounts(misalignment_sigma=0.01, seed=3)
    np.testing.assert_array_equal(again["rotation"], mounts["rotation"])
    fixed = robot.imu_mounts(placement="distances", values=[0.05, 0.2])
    np.testing.assert_allclose(fixed["position"][:, 0], [0.05, 0.2, 0.05, 0.2])


def test_a_sensor_outside_its_link_names_the_field() -> None:
    with pytest.raises(aaria.SpecError) as info:
        two_link().imu_mounts(placement="distances", values=[0.1, 0.35])
    assert "joints[1]" in info.value.path and "distances[1]" in info.value.path


def test_resting_sensor_reads_one_g_up() -> None:
    robot = two_link()
    q = np.array([0.3, -0.7])
    mounts = robot.imu_mounts(misalignment_sigma=0.02, seed=1)
    rate, force = robot.ideal_imu(q, np.zeros(2), np.zeros(2), mounts)
    np.testing.assert_allclose(rate, 0.0, atol=1e-15)
    world_r_sensor = sensor_world_rotation(robot, q, mounts)
    expected = np.einsum("mji,j->mi", world_r_sensor, [0.0, 0.0, G])
    np.testing.assert_allclose(force, expected, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(force, axis=1), G)


def test_spinning_link_shows_the_centripetal_term() -> None:
    robot = two_link()
    mounts = robot.imu_mounts()
    first = mounts["body"] == 0
    mounts = {k: v[first] for k, v in mounts.items()}
    w = 3.0
    q, qd = np.array([0.4, 0.0]), np.array([w, 0.0])
    rate, force = robot.ideal_imu(q, qd, np.zeros(2), mounts)
    world = sensor_world_rotation(robot, q, mounts)
    pose = robot.forward_kinematics(q)[0]
    for k in range(len(mounts["body"])):
        r_world = pose[:3, :3] @ mounts["position"][k]
        r_radial = r_world - np.dot(r_world, [0, 0, 1]) * np.array([0, 0, 1.0])
        expected_world = -(w**2) * r_radial + [0, 0, G]
        np.testing.assert_allclose(world[k] @ force[k], expected_world, atol=1e-12)
        np.testing.assert_allclose(world[k] @ rate[k], [0, 0, w], atol=1e-12)


def test_ideal_readings_agree_with_finite_differences() -> None:
    robot = two_link()
    mounts = robot.imu_mounts(misalignment_sigma=0.05, seed=9)
    q0, qd0, qdd0 = np.array([0.2, -0.5]), np.array([1.1, -0.8]), np.array([2.0, 1.5])
    h = 1e-4
    ts = np.array([-h, 0.0, h])
    qs = q0 + np.outer(ts, qd0) + 0.5 * np.outer(ts**2, qdd0)
    poses = robot.forward_kinematics(qs)  # (3, n, 4, 4)
    points = np.stack([poses[:, b, :3, :3] @ p + poses[:, b, :3, 3] for b, p in zip(mounts["body"], mounts["position"])])
    accel_fd = (points[:, 2] - 2 * points[:, 1] + points[:, 0]) / h**2
    rate, force = robot.ideal_imu(q0, qd0, qdd0, mounts)
    world = sensor_world_rotation(robot, q0, mounts)
    np.testing.assert_allclose(np.einsum("mij,mj->mi", world, force) - [0, 0, G], accel_fd, atol=2e-5)
    # Angular rate from the finite-differenced sensor orientation: dR/dt = [ω]R.
    rots = np.stack([poses[:, b, :3, :3] @ r for b, r in zip(mounts["body"], mounts["rotation"])])
    dr = (rots[:, 2] - rots[:, 0]) / (2 * h)
    omega_skew = dr @ np.transpose(rots[:, 1], (0, 2, 1))
    omega = np.stack([omega_skew[:, 2, 1], omega_skew[:, 0, 2], omega_skew[:, 1, 0]], axis=1)
    np.testing.assert_allclose(np.einsum("mij,mj->mi", world, rate), omega, atol=1e-6)


def test_batch_of_states() -> None:
    robot = two_link()
    mounts = robot.imu_mounts()
    q = np.random.default_rng(0).uniform(-1, 1, (5, 2))
    rate, force = robot.ideal_imu(q, q, q, mounts)
    assert rate.shape == (5, 8, 3) and force.shape == (5, 8, 3)
    one = robot.ideal_imu(q[3], q[3], q[3], mounts)
    np.testing.assert_array_equal(rate[3], one[0])
    np.testing.assert_array_equal(force[3], one[1])


def ideal_inputs(n: int = 400) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(n)[:, None] * 0.01
    rate = 0.5 * np.sin(t * [1.0, 2.0, 3.0])
    force = np.array([0.0, 0.0, G]) + 0.3 * np.cos(t * [3.0, 1.0, 2.0])
    return rate, force


def test_ideal_preset_is_the_ideal_signal() -> None:
    rate, force = ideal_inputs()
    gyro, accel = aaria.Imu("ideal", rate_hz=100.0).measure(rate, force)
    np.testing.assert_array_equal(gyro, rate)
    np.testing.assert_array_equal(accel, force)


def test_decimation_averages_physics_samples() -> None:
    rate, force = ideal_inputs(400)
    gyro, accel = aaria.Imu("ideal", rate_hz=100.0, decimation=4).measure(rate, force)
    assert gyro.shape == (100, 3)
    np.testing.assert_allclose(gyro, rate.reshape(100, 4, 3).mean(axis=1), rtol=1e-15, atol=1e-15)


def test_same_seed_same_bits_and_components_are_separable() -> None:
    rate, force = ideal_inputs()
    a = aaria.Imu("adis16485", seed=5).measure(rate, force)
    b = aaria.Imu("adis16485", seed=5).measure(rate, force)
    c = aaria.Imu("adis16485", seed=6).measure(rate, force)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    assert not np.array_equal(a[0], c[0])
    # The white noise is additive: with rounding and clamping off, full = (no white) + white, to
    # rounding error, so dropping it changes nothing else.
    linear = {"quantisation": False, "saturation": False}
    full = aaria.Imu("adis16485", seed=5, components=linear).measure(rate, force)
    no_white = aaria.Imu("adis16485", seed=5, components={**linear, "white_noise": False}).measure(rate, force)
    only_white = aaria.Imu("adis16485", seed=5, components={k: k == "white_noise" for k in COMPONENTS}).measure(rate, force)
    white = only_white[0] - rate
    assert np.std(white) > 1e-4
    np.testing.assert_allclose(full[0], no_white[0] + white, rtol=0, atol=1e-15)
    imu = aaria.Imu("adis16485", seed=5)
    first = imu.measure(rate, force)
    imu.reset()
    np.testing.assert_array_equal(imu.measure(rate, force)[0], first[0])


COMPONENTS = [
    "white_noise",
    "bias_instability",
    "rate_random_walk",
    "turn_on_bias",
    "bias_drift",
    "scale_factor",
    "cross_axis",
    "g_sensitivity",
    "quantisation",
    "saturation",
]


def test_presets_are_data_a_user_can_change() -> None:
    assert set(aaria.Imu.presets()) >= {"adis16485", "bmi088", "ideal"}
    spec = json.loads(aaria.Imu.preset_json("adis16485"))
    spec["gyro"]["noise_density"] = 0.0
    imu = aaria.Imu(spec=spec)
    assert json.loads(imu.spec_json())["gyro"]["noise_density"] == 0.0


@pytest.mark.parametrize(
    ("kwargs", "path"),
    [
        ({"preset": "adis99999"}, "preset"),
        ({"spec": {"gyro": {"noise_density": -1.0}}}, "spec.gyro.noise_density"),
        ({"spec": {"gyro": {"noise_densty": 1.0}}}, "spec.gyro"),
        ({"rate_hz": 0.0}, "rate_hz"),
        ({"components": {"white": False}}, "components"),
    ],
)
def test_bad_imu_arguments_name_the_field(kwargs: dict[str, Any], path: str) -> None:
    with pytest.raises(aaria.SpecError) as info:
        aaria.Imu(**kwargs)
    assert info.value.path.startswith(path), info.value.path


def test_bad_measure_arrays() -> None:
    imu = aaria.Imu()
    with pytest.raises(aaria.ShapeError):
        imu.measure(np.zeros((4, 2)), np.zeros((4, 2)))
    with pytest.raises(aaria.ShapeError):
        imu.measure(np.zeros((4, 3)), np.zeros((5, 3)))
    with pytest.raises(aaria.NonFiniteError):
        imu.measure(np.full((4, 3), np.nan), np.zeros((4, 3)))
