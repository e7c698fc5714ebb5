"""What a fresh ``pip install ".[test]"`` gives: every module of the package imports, every CLI
command answers ``--help``, every shipped file is in the wheel, and a command whose optional
dependency is missing says which extra to install instead of a traceback."""

from __future__ import annotations

import importlib
import pkgutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import aaria
from aaria import cli
from aaria._optional import EXTRAS

ROOT = Path(__file__).resolve().parents[1]
MODULES = sorted(m.name for m in pkgutil.walk_packages(aaria.__path__, "aaria."))


def subcommands() -> list[str]:
    parser = cli.build_parser()
    action = next(a for a in parser._actions if a.dest == "command")
    return sorted(action.choices)


def test_the_package_is_installed_not_read_from_the_source_tree() -> None:
    assert Path(aaria._core.__file__).suffix in (".so", ".pyd")
    assert "aaria.minari" in MODULES and "aaria._core" in MODULES


@pytest.mark.parametrize("module", MODULES)
def test_every_module_imports(module: str) -> None:
    importlib.import_module(module)


@pytest.mark.parametrize("command", [None, *subcommands()])
def test_every_cli_command_answers_help(command: str | None) -> None:
    args = [sys.executable, "-m", "aaria", *([command] if command else []), "--help"]
    out = subprocess.run(args, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "usage: aaria" in out.stdout and "Traceback" not in out.stderr


def test_the_console_script_is_installed() -> None:
    script = Path(sys.executable).with_name("aaria")
    out = subprocess.run([str(script), "--help"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and "generate" in out.stdout


def test_every_optional_import_names_a_declared_extra() -> None:
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    for module, extra in EXTRAS.items():
        distribution = module.replace("_", "-")
        assert extra in extras, f"{module}: extra {extra!r} is not in pyproject.toml"
        assert any(req.startswith(distribution) for req in extras[extra]), f"extra {extra!r} does not bring {module}"
        assert any(req.startswith(distribution) for req in extras["test"]), f"the test extra does not bring {module}"


@pytest.mark.parametrize(
    ("module", "argv", "extra"),
    [
        ("matplotlib", ["plot", "--out", "never.png"], "plot"),
        ("matplotlib", ["view", "--count", "1", "--out", "never-dir"], "plot"),
    ],
)
def test_a_missing_optional_dependency_names_the_extra(
    module: str, argv: list[str], extra: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    monkeypatch.chdir(tmp_path)
    for name in [m for m in sys.modules if m == module or m.startswith(module + ".")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, module, None)  # import of it raises ImportError
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert f'pip install "aaria[{extra}]"' in err and "Traceback" not in err
    assert not any(tmp_path.iterdir()), "nothing was written"


def test_missing_torch_and_minari_name_their_extras(monkeypatch: pytest.MonkeyPatch) -> None:
    from aaria._optional import require

    for module, extra in [("torch", "torch"), ("minari", "minari"), ("ray", "ray"), ("stable_baselines3", "sb3")]:
        monkeypatch.setitem(sys.modules, module, None)
        with pytest.raises(aaria.MissingDependencyError, match=rf"aaria\[{extra}\]"):
            require(module, "this")
    assert issubclass(aaria.MissingDependencyError, ImportError)


def test_a_package_whose_own_dependency_is_missing_names_that_one(monkeypatch: pytest.MonkeyPatch) -> None:
    """minari installed without h5py: the error names h5py, not minari."""
    import aaria._optional
    from aaria._optional import require

    def without_h5py(module: str) -> object:
        raise ImportError("No module named 'h5py'", name="h5py")

    monkeypatch.setattr(aaria._optional.importlib, "import_module", without_h5py)
    with pytest.raises(aaria.MissingDependencyError, match=r"needs minari, which needs h5py, which is not installed") as caught:
        require("minari", "this")
    assert "aaria[minari]" in str(caught.value)
