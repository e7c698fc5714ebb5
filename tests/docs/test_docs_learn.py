"""docs/learn.md's code blocks run as written (the shell block scaled down)."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

pytest.importorskip("torch")

DOC = Path(__file__).resolve().parents[2] / "docs" / "learn.md"


def blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.S)


def test_the_python_block_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    (code,) = blocks("python")
    namespace: dict[str, object] = {}
    exec(compile(code, str(DOC), "exec"), namespace)  # noqa: S102
    assert (tmp_path / "data" / "beam.pt").is_file() and "report" in namespace


def test_the_shell_block_runs_scaled_down(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from aaria.cli import main

    monkeypatch.chdir(tmp_path)
    (code,) = blocks("bash")
    scaled = {
        "--episodes 12000": "--episodes 300",
        "--episodes 0:10000": "--episodes 0:250",
        "--budget 300": "--epochs 1 --quiet",
        "--episodes 10000:": "--episodes 250:",
    }
    for old, new in scaled.items():
        assert old in code, old
        code = code.replace(old, new)
    for line in code.strip().splitlines():
        argv = shlex.split(line)
        assert argv[0] == "aaria"
        assert main(argv[1:]) == 0, line
    assert (tmp_path / "data" / "beam.pt").is_file()
