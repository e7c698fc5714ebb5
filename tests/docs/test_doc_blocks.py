"""Every Python block of README.md and docs/*.md runs as written, on its own: in a fresh
namespace and a fresh directory, with its own imports. Training is cut short by the one
substitution below; other tests check what particular blocks print."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
#: Training budgets a test cannot wait for, and what runs instead.
SHORTER = {
    ".learn(300_000)": ".learn(2_048)",
    ".learn(1_000_000)": ".learn(4_096)",
    "aaria.leaderboards.sysid.score(policy)": "aaria.leaderboards.sysid.score(policy, episodes=16)",
    'PPO("MlpPolicy", env).learn(100_000)': 'PPO("MlpPolicy", env, n_steps=32, batch_size=256).learn(2_048)',  # SB3's n_steps=2048 is one 131k-step rollout of 64 envs
}


def python_blocks() -> list[tuple[str, str]]:
    found = []
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for match in re.finditer(r"```python\n(.*?)```", text, flags=re.S):
            line = text[: match.start()].count("\n") + 1
            found.append((f"{page.relative_to(ROOT)}:{line}", match.group(1)))
    return found


BLOCKS = python_blocks()


def test_the_pages_have_blocks_and_every_substitution_applies() -> None:
    assert len(BLOCKS) >= 25, len(BLOCKS)
    for long in SHORTER:
        assert any(long in code for _, code in BLOCKS), f"no block holds {long!r}"


@pytest.mark.parametrize(("where", "code"), BLOCKS, ids=[w for w, _ in BLOCKS])
def test_the_block_runs_on_its_own(where: str, code: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    if "stable_baselines3" in code or "aaria.learn" in code:
        pytest.importorskip("torch")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))  # not the user's ~/.minari
    for long, short in SHORTER.items():
        code = code.replace(long, short)
    exec(compile(code, where, "exec"), {"__name__": "__doc_block__"})  # noqa: S102
