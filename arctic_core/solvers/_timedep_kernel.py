"""Search kernels of the time-dependent solver: time-dependent Dijkstra and the label-setting cost search.

Plain Python functions that numba compiles on first use (:func:`load_kernels`); importing this module
never imports numba. The helpers the kernels call are compiled first and rebound here, so the kernels
compile against them. ``timedep.py`` holds the public API, input checks and the FIFO repair.
"""

from __future__ import annotations

import math
import threading
from typing import Any, NamedTuple

import numpy as np

from arctic_core import _jit
from arctic_core._types import BoolArray, FloatArray, IntArray
from arctic_core.solvers._heap import head_bound, heap_pop, heap_push, search_arrays

#: Spacing of the field's samples: row d of a by-day array holds the value at t = 24 d hours.
HOURS_PER_DAY = 24.0

# slots of the cost search's integer / float scalar state (arrays, so a kernel call can be resumed)
I_POOL, I_HEAP, I_CAPPED, I_BEST, I_INIT, I_POPS, I_DOMINATED, I_BESTGOAL = range(8)
F_UPPER, F_DEPART, F_INV_CMIN = range(3)
# rows of the dominance-rate table (see _timedep_labels.dominance_rates)
R_DROP, R_RISE, Q_DROP, Q_RISE, LOG_GAMMA = range(5)
N_RATES = 5


class Field(NamedTuple):
    """The by-day fields the kernels read, with the FIFO repair tables."""

    H: FloatArray  # (n_days, m) hours
    C: FloatArray  # (n_days, m) costs
    SA: FloatArray  # (n_days, n_fix) suffix-min arrival 24 e + H[e] over samples e >= k, repaired arcs only
    SI: IntArray  # (n_days, n_fix) the smallest such e
    fix_col: IntArray  # (m,) column of an arc in SA/SI, -1 if its hours are FIFO
    n_fixed: int


def _interp_hours(field: FloatArray, a: int, t_h: float) -> float:
    """Value of arc ``a`` at time ``t_h``: linear between day samples, constant outside them (inf-safe)."""
    n = field.shape[0]
    x = t_h / HOURS_PER_DAY
    if x <= 0.0:
        return float(field[0, a])
    if x >= n - 1:
        return float(field[n - 1, a])
    d = int(x)
    f = x - d
    if f == 0.0:
        return float(field[d, a])
    return float((1.0 - f) * field[d, a] + f * field[d + 1, a])


def _enter(H: FloatArray, SA: FloatArray, SI: IntArray, fix_col: IntArray, a: int, t: float) -> tuple[float, float]:
    """(entry time, arrival time) of arc ``a`` reached at time ``t``, waiting if that arrives earlier (FIFO repair)."""
    arr = t + _interp_hours(H, a, t)
    j = fix_col[a]
    if j >= 0:
        x = t / HOURS_PER_DAY
        if x < H.shape[0] - 1:  # after the last sample the arrival only grows: never wait
            k = 0 if x < 0.0 else int(x) + 1  # first sample strictly after t
            best = SA[k, j]
            if best < arr:
                return HOURS_PER_DAY * SI[k, j], best
    return t, arr


def _day_index(t: float, n: int) -> int:
    if t <= 0.0:
        return 0
    return min(int(t / HOURS_PER_DAY), n - 1)


def _dominates(c1: float, t1: float, c2: float, t2: float, upper: float, rates: FloatArray, inv_cmin: float) -> bool:
    """True when label 1 can match every completion of label 2 (same arc state) that costs less than ``upper``.

    Label 1 follows label 2's best continuation, which has cheapest-day costs summing to less than
    rem = upper - c2 and so fewer than K = rem * inv_cmin arcs. With FIFO, label 1's entry times stay on
    one side of label 2's, so the continuation costs label 1 at most ``saving`` more, the smaller of
    r * rem (each arc's cost moves by at most r times its cheapest) and q * |t1 - t2| * gamma^(K-1) * rem
    (each arc's cost moves by at most q times its cheapest per hour of entry-time difference, and that
    difference grows by at most gamma per arc). Label 1 wins when c1 + saving <= c2.
    """
    if c1 > c2:
        return False
    if t1 == t2:
        return True
    n = rates.shape[1]
    if t1 < t2:
        k = _day_index(t1, n)
        r = rates[R_DROP, k]
        q = rates[Q_DROP, k]
        dt = t2 - t1
    else:
        k = _day_index(t2, n)
        r = rates[R_RISE, k]
        q = rates[Q_RISE, k]
        dt = t1 - t2
    if r == 0.0:
        return True
    rem = upper - c2
    if rem <= 0.0:
        return True
    saving = r * rem
    growth = rates[LOG_GAMMA, k] * max(rem * inv_cmin - 1.0, 0.0)
    if q < np.inf and growth < 700.0:
        saving = min(saving, q * dt * rem * math.exp(growth))
    return c1 + saving <= c2


class Labels(NamedTuple):
    """The cost search's state, kept between resumable kernel calls: label pool, lists per arc state, heap, scalars."""

    lc: FloatArray  # (cap,) cost of a label
    lt: FloatArray  # (cap,) its time (arrival at the end of its arc)
    lpred: IntArray  # (cap,) its parent label, -1 on a start arc
    lstate: IntArray  # (cap,) its arc state
    lnext: IntArray  # (cap,) the next label of the same arc state, -1 last
    lalive: BoolArray  # (cap,) neither dominated nor pruned
    head: IntArray  # (m,) first label of an arc state, -1 none
    cnt: IntArray  # (m,) live labels of an arc state
    hk: FloatArray  # (cap,) heap keys: cost + lower bound to the goal
    hv: IntArray  # (cap,) heap values: labels
    iscal: IntArray  # integer scalars, slots I_*
    fscal: FloatArray  # float scalars, slots F_*


def _offer(
    b: int, c2: float, t2: float, parent: int, hb: float, is_goal: bool, rates: FloatArray, max_labels: int, S: Labels
) -> int:
    """Add label (c2, t2) at arc state b unless it is dominated, the state is full, or it cannot beat the bound."""
    lc, lt, lpred, lstate, lnext, lalive, head, cnt, hk, hv, iscal, fscal = S
    upper = fscal[F_UPPER]
    if c2 + hb >= upper:
        return -1
    prev = -1
    j = head[b]
    while j >= 0:
        nxt = lnext[j]
        unlink = False
        if not lalive[j]:
            unlink = True
        elif lc[j] + hb > upper:  # can no longer beat the best route: free its slot
            lalive[j] = False
            cnt[b] -= 1
            unlink = True
        elif _dominates(lc[j], lt[j], c2, t2, upper, rates, fscal[F_INV_CMIN]):
            iscal[I_DOMINATED] += 1
            return -1
        elif _dominates(c2, t2, lc[j], lt[j], upper, rates, fscal[F_INV_CMIN]):
            lalive[j] = False
            cnt[b] -= 1
            iscal[I_DOMINATED] += 1
            unlink = True
        if unlink:
            if prev < 0:
                head[b] = nxt
            else:
                lnext[prev] = nxt
        else:
            prev = j
        j = nxt
    if cnt[b] >= max_labels:
        iscal[I_CAPPED] += 1
        return -1
    k = iscal[I_POOL]
    iscal[I_POOL] = k + 1
    lc[k] = c2
    lt[k] = t2
    lpred[k] = parent
    lstate[k] = b
    lalive[k] = True
    lnext[k] = head[b]
    head[b] = k
    cnt[b] += 1
    iscal[I_HEAP] = heap_push(hk, hv, iscal[I_HEAP], c2 + hb, k)
    if is_goal and c2 < upper:
        fscal[F_UPPER] = c2
        iscal[I_BESTGOAL] = k
    return k


def _earliest_impl(
    turn_ptr: IntArray,
    turn_b: IntArray,
    arc_v: IntArray,
    H: FloatArray,
    SA: FloatArray,
    SI: IntArray,
    fix_col: IntArray,
    src: IntArray,
    start: int,
    goal: int,
    depart: float,
) -> tuple[int, FloatArray, IntArray, int]:
    """Time-dependent Dijkstra over arc states: (goal arc or -1, arrival per arc, predecessor arc, pushes)."""
    cap = turn_b.shape[0] + src.shape[0] + 1  # each arc is improved at most once per incoming turn
    arr, pred, closed, hk, hv = search_arrays(arc_v.shape[0], cap)
    size = 0
    pushes = 0
    for i in range(src.shape[0]):
        a = src[i]
        if arc_v[a] == start:
            continue
        ta = _enter(H, SA, SI, fix_col, a, depart)[1]
        if ta < arr[a]:
            arr[a] = ta
            size = heap_push(hk, hv, size, ta, a)
            pushes += 1
    while True:
        a, size = heap_pop(hk, hv, size, closed, False, True)
        if a < 0:
            break
        if arc_v[a] == goal:
            return a, arr, pred, pushes
        ta = arr[a]
        for t in range(turn_ptr[a], turn_ptr[a + 1]):
            b = turn_b[t]
            if closed[b] or arc_v[b] == start:
                continue
            tb = _enter(H, SA, SI, fix_col, b, ta)[1]
            if tb < arr[b]:
                arr[b] = tb
                pred[b] = a
                size = heap_push(hk, hv, size, tb, b)
                pushes += 1
    return -1, arr, pred, pushes


def _labels_impl(
    turn_ptr: IntArray,
    turn_b: IntArray,
    turn_w: FloatArray,
    arc_v: IntArray,
    H: FloatArray,
    C: FloatArray,
    SA: FloatArray,
    SI: IntArray,
    fix_col: IntArray,
    h: FloatArray,
    rates: FloatArray,
    src: IntArray,
    start: int,
    goal: int,
    max_labels: int,
    max_pops: int,
    max_deg: int,
    S: Labels,
) -> int:
    """Resumable label-setting search: 0 = finished (best goal label in iscal), 1 = pop budget used, 2 = pool full."""
    cap = S.lc.shape[0]
    iscal, fscal = S.iscal, S.fscal
    if iscal[I_INIT] == 0:
        iscal[I_INIT] = 1
        for i in range(src.shape[0]):
            a = src[i]
            ha = head_bound(a, arc_v, h, start)
            if not np.isfinite(ha):
                continue
            e, ta = _enter(H, SA, SI, fix_col, a, fscal[F_DEPART])
            if not np.isfinite(ta):
                continue
            _offer(a, _interp_hours(C, a, e), ta, -1, ha, arc_v[a] == goal, rates, max_labels, S)
    pops = 0
    while iscal[I_HEAP] > 0:
        if pops >= max_pops:
            return 1
        if cap - iscal[I_POOL] < max_deg:
            return 2
        j, size = heap_pop(S.hk, S.hv, iscal[I_HEAP], S.lalive, True, False)  # the first live label
        iscal[I_HEAP] = size
        if j < 0:
            break
        pops += 1
        iscal[I_POPS] += 1
        a = S.lstate[j]
        v = arc_v[a]
        if v == goal:  # keys are cost + a consistent lower bound: the first goal label out is the cheapest
            iscal[I_BEST] = j
            return 0
        cj = S.lc[j]
        if cj + h[v] >= fscal[F_UPPER]:
            continue
        tj = S.lt[j]
        for t in range(turn_ptr[a], turn_ptr[a + 1]):
            b = turn_b[t]
            hb = head_bound(b, arc_v, h, start)
            if not np.isfinite(hb):
                continue
            e, tb = _enter(H, SA, SI, fix_col, b, tj)
            if not np.isfinite(tb):
                continue
            _offer(b, cj + _interp_hours(C, b, e) + turn_w[t], tb, j, hb, arc_v[b] == goal, rates, max_labels, S)
    iscal[I_BEST] = -1  # nothing cheaper than the known route
    return 0


# ---------------------------------------------------------------------------- lazy numba compilation
class _Kernels(NamedTuple):
    earliest: Any
    labels: Any
    compiled: bool


#: Helpers the kernels call: compiled first and rebound in this module, so the kernels compile against them.
_HELPERS = (
    "_interp_hours", "_enter", "search_arrays", "head_bound", "heap_push", "heap_pop", "_day_index", "_dominates",
    "_offer",
)
_KERNELS: _Kernels | None = None
_LOCK = threading.Lock()


def _kernels() -> _Kernels:
    """The search kernels: compiled by numba on first use (importing this module never imports numba)."""
    global _KERNELS  # noqa: PLW0603 - built once per process, never mutated after
    with _LOCK:
        if _KERNELS is None:
            g = globals()
            kernels = _jit.compile_kernels(g, [g[name] for name in _HELPERS], _earliest_impl, _labels_impl)
            if kernels is None:  # ARCTIC_ROUTE_NO_NUMBA or no numba: the same code runs in (slow) pure Python
                _KERNELS = _Kernels(_earliest_impl, _labels_impl, compiled=False)
            else:
                _KERNELS = _Kernels(*kernels, compiled=True)
        return _KERNELS


# ---------------------------------------------------------------------------- public entry points
def load_kernels() -> bool:
    """Compile (or load from numba's cache) the kernels once per process; True when numba compiled them."""
    return _kernels().compiled


def dijkstra_time(
    turn_ptr: IntArray,
    turn_b: IntArray,
    arc_v: IntArray,
    F: Field,
    src: IntArray,
    start: int,
    goal: int,
    depart: float,
) -> tuple[int, FloatArray, IntArray, int]:
    """Time-dependent Dijkstra over arc states: (goal arc or -1, arrival per arc, predecessor arc, pushes)."""
    return _kernels().earliest(turn_ptr, turn_b, arc_v, F.H, F.SA, F.SI, F.fix_col, src, start, goal, depart)


def label_search(*args: Any) -> int:
    """One resumable chunk of the label-setting search; the arguments (state in a :class:`Labels`) and status codes
    of ``_labels_impl``."""
    return int(_kernels().labels(*args))


def interp_hours(field: FloatArray, a: int, t_h: float) -> float:
    """Value of arc ``a`` at time ``t_h``: linear between day samples, constant outside them."""
    return float(_interp_hours(field, a, t_h))


def enter(F: Field, a: int, t: float) -> tuple[float, float]:
    """(entry time, arrival time) of arc ``a`` reached at time ``t``, waiting when that arrives earlier."""
    e, arr = _enter(F.H, F.SA, F.SI, F.fix_col, a, t)
    return float(e), float(arr)
