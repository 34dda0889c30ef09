"""Binary min-heap of (key, value) pairs, search arrays and move bound shared by the compiled search kernels.

Plain Python functions on numpy arrays: the kernel modules compile them with numba before their kernels
(:func:`arctic_core._jit.compile_kernels`), and their pure-Python fallbacks call them as they are. numba's
on-disk cache of a kernel is keyed on the kernel's own file: after editing this one, clear the kernel modules'
``__pycache__/*.nbi`` / ``*.nbc`` files (or touch them) so the kernels are compiled again.
"""

from __future__ import annotations

import numpy as np

from arctic_core._types import BoolArray, FloatArray, IntArray


def search_arrays(m: int, cap: int) -> tuple[FloatArray, IntArray, BoolArray, FloatArray, IntArray]:
    """Per-state best value (inf), predecessor (-1) and settled flag (False) of m states, and an empty heap of cap."""
    return (
        np.full(m, np.inf),
        np.full(m, -1, dtype=np.int64),
        np.zeros(m, dtype=np.bool_),
        np.empty(cap, dtype=np.float64),
        np.empty(cap, dtype=np.int64),
    )


def head_bound(b: int, arc_v: IntArray, h: FloatArray, start: int) -> float:
    """Lower bound ``h`` of arc state b's head cell; inf when that is the start (a route never re-enters it)."""
    v = arc_v[b]
    return np.inf if v == start else h[v]


def heap_push(hk: FloatArray, hv: IntArray, size: int, key: float, val: int) -> int:
    """Add (key, val) to the heap of ``size`` entries (the arrays have room for one more); returns the new size."""
    i = size
    while i > 0:
        p = (i - 1) >> 1
        if hk[p] <= key:
            break
        hk[i] = hk[p]
        hv[i] = hv[p]
        i = p
    hk[i] = key
    hv[i] = val
    return size + 1


def heap_grow(hk: FloatArray, hv: IntArray, need: int) -> tuple[FloatArray, IntArray]:
    """The heap's key and value arrays with their entries, at least doubled and with room for ``need`` entries."""
    extra = max(hk.shape[0], need - hk.shape[0])
    return np.concatenate((hk, np.empty(extra))), np.concatenate((hv, np.empty(extra, dtype=np.int64)))


def heap_pop(
    hk: FloatArray, hv: IntArray, size: int, flag: BoolArray, keep: bool, settle: bool
) -> tuple[int, int]:
    """Remove root entries up to the first one whose ``flag[value] == keep`` (lazy deletion drops the others).

    Returns (that value, the new size), value -1 once the heap is empty; ``settle`` then flips its flag
    (a search's closed states).
    """
    while size > 0:
        val = hv[0]
        size -= 1
        lastk, lastv = hk[size], hv[size]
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
        if flag[val] == keep:
            if settle:
                flag[val] = not keep
            return val, size
    return -1, size
