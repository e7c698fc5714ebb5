"""The README's Python examples run as written (docs as tests)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[2] / "README.md"


def test_readme_python_blocks_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)  # the dataset example writes data/swing
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))  # not the user's ~/.minari
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)
    assert len(blocks) >= 2
    # Training runs as written but short: one PPO rollout instead of 300k steps.
    code = "\n".join(blocks).replace(".learn(300_000)", ".learn(2_048)")
    assert ".learn(2_048)" in code
    namespace: dict[str, object] = {}
    exec(compile(code, str(README), "exec"), namespace)  # noqa: S102
    assert "gyro" in namespace and "qdd" in namespace and "returns" in namespace
    assert (tmp_path / "data" / "swing" / "data.npy").is_file() and "loader" in namespace
    printed = re.findall(r"held-out torque error: (median \S+, worst \S+)", capsys.readouterr().out)
    assert len(printed) == 2, "the exact and the realistic identification blocks"
    for figure in printed:
        assert f"`{figure}`" in README.read_text(encoding="utf-8"), f"the README states what its identification block prints: {figure}"
