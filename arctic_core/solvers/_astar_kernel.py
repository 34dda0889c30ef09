"""Compiled A* over the arc-expanded graph (numba), stopping at the first goal arc it settles."""

from __future__ import annotations

import logging
import os
from typing import Any

import numpy as np

from arctic_core._types import FloatArray, IntArray

log = logging.getLogger(__name__)


_KERNEL: Any = None
_TRIED = False


def available() -> bool:
    """True when numba compiled the kernel (set ARCTIC_ROUTE_NO_NUMBA=1 to force the SciPy path)."""
    return _kernel() is not None


def loaded() -> bool:
    """True when this process has already compiled (or loaded) the kernel: it is then the faster path at any size."""
    return _KERNEL is not None


def warm_up() -> bool:
    """Compile (or load from numba's on-disk cache) and run the kernel once on a tiny graph.

    Long-running processes (the dashboard) call this in the background at start, so every
    later exact solve takes the compiled path. Returns whether the kernel is available.
    """
    if _kernel() is None:
        return False
    one = np.zeros(1, dtype=np.int64)
    astar(np.array([0, 0], dtype=np.int64), one[:0], np.zeros(0), np.ones(1), one, np.zeros(1), one, 0, 0, 1.0)
    return True


def _kernel() -> Any:
    global _KERNEL, _TRIED  # noqa: PLW0603 - one compiled function per process, never mutated after
    if _TRIED:
        return _KERNEL
    _TRIED = True
    if os.environ.get("ARCTIC_ROUTE_NO_NUMBA"):
        return None
    try:
        import numba
    except ImportError:  # pragma: no cover - numba is a dependency; keep the SciPy path working without it
        log.info("numba not installed: the exact solver uses SciPy's Dijkstra")
        return None
    _KERNEL = numba.njit(cache=True, nogil=True)(_astar_impl)
    return _KERNEL


def astar(
    turn_ptr: IntArray,
    turn_b: IntArray,
    turn_w: FloatArray,
    arc_cost: FloatArray,
    arc_v: IntArray,
    h: FloatArray,
    src_arcs: IntArray,
    start: int,
    goal: int,
    upper: float,
) -> tuple[int, float, IntArray]:
    """A* from the start's out-arcs to the first settled arc into the goal.

    Moves (a -> b) cost arc_cost[b] + turn_w; the heuristic of arc state b is h[arc_v[b]]
    (consistent: h is the exact cell-level distance to the goal with arc costs only, and
    turn weights are >= 0), so the first goal arc settled is optimal. States whose f
    exceeds ``upper`` (the cost of a known route) are never queued.

    Returns
    -------
    (goal arc, its cost, predecessor array); goal arc -1 when no route is cheaper than ``upper``.
    """
    k = _kernel()
    if k is None:
        msg = "the compiled A* kernel is not available"
        raise RuntimeError(msg)
    return k(turn_ptr, turn_b, turn_w, arc_cost, arc_v, h, src_arcs, start, goal, upper)  # type: ignore[no-any-return]


def _astar_impl(turn_ptr, turn_b, turn_w, arc_cost, arc_v, h, src_arcs, start, goal, upper):  # type: ignore[no-untyped-def]
    m = arc_cost.shape[0]
    g = np.full(m, np.inf)
    pred = np.full(m, -1, dtype=np.int64)
    closed = np.zeros(m, dtype=np.bool_)
    cap = 1024
    hk = np.empty(cap, dtype=np.float64)  # binary min-heap of (f, state), lazy deletion
    hv = np.empty(cap, dtype=np.int64)
    size = 0
    for a in src_arcs:
        v = arc_v[a]
        if v == start or not np.isfinite(h[v]):
            continue
        ga = arc_cost[a]
        if ga < g[a]:
            g[a] = ga
            f = ga + h[v]
            if f <= upper:
                if size == cap:
                    cap *= 2
                    hk = np.concatenate((hk, np.empty(cap - size)))
                    hv = np.concatenate((hv, np.empty(cap - size, dtype=np.int64)))
                i = size
                size += 1
                while i > 0:
                    p = (i - 1) >> 1
                    if hk[p] <= f:
                        break
                    hk[i] = hk[p]
                    hv[i] = hv[p]
                    i = p
                hk[i] = f
                hv[i] = a
    while size > 0:
        a = hv[0]
        # pop the root
        size -= 1
        lastk = hk[size]
        lastv = hv[size]
        i = 0
        while True:
            c = 2 * i + 1
            if c >= size:
                break
            if c + 1 < size and hk[c + 1] < hk[c]:
                c += 1
            if hk[c] >= lastk:
                break
            hk[i] = hk[c]
            hv[i] = hv[c]
            i = c
        if size > 0:
            hk[i] = lastk
            hv[i] = lastv
        if closed[a]:
            continue
        closed[a] = True
        if arc_v[a] == goal:
            return a, g[a], pred
        ga = g[a]
        for t in range(turn_ptr[a], turn_ptr[a + 1]):
            b = turn_b[t]
            if closed[b]:
                continue
            v = arc_v[b]
            if v == start:
                continue
            hvv = h[v]
            if not np.isfinite(hvv):
                continue
            nb = ga + arc_cost[b] + turn_w[t]
            if nb < g[b]:
                g[b] = nb
                pred[b] = a
                f = nb + hvv
                if f <= upper:
                    if size == cap:
                        cap *= 2
                        hk = np.concatenate((hk, np.empty(cap - size)))
                        hv = np.concatenate((hv, np.empty(cap - size, dtype=np.int64)))
                    i = size
                    size += 1
                    while i > 0:
                        p = (i - 1) >> 1
                        if hk[p] <= f:
                            break
                        hk[i] = hk[p]
                        hv[i] = hv[p]
                        i = p
                    hk[i] = f
                    hv[i] = b
    return -1, np.inf, pred
