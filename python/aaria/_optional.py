"""Optional dependencies: imported when a feature needs them, with an error that says which
extra of the package to install when they are missing."""

from __future__ import annotations

import importlib
from types import ModuleType

from aaria.errors import MissingDependencyError

#: The extra of ``pyproject.toml`` that brings each optional top-level module.
EXTRAS = {
    "matplotlib": "plot",
    "imageio": "plot",
    "pygame": "render",
    "moviepy": "render",
    "ray": "ray",
    "torch": "torch",
    "stable_baselines3": "sb3",
    "minari": "minari",
    "scipy": "identify",
}


def require(module: str, purpose: str) -> ModuleType:
    """Imports `module` (dotted names allowed) or raises :class:`MissingDependencyError` naming
    the extra to install, e.g. ``aaria plot needs matplotlib: pip install "aaria[plot]"``."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        top = module.split(".")[0]
        extra = EXTRAS.get(top)
        hint = f'pip install "aaria[{extra}]"' if extra else f"pip install {top}"
        failed = (exc.name or top).split(".")[0]
        if failed != top:  # the package is there, one it imports is not (minari without h5py)
            raise MissingDependencyError(f"{purpose} needs {top}, which needs {failed}, which is not installed: {hint} or pip install {failed}") from exc
        raise MissingDependencyError(f"{purpose} needs {top}, which is not installed: {hint}") from exc
