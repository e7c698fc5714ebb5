"""The README's main job, `aaria demo`, runs the environment and reports; bad specs exit with a
clear message and code 2."""

from __future__ import annotations

import pytest

from aaria.cli import main


def test_demo_runs_an_episode_of_the_default_environment(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--envs", "4", "--seed", "3"]) == 0
    out = capsys.readouterr().out
    assert "4 robots from aaria-v0, seeds 3..6" in out
    assert "observation: q 0:6" in out and "imu" in out
    assert "mean return" in out and "env steps/s" in out


def test_demo_of_a_missing_spec_fails_cleanly(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "no-such-spec"]) == 2
    assert "no shipped spec of that name" in capsys.readouterr().err
