"""docs/identify.md's code block runs as written and identifies its robot."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "identify.md"


def test_the_python_block_runs_and_identifies_the_robot(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    (code,) = re.findall(r"```python\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.S)
    namespace: dict[str, object] = {}
    exec(compile(code, str(DOC), "exec"), namespace)  # noqa: S102
    truth, robot = namespace["truth"], namespace["robot"]
    assert robot["payload"]["mass"] == pytest.approx(truth["payload"]["mass"], abs=1e-3)
    np.testing.assert_allclose([j["link"]["density"] for j in robot["joints"]], [j["link"]["density"] for j in truth["joints"]], rtol=1e-3)
