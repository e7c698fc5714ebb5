"""Rendering: frames drawn by the Rust core with no display, deterministic, with the
tool's red where its projection says; RecordVideo writes a readable file; human mode without a
display is a clear error."""

from __future__ import annotations

import gc
import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import aaria

TOOL_RED = np.array([220, 30, 30])


def project(camera: dict[str, list[float] | float], point: np.ndarray, width: int, height: int) -> tuple[float, float]:
    """Pinhole projection written here from the camera's definition (independent of the renderer)."""
    eye, target, up = (np.asarray(camera[k], float) for k in ("eye", "target", "up"))
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    focal = 0.5 * height / np.tan(0.5 * np.radians(float(camera["fov_deg"])))  # type: ignore[arg-type]
    rel = point - eye
    depth = rel @ forward
    return 0.5 * width + focal * (rel @ right) / depth, 0.5 * height + focal * (rel @ down) / depth


@pytest.mark.parametrize("env_id", ["Aaria-v0", "AariaReach-v0"])
def test_same_seed_same_image_and_different_robots_differ(env_id: str) -> None:
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=5)
    first = env.render()
    assert first.shape == (480, 480, 3) and first.dtype == np.uint8
    env.reset(seed=5)
    np.testing.assert_array_equal(env.render(), first)
    env.reset(seed=6)
    assert not np.array_equal(env.render(), first)
    assert env.metadata["render_fps"] == 100 and "rgb_array" in env.metadata["render_modes"]
    assert aaria.AariaEnv.metadata["render_modes"] == ["rgb_array", "human"]


@pytest.mark.parametrize("seed", range(8))
def test_tool_red_is_where_the_tool_projects(seed: int) -> None:
    width, height = 320, 240
    env = aaria.AariaEnv("aaria-v0", render_mode="rgb_array", render_width=width, render_height=height)
    env.reset(seed=seed)
    for _ in range(20):
        env.step(np.zeros(env.action_space.shape, np.float32))
    frame = env.render()
    assert frame is not None and frame.shape == (height, width, 3)
    camera = json.loads(env.native.default_camera(0))
    robot = aaria.Robot.from_json(env._info()["robot"])
    q = env.native.observations()[0][slice(*env.layout["q"])][: robot.dof].astype(np.float64)
    x, y = project(camera, robot.tool_pose(q)[:3, 3], width, height)
    assert 0 <= x < width and 0 <= y < height, "the default camera frames the tool"
    patch = frame[int(y) - 1 : int(y) + 2, int(x) - 1 : int(x) + 2].reshape(-1, 3).astype(int)
    redness = patch[:, 0] - np.maximum(patch[:, 1], patch[:, 2])
    assert redness.max() > 80, (patch, seed)


def test_frames_options_and_a_fixed_camera() -> None:
    camera = {"eye": [1.5, -1.5, 1.0], "target": [0.0, 0.0, 0.2], "up": [0.0, 0.0, 1.0], "fov_deg": 50.0}
    env = aaria.AariaEnv("aaria-v0", render_mode="rgb_array", camera=camera, render_frames=True, render_imus=True)
    env.reset(seed=2)
    with_extras = env.render()
    plain = aaria.AariaEnv("aaria-v0", render_mode="rgb_array", camera=camera)
    plain.reset(seed=2)
    assert not np.array_equal(with_extras, plain.render())
    imu_orange = np.all(np.abs(with_extras.astype(int) - [245, 160, 20]) < 40, axis=-1)
    assert imu_orange.any() and not np.all(np.abs(plain.render().astype(int) - [245, 160, 20]) < 40, axis=-1).any()


def test_bad_render_arguments() -> None:
    for kwargs in ({"render_mode": "ascii"}, {"render_mode": "rgb_array", "render_width": 0}, {"render_mode": "rgb_array", "camera": [1, 2]}):
        with pytest.raises(aaria.ArgumentError):
            aaria.AariaEnv(**kwargs)  # type: ignore[arg-type]
    env = aaria.AariaEnv(render_mode="rgb_array", camera={"eye": [0, 0, 1], "target": [0, 0, 1], "up": [0, 0, 1], "fov_deg": 40})
    env.reset(seed=0)
    with pytest.raises(aaria.ArgumentError, match="eye must differ"):
        env.render()


def test_human_mode_without_a_display_says_to_use_rgb_array(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.delenv("SDL_VIDEODRIVER", raising=False)
    with pytest.raises(aaria.NoDisplayError, match="rgb_array"):
        gym.make("AariaReach-v0", render_mode="human")


# moviepy and imageio-ffmpeg drive ffmpeg through pipes they leave for the garbage collector.
@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
@pytest.mark.filterwarnings("ignore::ResourceWarning")
def test_record_video_writes_a_readable_file(tmp_path: Path) -> None:
    pytest.importorskip("moviepy")
    import imageio.v3 as iio

    env = gym.wrappers.RecordVideo(
        gym.make("AariaReach-v0", render_mode="rgb_array", render_width=160, render_height=160),
        str(tmp_path / "videos"),
        episode_trigger=lambda e: e == 0,
        disable_logger=True,
    )
    env.reset(seed=0)
    for _ in range(30):
        env.step(env.action_space.sample())
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1
    frames = iio.imread(videos[0], plugin="pyav") if _has_pyav() else iio.imread(videos[0])
    assert frames.shape[0] >= 30 and frames.shape[1:] == (160, 160, 3)
    del frames
    gc.collect()


def _has_pyav() -> bool:
    try:
        import av  # noqa: F401
    except ImportError:
        return False
    return True


def test_vector_env_renders_every_sub_env() -> None:
    venv = gym.make_vec("AariaReach-v0", num_envs=3, render_mode="rgb_array")
    venv.reset(seed=0)
    frames = venv.render()
    assert len(frames) == 3 and all(f.shape == (480, 480, 3) for f in frames)
    single = gym.make("AariaReach-v0", render_mode="rgb_array")
    single.reset(seed=2)
    np.testing.assert_array_equal(frames[2], single.render())


def test_tool_camera_observation() -> None:
    from aaria.wrappers import ToolCamera

    env = ToolCamera(gym.make("AariaReach-v0"), width=48, height=32)
    obs, _ = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    assert obs["camera"].shape == (32, 48, 3) and obs["camera"].dtype == np.uint8
    first = obs["camera"].copy()
    for _ in range(30):
        obs, *_ = env.step(np.full(6, 0.8, np.float32))
    assert not np.array_equal(obs["camera"], first), "the view moves with the tool"
    again, _ = env.reset(seed=3)
    np.testing.assert_array_equal(again["camera"], first)
    assert env.observation_space.contains(env.step(env.action_space.sample())[0])
    with pytest.raises(aaria.ArgumentError):
        ToolCamera(gym.make("AariaReach-v0"), width=0)


def test_the_tool_camera_sees_the_tool_at_every_reset() -> None:
    """Whichever way the tool points at reset (down past the floor, up at the sky), the wrist
    camera's picture holds the robot: a good share of its pixels are not the background."""
    from aaria.wrappers import ToolCamera

    env = ToolCamera(gym.make("AariaReach-v0"), width=64, height=64)
    for seed in range(12):
        picture = env.reset(seed=seed)[0]["camera"].reshape(-1, 3)
        colours, counts = np.unique(picture, axis=0, return_counts=True)
        drawn = 1.0 - counts.max() / len(picture)  # the most common colour is the background
        assert drawn > 0.05 and len(colours) > 8, f"seed {seed}: {drawn:.1%} of the picture drawn"
