"""Teleoperation: inputs integrate into joint targets within range, a recorded session
replays to identical observations, the input mappings, and the command without a display."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import aaria
from aaria import teleop
from aaria.cli import main


def test_a_recorded_session_replays_to_identical_observations(tmp_path: Path) -> None:
    session = teleop.Teleop("aaria-reach-v0", seed=4, rate=2.0)
    rng = np.random.default_rng(0)
    observations = [session.observation]
    for _ in range(120):
        obs, _, _ = session.step(rng.uniform(-1.5, 1.5, 6))
        observations.append(obs)
    assert np.abs(session.target).max() <= 1.0
    path = session.save(tmp_path / "run.jsonl")
    run = teleop.replay(path, episode_out=tmp_path / "episode")
    np.testing.assert_array_equal(run["observations"], np.array(observations))
    stored = aaria.datasets.load(tmp_path / "episode")
    assert stored.data.shape == (1, 120, run["observations"].shape[1] + 6 + 1)
    np.testing.assert_array_equal(stored.data[0, :, : run["observations"].shape[1]], run["observations"][1:])
    np.testing.assert_array_equal(stored.data[0, :, stored.channel("action0")], run["actions"][:, 0])
    assert aaria.Robot.from_json(stored.robots()[0]).dof == session.dof


def test_targets_integrate_the_input_rate_and_stay_in_range() -> None:
    session = teleop.Teleop("aaria-reach-v0", seed=1, rate=1.0)
    up = np.array([1.0, 0, 0, 0, 0, 0])
    for _ in range(50):
        session.step(up)
    np.testing.assert_allclose(session.target[0], 50 * session.dt, rtol=1e-5)
    for _ in range(150):
        session.step(up)
    assert session.target[0] == 1.0
    with pytest.raises(aaria.ArgumentError):
        session.step([np.nan] * 6)


def test_keyboard_and_gamepad_mappings() -> None:
    pressed = {"q": True, "s": True}
    np.testing.assert_array_equal(teleop.keyboard_rates(lambda k: pressed.get(k, False), 6), [1, -1, 0, 0, 0, 0])
    rates = teleop.gamepad_rates([0.1, -1.0, 0.575], [True, False, False, True], 6)
    np.testing.assert_allclose(rates, [0.0, -1.0, 0.5, 1.0, -1.0, 0.0])


def test_replay_command_and_teleop_without_a_display(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    session = teleop.Teleop(seed=2)
    for _ in range(10):
        session.step(np.ones(6))
    path = session.save(tmp_path / "r.jsonl")
    assert main(["replay", str(path)]) == 0
    assert "10 steps replayed" in capsys.readouterr().out
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.delenv("SDL_VIDEODRIVER", raising=False)
    assert main(["teleop"]) == 2
    assert "rgb_array" in capsys.readouterr().err


HEADER = '{"format": 1, "spec": "aaria-reach-v0", "seed": 0, "rate": 1.0}'
MALFORMED = {
    "not JSON": ("{not json\n", "line 1: not JSON"),
    "a list": ("[1, 2]\n", "not an aaria teleop recording"),
    "no fields": ('{"format": 1}\n', "lacks spec, seed, rate"),
    "not UTF-8": ("\udcff\udcfe\n", "cannot read"),
    "text rates": (HEADER + '\n"abc"\n', "line 2: rates"),
    "too few rates": (HEADER + "\n[1, 2]\n", "line 2: rates"),
    "bad JSON later": (HEADER + "\n[0, 0, 0, 0, 0, 0]\n[0,\n", "line 3: not JSON"),
    "negative seed": (HEADER.replace('"seed": 0', '"seed": -1') + "\n", "seed"),
    "text rate": (HEADER.replace('"rate": 1.0', '"rate": "x"') + "\n", "rate"),
}


@pytest.mark.parametrize("text, message", MALFORMED.values(), ids=MALFORMED.keys())
def test_a_malformed_recording_is_refused_naming_the_file_and_line(tmp_path: Path, text: str, message: str, capsys: pytest.CaptureFixture[str]) -> None:
    """`aaria replay` of a file that is not a recording says what is wrong where, without a
    traceback; the Python call raises an AariaError."""
    path = tmp_path / "r.jsonl"
    path.write_bytes(text.encode("utf-8", "surrogateescape"))
    with pytest.raises(aaria.AariaError, match=message):
        teleop.replay(path)
    assert main(["replay", str(path)]) != 0
    err = capsys.readouterr().err
    assert message.split(":")[-1].strip() in err and "Traceback" not in err, err


def test_human_mode_and_interactive_teleop_on_a_dummy_display(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """With SDL's dummy video driver the window code runs headless: human rendering shows frames,
    and the interactive loop drives an episode to its end and records it (no keys pressed)."""
    pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    env = aaria.AariaEnv("aaria-reach-v0", render_mode="human", render_width=64, render_height=64)
    assert "human" in env.metadata["render_modes"]
    env.metadata["render_fps"] = 10_000  # no waiting in the test
    env.reset(seed=0)
    assert env.render() is None
    env.step(np.zeros(6, np.float32))
    env.close()
    path = teleop.run_interactive("aaria-reach-v0", seed=1, record=tmp_path / "rec.jsonl", rate=10_000.0)
    run = teleop.replay(path)
    assert len(run["actions"]) == 200 and np.all(run["actions"] == 0)
