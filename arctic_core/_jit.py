"""Optional numba compilation of the package's array kernels, one compiled function per kernel and process."""

from __future__ import annotations

import functools
import logging
import os
from collections.abc import Callable
from typing import Any

log = logging.getLogger(__name__)


def disabled() -> bool:
    """True when ``ARCTIC_ROUTE_NO_NUMBA`` is set: every kernel runs its pure numpy / Python fallback."""
    return bool(os.environ.get("ARCTIC_ROUTE_NO_NUMBA"))


@functools.cache
def compiled(func: Callable[..., Any]) -> Callable[..., Any] | None:
    """``func`` compiled with numba (cached on disk where the package folder is writable), or None without numba."""
    if disabled():
        return None
    try:
        import numba
    except ImportError:  # pragma: no cover - numba is a dependency; callers keep a pure fallback
        log.info("numba not installed: %s runs without compilation", func.__name__)
        return None
    try:
        return numba.njit(cache=True, nogil=True)(func)
    except OSError:  # pragma: no cover - a read-only package folder: compile without the disk cache
        return numba.njit(cache=False, nogil=True)(func)
