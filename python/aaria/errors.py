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


class UnknownNameError(ArgumentError, KeyError):
    """A name (a dataset's label or channel) that does not exist; the message lists the ones
    that do, nearest first. Also a :class:`KeyError`, as a missing dict key is."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


def unknown_name(kind: str, name: str, known: list[str]) -> UnknownNameError:
    """The error for `name` not among `known` (`kind`: "label", "channel", ...), with a
    did-you-mean from :func:`difflib.get_close_matches`."""
    import difflib

    if not isinstance(name, str):
        return UnknownNameError(f"{kind}: expected a {kind} name (str), got {type(name).__name__}; the {kind}s are: {', '.join(known[:40])}")
    near = difflib.get_close_matches(name, known, n=3, cutoff=0.6)
    hint = f" (did you mean {' or '.join(repr(n) for n in near)}?)" if near else ""
    listed = ", ".join(known[:40]) + (", ..." if len(known) > 40 else "")
    return UnknownNameError(f"no {kind} {name!r}{hint}; the {kind}s are: {listed}")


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
    "UnknownNameError",
]


class DatasetError(AariaError, OSError):
    """A dataset directory cannot be written or read (not there, incomplete, not writable)."""


class MissingDependencyError(AariaError, ImportError):
    """A feature needs an optional package that is not installed; the message names the extra
    to install (``pip install "aaria[plot]"``)."""


class NoDisplayError(AariaError, RuntimeError):
    """A window was asked for where none can open (no display, or pygame missing)."""
