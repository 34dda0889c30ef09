"""Exception hierarchy of arctic_core: every failure a user can cause or meet."""

from __future__ import annotations

from collections.abc import Collection, Mapping
from typing import TypeVar

_K = TypeVar("_K")
_V = TypeVar("_V")


class ArcticCoreError(Exception):
    """Base class of every error raised by arctic_core."""


class InvalidInputError(ArcticCoreError, ValueError):
    """An input (file, GeoJSON, coordinate, weight, option) is malformed or out of range."""


class DataError(InvalidInputError):
    """A sea-ice data file cannot be used (missing variable, wrong units, all-NaN...)."""


class NoRouteError(ArcticCoreError, RuntimeError):
    """No route exists between the requested start and goal."""


class InfeasibleModelError(ArcticCoreError, RuntimeError):
    """An optimisation model has no feasible solution, or a solver found none."""


class SolverUnavailableError(ArcticCoreError, ImportError):
    """A solver back end cannot run here (package missing, token or licence absent)."""


class LicenceLimitError(SolverUnavailableError):
    """The model is larger than the installed solver licence allows."""


def require_choice(key: object, options: Collection[object], what: str, valid: str) -> None:
    """Raise :class:`InvalidInputError` "unknown <what> 'key'; valid <valid>: a, b, ..." unless ``key`` is an option."""
    if key not in options:
        msg = f"unknown {what} {key!r}; valid {valid}: {', '.join(map(str, options))}"
        raise InvalidInputError(msg)


def lookup(table: Mapping[_K, _V], key: _K, what: str, valid: str) -> _V:
    """``table[key]``, or the :func:`require_choice` error naming the valid keys."""
    require_choice(key, table, what, valid)
    return table[key]
