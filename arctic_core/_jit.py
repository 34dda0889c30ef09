"""Optional numba compilation of the package's array kernels, one compiled function per kernel and process."""

from __future__ import annotations

import functools
import logging
import os
from collections.abc import Callable, Iterable
from typing import Any

log = logging.getLogger(__name__)


def disabled() -> bool:
    """True when ``ARCTIC_ROUTE_NO_NUMBA`` is set: every kernel runs its pure numpy / Python fallback."""
    return bool(os.environ.get("ARCTIC_ROUTE_NO_NUMBA"))


@functools.cache
def compiled(func: Callable[..., Any]) -> Callable[..., Any] | None:
    """``func`` compiled with numba (cached on disk where numba finds a writable place), or None without numba."""
    if disabled():
        return None
    try:
        import numba
    except ImportError:  # pragma: no cover - numba is a dependency; callers keep a pure fallback
        log.info("numba not installed: %s runs without compilation", func.__name__)
        return None
    try:
        return numba.njit(cache=True, nogil=True)(func)
    except (OSError, RuntimeError) as exc:  # pragma: no cover - no cache locator for the file: compile per process
        log.info("numba cannot cache %s (%s); compiling without a cache", func.__name__, exc)
        return numba.njit(cache=False, nogil=True)(func)


def compile_kernels(
    namespace: dict[str, Any], helpers: Iterable[Callable[..., Any]], *kernels: Callable[..., Any]
) -> tuple[Callable[..., Any], ...] | None:
    """``kernels`` compiled with numba, or None without numba (or with ``ARCTIC_ROUTE_NO_NUMBA`` set).

    numba resolves a kernel's global names when it compiles it, and compiled code calls only compiled
    functions: the ``helpers`` the kernels call are first rebound to their compiled versions in ``namespace``
    (the kernels' module globals, where they stand under their own names), so the kernels compile against them.
    """
    if disabled():
        return None
    helpers = tuple(getattr(f, "py_func", f) for f in helpers)  # one rebound already: its Python function
    done = [compiled(f) for f in (*helpers, *kernels)]
    if any(f is None for f in done):  # pragma: no cover - numba is a dependency
        return None
    namespace.update({f.__name__: jitted for f, jitted in zip(helpers, done, strict=False)})
    return tuple(done[len(helpers) :])
