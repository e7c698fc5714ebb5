"""docs/envs.md states the spaces and scales the shipped specs really give (no drift)."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import pytest

import aaria

DOC = (Path(__file__).resolve().parents[2] / "docs" / "envs.md").read_text(encoding="utf-8")


def section(env_id: str) -> str:
    start = DOC.index(f"## {env_id}")
    end = DOC.find("\n## ", start + 3)
    return DOC[start : end if end > 0 else None]


@pytest.mark.parametrize(
    ("env_id", "spec"),
    [
        ("Aaria-v0", "aaria-v0"),
        ("Aaria-v1", "aaria-v1"),
        ("AariaExcite-v0", "aaria-excite-v0"),
        ("AariaActive-v0", "aaria-active-v0"),
        ("AariaReach-v0", "aaria-reach-v0"),
    ],
)
def test_documented_spaces_and_scales_match_the_specs(env_id: str, spec: str) -> None:
    text = section(env_id)
    env = gym.make(env_id).unwrapped
    assert f"({env.observation_space.shape[0]},)" in text, "observation size"
    assert f"({env.action_space.shape[0]},)" in text, "action size"
    action = aaria.load_spec(spec)["action"]
    if "motion_bandwidth" in action:
        assert f"{action['motion_bandwidth']:g} rad/s" in text, "motion bandwidth"
    else:
        assert f"{action['revolute_effort']:g}" in text and f"{action['prismatic_effort']:g}" in text
    assert f"{gym.spec(env_id).max_episode_steps} control steps" in DOC


def test_reach_observation_table_matches_the_layout() -> None:
    layout = gym.make("AariaReach-v0").unwrapped.layout
    text = section("AariaReach-v0")
    for name, (start, end) in layout.items():
        assert f"| {start}–{end - 1} | `{name}` |" in text, name


def test_observation_parts_table_lists_every_part() -> None:
    start = DOC.index("## Choosing observation parts")
    text = DOC[start : DOC.index("\n## ", start + 3)]
    for name in ["q", "qd", "qdd", "effort", "mask", "tool", "target", "imu", "imu_mask"]:
        assert f"| `{name}` |" in text, name
