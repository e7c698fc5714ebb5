"""The exceptions Aaria raises. Every one is an :class:`AariaError`; bad input is also a
:class:`ValueError`, so ``except ValueError`` keeps working."""

from __future__ import annotations


class AariaError(Exception):
    """Root of every error the package raises."""


class SpecError(AariaError, ValueError):
    """A robot description or spec is malformed or physically impossible.

    ``path`` names the offending field, for example ``joints[2].inertia``.
    """

    path: str = ""


class ShapeError(AariaError, ValueError):
    """An array argument has the wrong shape or cannot be read as float64."""


class NonFiniteError(AariaError, ValueError):
    """An array argument holds NaN or infinity."""


class ArgumentError(AariaError, ValueError):
    """A scalar argument is out of range or unknown."""


class SingularError(AariaError, ArithmeticError):
    """The dynamics are singular at this state (a joint moves no mass)."""


class SimulationDiverged(AariaError, RuntimeError):
    """The simulated state stopped being finite; the run is ended instead of emitting NaN."""


class InternalError(AariaError, RuntimeError):
    """A bug in Aaria: its native code failed where it never should (a Rust panic, caught at the
    boundary instead of crossing into Python). The message says what failed; please report it.
    The object it happened in may be inconsistent afterwards: make a new one."""


__all__ = [
    "AariaError",
    "ArgumentError",
    "DatasetError",
    "InternalError",
    "MissingDependencyError",
    "NoDisplayError",
    "NonFiniteError",
    "ShapeError",
    "SimulationDiverged",
    "SingularError",
    "SpecError",
]


class DatasetError(AariaError, OSError):
    """A dataset directory cannot be written or read (not there, incomplete, not writable)."""


class MissingDependencyError(AariaError, ImportError):
    """A feature needs an optional package that is not installed; the message names the extra
    to install (``pip install "aaria[plot]"``)."""


class NoDisplayError(AariaError, RuntimeError):
    """A window was asked for where none can open (no display, or pygame missing)."""
