"""docs/identify.md's code blocks run as written and identify their robots."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "identify.md"


def blocks() -> list[str]:
    found = re.findall(r"```python\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.S)
    assert len(found) == 2, "the calibration block and the output-error block"
    return found


def test_the_python_block_runs_and_identifies_the_robot(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    code = blocks()[0]
    namespace: dict[str, object] = {}
    exec(compile(code, str(DOC), "exec"), namespace)  # noqa: S102
    truth, robot = namespace["truth"], namespace["robot"]
    assert robot["payload"]["mass"] == pytest.approx(truth["payload"]["mass"], abs=1e-3)
    np.testing.assert_allclose([j["link"]["density"] for j in robot["joints"]], [j["link"]["density"] for j in truth["joints"]], rtol=1e-3)


def test_the_output_error_block_recovers_the_densities_and_the_payload(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {}
    exec(compile(blocks()[1], str(DOC), "exec"), namespace)  # noqa: S102
    truth, fit = namespace["truth"], namespace["fit"]
    assert fit.description["payload"]["mass"] == pytest.approx(truth["payload"]["mass"], abs=1e-3)
    np.testing.assert_allclose([j["link"]["density"] for j in fit.description["joints"]], [j["link"]["density"] for j in truth["joints"]], rtol=1e-3)
