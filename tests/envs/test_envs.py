"""AariaReach-v0 against the Gymnasium contract (shared/reference/gymnasium-contract.md)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

import aaria
from aaria.envs import AariaEnv, AariaVectorEnv
from aaria.specs import spec_text

ENV_ID = "AariaReach-v0"
OBS = 30 + 6 * 4 * 6 + 6 * 4  # joints, tool, target; 4 IMUs per link slot; their mask


ALL_IDS = ["Aaria-v0", "Aaria-v1", "AariaExcite-v0", "AariaActive-v0", ENV_ID]
EPISODE_STEPS = gym.spec(ENV_ID).max_episode_steps or 0


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_registered_with_both_entry_points(env_id: str) -> None:
    spec = gym.spec(env_id)
    cls = {
        "Aaria-v0": "AariaSysidEnv",
        "Aaria-v1": "AariaSysidV1Env",
        "AariaExcite-v0": "AariaExciteEnv",
        "AariaActive-v0": "AariaActiveEnv",
        ENV_ID: "AariaReachEnv",
    }[env_id]
    assert spec.entry_point == f"aaria.envs:{cls}" and issubclass(getattr(aaria, cls), AariaEnv)
    assert spec.vector_entry_point == "aaria.envs:AariaVectorEnv"
    sim = aaria.load_spec(spec.kwargs["spec"])["simulation"]
    assert spec.max_episode_steps == round(sim["duration"] / (sim["dt"] * sim["substeps"]))


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_gymnasium_check_env_passes_with_warnings_as_errors(env_id: str) -> None:
    env = gym.make(env_id)
    check_env(env.unwrapped)
    env.close()
    env.close()


def test_make_vec_uses_the_native_vector_env() -> None:
    venv = gym.make_vec(ENV_ID, num_envs=3)
    assert isinstance(venv.unwrapped, AariaVectorEnv)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, info = venv.reset(seed=0)
    assert obs.shape == (3, OBS) and obs.dtype == np.float32 and isinstance(info, dict)


def test_sub_env_i_seeded_s_equals_single_env_seeded_s_plus_i() -> None:
    venv = AariaVectorEnv(num_envs=4)
    obs, _ = venv.reset(seed=10)
    single = AariaEnv()
    for i in range(4):
        np.testing.assert_array_equal(obs[i], single.reset(seed=10 + i)[0])


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_native_next_step_equals_sync_step_for_step(env_id: str) -> None:
    n, steps = 2, (gym.spec(env_id).max_episode_steps or 0) + 20  # past the time limit: one autoreset
    native = gym.make_vec(env_id, num_envs=n)
    sync = gym.make_vec(env_id, num_envs=n, vectorization_mode="sync")
    dim = native.single_action_space.shape[0]
    rng = np.random.default_rng(0)
    a_obs, _ = native.reset(seed=5)
    b_obs, _ = sync.reset(seed=5)
    np.testing.assert_array_equal(a_obs, b_obs)
    resets = 0
    for _ in range(steps):
        actions = rng.uniform(-1, 1, (n, dim)).astype(np.float32)
        a = native.step(actions)
        b = sync.step(actions)
        for x, y in zip(a[:4], b[:4]):
            np.testing.assert_allclose(x, y, rtol=1e-6, atol=1e-6)
        resets += int(a[3].sum())
    assert resets == n, "every env must have hit its time limit once"


def test_same_step_reports_final_obs_and_resets_at_once() -> None:
    venv = AariaVectorEnv(num_envs=2, autoreset_mode=AutoresetMode.SAME_STEP)
    venv.reset(seed=1)
    zeros = np.zeros((2, 6), np.float32)
    for _ in range(EPISODE_STEPS - 1):
        *_, trunc, info = venv.step(zeros)
        assert (
            not trunc.any() and "final_obs" not in info and set(info) == {"diverged", "_diverged", "reward_dist", "_reward_dist", "reward_ctrl", "_reward_ctrl"}
        )
    obs, _, _, trunc, info = venv.step(zeros)
    assert trunc.all() and info["_final_obs"].all()
    assert info["final_obs"][0].shape == (OBS,)
    assert not np.array_equal(info["final_obs"][0], obs[0]), "obs is already the reset obs"


def test_disabled_refuses_to_step_a_done_env_until_reset_mask() -> None:
    venv = AariaVectorEnv(num_envs=2, autoreset_mode="Disabled")
    venv.reset(seed=1)
    zeros = np.zeros((2, 6), np.float32)
    for _ in range(EPISODE_STEPS):
        venv.step(zeros)
    with pytest.raises(aaria.ArgumentError):
        venv.step(zeros)
    venv.reset(options={"reset_mask": np.array([True, True])})
    venv.step(zeros)


def test_shapes_are_fixed_across_1000_random_resets() -> None:
    env = AariaEnv()
    dofs = set()
    for seed in range(1000):
        obs, info = env.reset(seed=seed)
        assert obs.shape == (OBS,) and env.observation_space.contains(obs)
        dofs.add(info["dof"])
        mask = obs[slice(*env.layout["mask"])]
        assert mask.sum() == info["dof"]
    assert {2, 3, 4, 5, 6} <= dofs <= {1, 2, 3, 4, 5, 6}  # 1 joint only: p = 4^-5 per draw


@pytest.mark.parametrize(
    ("action", "error"),
    [
        (np.full(6, np.nan, np.float32), aaria.NonFiniteError),
        (np.zeros(5, np.float32), aaria.ShapeError),
    ],
)
def test_bad_actions_raise_typed_errors_and_change_nothing(action: np.ndarray, error: type[Exception]) -> None:
    env = AariaEnv()
    env.reset(seed=0)
    with pytest.raises(error):
        env.step(action)
    again, *_ = env.step(np.zeros(6, np.float32))
    ref = AariaEnv()
    ref.reset(seed=0)
    np.testing.assert_array_equal(again, ref.step(np.zeros(6, np.float32))[0])


@pytest.mark.parametrize(("preset", "rtol"), [("ideal", 1e-6), ("adis16485", 0.1)])
def test_imu_channels_read_gravity_at_rest_and_follow_the_mask(preset: str, rtol: float) -> None:
    spec = aaria.load_spec("aaria-reach-v0")
    spec["imu"]["preset"] = preset
    env = AariaEnv(spec=spec)
    obs, info = env.reset(seed=3)
    imu = obs[slice(*env.layout["imu"])].reshape(6, 4, 6)
    mask = obs[slice(*env.layout["imu_mask"])].reshape(6, 4)
    assert mask[: info["dof"]].all() and not mask[info["dof"] :].any()
    accel = imu[mask.astype(bool)][:, 3:]
    # At rest (motion-controlled joints held) every accelerometer reads 1 g: exactly when ideal,
    # within turn-on bias, scale and misalignment errors of a few tens of mg for the ADIS16485.
    np.testing.assert_allclose(np.linalg.norm(accel, axis=1), 9.81, rtol=rtol)
    assert not imu[~mask.astype(bool)].any()


def test_aaria_v0_scores_parameter_estimates() -> None:
    env = gym.make("Aaria-v0").unwrapped
    _, labels = env.reset(seed=4)
    assert env.action_space.shape == (19,)
    lo, hi, truth = labels["prior_low"], labels["prior_high"], labels["parameters"]
    exact = np.zeros(19, np.float32)
    exact[6:] = 2 * (truth - lo) / (hi - lo) - 1
    _, reward_exact, *_ = env.step(exact)
    wrong = exact.copy()
    wrong[6:] = np.where(exact[6:] > 0, -1.0, 1.0)
    _, reward_wrong, *_, info = env.step(wrong)
    assert reward_exact == pytest.approx(0.0, abs=1e-6)
    assert reward_wrong < -0.1 and info["estimate_error"] == pytest.approx(-reward_wrong)
    mask = labels["parameters_mask"]
    assert mask[0] and mask[1 : 1 + labels["dof"]].all() and not mask[1 + labels["dof"] : 7].any()


def test_labels_record_the_noise_seed_and_every_mount() -> None:
    _, info = AariaEnv().reset(seed=8)
    mounts, noise_seed = info["imu_mounts"], info["noise_seed"]
    # Padded to 6 link slots x 4 sensors so every env's labels have one shape; body -1 = empty.
    assert mounts["position"].shape == (24, 3) and mounts["rotation"].shape == (24, 3, 3)
    assert (mounts["body"] >= 0).sum() == 4 * info["dof"] and isinstance(noise_seed, int)
    _, same = AariaEnv().reset(seed=8)
    np.testing.assert_array_equal(same["imu_mounts"]["rotation"], mounts["rotation"])
    assert same["noise_seed"] == noise_seed
    _, other = AariaEnv().reset(seed=9)
    assert other["noise_seed"] != noise_seed
    # The recorded mounts are valid inputs to the robot's ideal readings (labels are usable).
    robot = aaria.Robot.from_json(info["robot"])
    zeros = np.zeros(robot.dof)
    present = {k: v[mounts["body"] >= 0] for k, v in mounts.items()}
    rate, force = robot.ideal_imu(zeros, zeros, zeros, present)
    assert rate.shape == force.shape == (4 * info["dof"], 3)


def test_batched_spaces_are_gymnasiums_batch_space_without_per_env_copies() -> None:
    venv = AariaVectorEnv(num_envs=5)
    for batched, single in [(venv.observation_space, venv.single_observation_space), (venv.action_space, venv.single_action_space)]:
        reference = batch_space(single, 5)
        assert batched == reference and batched.shape == reference.shape == (5, *single.shape)
        for name in ("low", "high", "bounded_below", "bounded_above"):
            np.testing.assert_array_equal(getattr(batched, name), getattr(reference, name))
            assert np.shares_memory(getattr(batched, name), getattr(single, name)), name
        batched.seed(3)
        sample = batched.sample()
        assert sample.shape == batched.shape and batched.contains(sample) and reference.contains(sample)
        outside = sample.copy()
        outside[-1, 0] = np.nan  # the last sub-env's row is checked too
        assert not batched.contains(outside)


def test_step_one_is_step_of_a_batch_of_one() -> None:
    """The single env's one-array step gives what the batch step gives, as scalars, and is
    refused for a batch of more than one env."""
    one, twin = (aaria._core.Batch(spec_text("aaria-v0"), 1, 5) for _ in range(2))
    rng = np.random.default_rng(0)
    for t in range(30):
        action = rng.uniform(-1, 1, one.action_dim).astype(np.float32)
        got = one.step_one(action, t % 2 == 0)
        want = twin.step(action[None, :], None, 0 if t % 2 == 0 else None)
        np.testing.assert_array_equal(got.obs, want["obs"][0])
        assert got.obs.shape == want["obs"][0].shape and got.obs.dtype == np.float32
        for name in STEP_NAMES - {"obs"}:
            assert type(getattr(got, name)) in (float, bool) and getattr(got, name) == want[name][0], name
        if t % 2 == 0:
            assert "robot" not in got.labels and got.labels.keys() | {"robot"} == want["labels"].keys()
            assert got.labels["dof"] == want["labels"]["dof"]
        else:
            assert got.labels is None and "labels" not in want
    pair = aaria._core.Batch(spec_text("aaria-v0"), 2, 5)
    with pytest.raises(aaria.ArgumentError, match="batch of one env"):
        pair.step_one(np.zeros(pair.action_dim, np.float32))


STEP_NAMES = {"obs", "reward", "terminated", "truncated", "diverged", "reward_task", "reward_ctrl", "estimate_error"}


def test_the_native_step_names_what_it_returns() -> None:
    batch = aaria._core.Batch(spec_text("aaria-v1"), 3, 0)
    actions = np.zeros((3, batch.action_dim), np.float32)
    step = batch.step(actions)
    assert set(step) == STEP_NAMES
    assert step["obs"].shape == batch.observations().shape and step["reward"].shape == (3,)
    assert set(batch.step(actions, labels_of=1)) == STEP_NAMES | {"labels"}
    one = aaria._core.Batch(spec_text("aaria-v1"), 1, 0)
    named = {name for name in dir(one.step_one(actions[:1])) if not name.startswith("_")}
    assert named == STEP_NAMES | {"labels"}, "the single env's step carries the same names"


def test_reset_many_resets_as_one_reset_per_env_does() -> None:
    text = spec_text("aaria-reach-v0")
    one_by_one, at_once = aaria._core.Batch(text, 4, 0), aaria._core.Batch(text, 4, 0)
    for i, seed in ((1, 11), (3, 33)):
        one_by_one.reset(i, seed)
    at_once.reset_many([1, 3], [11, 33])
    np.testing.assert_array_equal(at_once.observations(), one_by_one.observations())
    with pytest.raises(aaria.ArgumentError, match="one per env"):
        at_once.reset_many([0, 1], [5])
    with pytest.raises(aaria.ArgumentError):
        at_once.reset_many([7], [5])
