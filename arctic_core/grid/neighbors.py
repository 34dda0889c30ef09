"""Vectorised H3 neighbour arcs and cell centroids of one-resolution cell sets (lattice arithmetic, h3 fallback)."""

from __future__ import annotations

import dataclasses
import functools
import itertools
import logging

import h3.api.basic_int as h3i
import numpy as np
import numpy.typing as npt

from arctic_core._types import CellArray, FloatArray, IntArray
from arctic_core.errors import InvalidInputError

log = logging.getLogger(__name__)

# H3 index bit layout (public H3 spec): mode in bits 59-62, resolution in 52-55, base cell in
# 45-51, then 15 digits of 3 bits each, digit 1 (coarsest) highest; unused digits are 7.
_RES_SHIFT, _BASE_SHIFT, _MODE_SHIFT = 52, 45, 59
_CELL_MODE = 1
_K_DIGIT = 1  # the K-axis digit: the subsequence that pentagon base cells lack
_PROBE_BASE = 0  # a hexagon base cell whose own frame is used to learn the lattice
_PENTAGON_BASES = frozenset(int(h3i.get_base_cell_number(p)) for p in h3i.get_pentagons(0))
_DENSE_SLACK = 8  # the dense position table may be at most this many times the cell count (plus 4 Mi slots)

# optimal 12-comparator sorting network for 6 keys (verified by the 0-1 principle in the tests)
_SORT6 = ((0, 5), (1, 3), (2, 4), (1, 2), (3, 4), (0, 3), (2, 5), (0, 1), (2, 3), (4, 5), (1, 2), (3, 4))


def _cell_id(base: int, digits: list[int], res: int) -> int:
    """The H3 int id of the cell with this base cell and digit sequence (digits beyond ``res`` set to 7)."""
    h = (_CELL_MODE << _MODE_SHIFT) | (res << _RES_SHIFT) | (base << _BASE_SHIFT)
    for level in range(1, 16):
        d = digits[level - 1] if level <= res else 7
        h |= d << (3 * (15 - level))
    return h


def _descendants(base: int, res: int, depth: int) -> CellArray:
    """The 7**depth cells of a base cell at ``res`` whose digits below level ``depth`` are all 0."""
    ids = np.full(1, _cell_id(base, [0] * res, res), dtype=np.int64)
    for level in range(1, depth + 1):
        ids = (ids[:, None] + (np.arange(7, dtype=np.int64) << (3 * (15 - level)))[None, :]).reshape(-1)
    return ids.view(np.uint64)


def _det2(m: IntArray) -> int:
    """Determinant of an integer 2x2 matrix."""
    return int(m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0])


def _adjugate(m: IntArray) -> IntArray:
    """Adjugate of a 2x2 matrix: ``m @ adj = det * I``."""
    return np.array([[m[1, 1], -m[0, 1]], [-m[1, 0], m[0, 0]]], dtype=np.int64)


def _local_ij(origin: int, cell: int) -> np.ndarray:
    """h3's local IJ of ``cell`` in the frame of ``origin`` (same base cell: the base cell's own lattice)."""
    return np.array(h3i.cell_to_local_ij(origin, cell), dtype=np.int64)


@dataclasses.dataclass(frozen=True)
class _Lattice:
    """The aperture-7 digit lattice at one resolution, learned from h3's local IJ coordinates.

    A cell's position in its base cell's IJ lattice is sum over levels l of ``offset[l, d_l]``;
    ``unit[d]`` is digit d's unit vector (unit[0] = 0, unit[1..6] the six neighbour directions);
    ``down[r]`` maps res-(r-1) lattice vectors to res-r ones (2x2, determinant +-7).
    """

    res: int
    unit: IntArray  # (7, 2)
    down: IntArray  # (res + 1, 2, 2); entries 0 and 1 unused
    offset: IntArray  # (res + 1, 8, 2); offset[l, 7] = 0 (never used for valid cells)


@functools.lru_cache(maxsize=16)
def _lattice(res: int) -> _Lattice | None:
    """Learn (and check) the digit lattice of resolution ``res`` from a few dozen h3 calls; None if it does not fit."""
    o1 = _cell_id(_PROBE_BASE, [0], 1)
    unit = np.zeros((7, 2), dtype=np.int64)
    for d in range(1, 7):
        unit[d] = _local_ij(o1, _cell_id(_PROBE_BASE, [d], 1)) - _local_ij(o1, o1)
    # digits are IJK bit patterns (4i + 2j + k): the vectors must add up like their bits, and I + J + K = 0
    linear = all(np.array_equal(unit[a | b], unit[a] + unit[b]) for a, b in ((1, 2), (1, 4), (2, 4)))
    if not linear or np.any(unit[1] + unit[2] + unit[4]) or len({tuple(u) for u in unit}) != 7:
        return None
    down = np.zeros((res + 1, 2, 2), dtype=np.int64)
    for r in range(2, res + 1):
        o = _cell_id(_PROBE_BASE, [0] * r, r)
        here = _local_ij(o, o)
        img = np.zeros((7, 2), dtype=np.int64)
        for d in range(1, 7):
            dg = [0] * r
            dg[r - 2] = d
            img[d] = _local_ij(o, _cell_id(_PROBE_BASE, dg, r)) - here
        # the I and J digit vectors are a basis of the lattice (determinant +-1): solve for m exactly in integers
        basis = np.stack([unit[4], unit[2]], axis=1)
        m = np.stack([img[4], img[2]], axis=1) @ (_adjugate(basis) * _det2(basis))
        if abs(_det2(basis)) != 1 or not np.array_equal(unit @ m.T, img) or abs(_det2(m)) != 7:
            return None
        down[r] = m
    offset = np.zeros((res + 1, 8, 2), dtype=np.int64)
    for level in range(1, res + 1):
        vec = unit.copy()
        for r in range(level + 1, res + 1):
            vec = vec @ down[r].T
        offset[level, :7] = vec
    lat = _Lattice(res, unit, down, offset)
    # end-to-end check on a few cells with every digit at every level
    rng = np.random.default_rng(res)
    if res >= 1:
        o = _cell_id(_PROBE_BASE, [0] * res, res)
        here = _local_ij(o, o)
        for _ in range(8):
            dg = rng.integers(0, 7, size=res).tolist()
            want = _local_ij(o, _cell_id(_PROBE_BASE, dg, res)) - here
            got = sum((offset[lv + 1, d] for lv, d in enumerate(dg)), start=np.zeros(2, dtype=np.int64))
            if not np.array_equal(want, got):
                return None
    return lat


def _check_cells(cells: npt.ArrayLike) -> tuple[CellArray, int]:
    """The cells as a sorted unique uint64 array of H3 cell ids of one resolution, and that resolution."""
    c = np.ascontiguousarray(cells, dtype=np.uint64).reshape(-1)
    if len(c) == 0:
        return c, -1
    if len(c) > 1 and not np.all(c[1:] > c[:-1]):
        msg = "cells must be sorted and unique (np.unique)"
        raise InvalidInputError(msg)
    x = c.view(np.int64)
    res = (x >> _RES_SHIFT) & 15
    if np.any(res != res[0]) or np.any(((x >> _MODE_SHIFT) & 15) != _CELL_MODE):
        msg = "cells must be H3 cell ids of one resolution"
        raise InvalidInputError(msg)
    return c, int(res[0])


def _positions(x: npt.NDArray[np.int64], lat: _Lattice) -> tuple[IntArray, IntArray]:
    """Lattice positions (i, j) of cells in their base cell's frame, three digits per table lookup."""
    pi = np.zeros(len(x), dtype=np.int64)
    pj = np.zeros(len(x), dtype=np.int64)
    for first in range(1, lat.res + 1, 3):
        levels = range(first, min(first + 3, lat.res + 1))
        k = len(levels)
        # table over all 8**k digit combinations of these levels (digit 7 contributes 0)
        combos = np.array(list(itertools.product(range(8), repeat=k)), dtype=np.intp)
        tab = sum(lat.offset[lv][combos[:, i]] for i, lv in enumerate(levels))
        chunk = (x >> (3 * (15 - levels[-1]))) & ((1 << (3 * k)) - 1)
        pi += tab[:, 0][chunk]
        pj += tab[:, 1][chunk]
    return pi, pj


def _decompose(qi: IntArray, qj: IntArray, lat: _Lattice) -> tuple[npt.NDArray[np.bool_], IntArray]:
    """Whether lattice points lie inside their base cell, and the leading non-zero digit of the cell there.

    Each digit is the coset of the point modulo the coarser lattice (the seven digit vectors are
    one representative per coset); subtracting it and mapping up one resolution repeats this
    down to res 1, where the point must be one of the seven digit vectors.
    """
    qi, qj = qi.copy(), qj.copy()
    lead = np.zeros(len(qi), dtype=np.int64)
    for r in range(lat.res, 1, -1):
        m = lat.down[r]
        adj, det = _adjugate(m), _det2(m)
        code_of = np.full(49, -1, dtype=np.int64)
        cu = (lat.unit @ adj.T) % 7
        code_of[cu[:, 0] * 7 + cu[:, 1]] = np.arange(7)
        d = code_of[((adj[0, 0] * qi + adj[0, 1] * qj) % 7) * 7 + (adj[1, 0] * qi + adj[1, 1] * qj) % 7]
        qi -= lat.unit[d, 0]
        qj -= lat.unit[d, 1]
        qi, qj = (adj[0, 0] * qi + adj[0, 1] * qj) // det, (adj[1, 0] * qi + adj[1, 1] * qj) // det
        lead = np.where(d != 0, d, lead)
    match = (qi[:, None] == lat.unit[None, :, 0]) & (qj[:, None] == lat.unit[None, :, 1])
    inside = match.any(axis=1)
    d1 = np.argmax(match, axis=1)
    lead = np.where(inside & (d1 != 0), d1, lead)
    return inside, lead


def _sort_rows(nb: npt.NDArray[np.int32]) -> None:
    """Sort each column of a (6, n) array in place (a sorting network over the six rows)."""
    for a, b in _SORT6:
        lo = np.minimum(nb[a], nb[b])
        np.maximum(nb[a], nb[b], out=nb[b])
        nb[a] = lo


def _fill_from_grid_disk(c: CellArray, rows: IntArray, nb: npt.NDArray[np.int32]) -> None:
    """Overwrite the neighbour columns ``rows`` of ``nb`` (6, n) with h3's grid_disk (any cell, pentagons too)."""
    n = len(c)
    nb[:, rows] = n
    if len(rows) == 0:
        return
    rings = [h3i.grid_disk(int(h), 1) for h in c[rows]]
    counts = np.fromiter((len(r) for r in rings), dtype=np.int64, count=len(rings))
    ids = np.fromiter(itertools.chain.from_iterable(rings), dtype=np.uint64, count=int(counts.sum()))
    src = np.repeat(np.arange(len(rows)), counts)
    pos = np.minimum(np.searchsorted(c, ids), n - 1)
    keep = (c[pos] == ids) & (pos != rows[src])
    src, pos = src[keep], pos[keep]
    start = np.searchsorted(src, np.arange(len(rows)))
    slot = np.arange(len(src)) - start[src]
    nb[slot, rows[src]] = pos


def neighbor_arcs(cells: npt.ArrayLike) -> tuple[IntArray, IntArray]:
    """Directed arcs between H3 neighbours of a cell set: the same arrays as one ``grid_disk(u, 1)`` per cell.

    Cells are placed on their base cell's integer lattice (positions from the index digits);
    a neighbour inside the same base cell is a unit step on that lattice, found with one
    table lookup per direction. Cells with a lattice neighbour outside their base cell, or
    next to the deleted K-sector of a pentagon base cell, take their neighbours from
    ``h3.grid_disk`` instead (a few percent of the cells), so the result is exact everywhere.

    Parameters
    ----------
    cells
        H3 cell ids (uint64), sorted and unique, all of one resolution.

    Returns
    -------
    arc_u, arc_v
        int64 indices into ``cells``: every ordered pair (u, v) with ``cells[v]`` in
        ``grid_disk(cells[u], 1)`` and v != u, sorted by (u, v).

    Raises
    ------
    InvalidInputError
        If the cells are not sorted and unique, or not H3 cell ids of one resolution.
    """
    c, res = _check_cells(cells)
    n = len(c)
    if n < 2:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    if n >= np.iinfo(np.int32).max:
        msg = f"too many cells for int32 neighbour tables: {n}"
        raise InvalidInputError(msg)
    lat = _lattice(res) if res >= 1 else None
    nb = np.full((6, n), n, dtype=np.int32)
    if lat is None:
        if res >= 1:
            log.warning("h3 lattice self-check failed at res %d; using one grid_disk call per cell", res)
        _fill_from_grid_disk(c, np.arange(n), nb)
    else:
        _lattice_neighbors(c, lat, nb)
    _sort_rows(nb)
    flat = np.ascontiguousarray(nb.T).reshape(-1)
    keep = flat < n
    arc_v = flat[keep].astype(np.int64)
    arc_u = np.repeat(np.arange(n, dtype=np.int64), keep.reshape(n, 6).sum(axis=1))
    return arc_u, arc_v


def _lattice_neighbors(c: CellArray, lat: _Lattice, nb: npt.NDArray[np.int32]) -> None:
    """Fill ``nb`` (6, n) with the neighbours of every cell (n where none); grid_disk for the cells that need it."""
    n = len(c)
    x = c.view(np.int64)
    pi, pj = _positions(x, lat)
    base = (x >> _BASE_SHIFT) & 127
    # cells of one base cell are contiguous in sorted order: one padded bounding box of positions per base cell
    starts = np.flatnonzero(np.r_[True, base[1:] != base[:-1]])
    seg = np.repeat(np.arange(len(starts)), np.diff(np.r_[starts, n]))
    lo_i = np.minimum.reduceat(pi, starts) - 1
    lo_j = np.minimum.reduceat(pj, starts) - 1
    height = np.maximum.reduceat(pi, starts) - lo_i + 2
    width = np.maximum.reduceat(pj, starts) - lo_j + 2
    box0 = np.r_[0, np.cumsum(height * width)[:-1]]
    total = int((height * width).sum())
    dense = total <= _DENSE_SLACK * n + (1 << 22)
    dt = np.int32 if dense else np.int64
    w = width.astype(dt)[seg]
    slot = (box0 - lo_i * width - lo_j).astype(dt)[seg] + pi.astype(dt) * w + pj.astype(dt)
    if dense:
        table = np.full(total, -1, dtype=np.int32)
        table[slot] = np.arange(n, dtype=np.int32)

        def lookup(q: npt.NDArray[np.integer]) -> npt.NDArray[np.int32]:
            return table[q]

    else:  # sparse sets: search the sorted slots instead of allocating the boxes
        order = np.argsort(slot).astype(np.int32)
        sorted_slot = slot[order]

        def lookup(q: npt.NDArray[np.integer]) -> npt.NDArray[np.int32]:
            p = np.minimum(np.searchsorted(sorted_slot, q), n - 1)
            return np.where(sorted_slot[p] == q, order[p], -1).astype(np.int32)

    miss_cell, miss_dir = [], []
    for k in range(6):
        di, dj = lat.unit[k + 1]
        found = lookup(slot + (w * di + dj) if di else slot + dj)
        m = np.flatnonzero(found < 0)
        found[m] = n
        nb[k] = found
        miss_cell.append(m)
        miss_dir.append(np.full(len(m), k + 1))
    mc, md = np.concatenate(miss_cell), np.concatenate(miss_dir)
    inside, lead = _decompose(pi[mc] + lat.unit[md, 0], pj[mc] + lat.unit[md, 1], lat)
    pent = np.isin(base[mc], list(_PENTAGON_BASES))
    need = ~inside | (pent & (lead == _K_DIGIT))
    _fill_from_grid_disk(c, np.unique(mc[need]), nb)


def cell_centroids(cells: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Centroids (lat, lng) in degrees from ``h3.cell_to_latlng``, one call per cell (the exact reference)."""
    c = np.asarray(cells, dtype=np.uint64).reshape(-1)
    ll = np.fromiter(
        itertools.chain.from_iterable(map(h3i.cell_to_latlng, c.tolist())), dtype=np.float64, count=2 * len(c)
    )
    return ll[0::2].copy(), ll[1::2].copy()


def _unit_xyz(lat_deg: FloatArray, lng_deg: FloatArray) -> FloatArray:
    """Unit vectors (n, 3) of points given in degrees."""
    la, lo = np.radians(lat_deg), np.radians(lng_deg)
    return np.stack([np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)], axis=1)


@functools.lru_cache(maxsize=1)
def _icosahedron_faces() -> FloatArray:
    """Inward unit normals (20, 3, 3) of the three edges of each icosahedron face, indexed by h3's face number.

    The vertices are the centroids of the twelve res-0 pentagons; a face's vertices are the
    pentagons that touch it.
    """
    verts: dict[int, list[int]] = {}
    for p in h3i.get_pentagons(0):
        for f in h3i.get_icosahedron_faces(p):
            verts.setdefault(int(f), []).append(p)
    normals = np.zeros((20, 3, 3))
    for f, ps in verts.items():
        a, b, c = _unit_xyz(*cell_centroids(np.array(ps, dtype=np.uint64)))
        for e, (p, q, r) in enumerate(((a, b, c), (b, c, a), (c, a, b))):
            nrm = np.cross(p, q)
            normals[f, e] = nrm * np.sign(nrm @ r) / np.linalg.norm(nrm)
    return normals


@dataclasses.dataclass(frozen=True)
class _FaceMaps:
    """Projective maps from a base cell's lattice to the sphere, one per icosahedron face it reaches.

    H3 places a cell's centre by a gnomonic projection of its lattice point onto the face that
    contains it; lattice -> tangent plane is affine, so the centre is ``normalize(L @ (1, i/s, j/s))``
    for a 3x3 matrix ``L`` per face, fitted to h3's own centroids of reference cells.
    """

    faces: IntArray  # (F,)
    maps: FloatArray  # (F, 3, 3)
    scale: float


# radians: a fitted map must reproduce every reference centroid this closely; h3's own rounding reaches ~3e-14
# near the poles (its latitude comes from an arcsine), elsewhere it and the fit agree to ~1e-15
_MAX_FIT_ERR = 1e-12
_EDGE_TOL = 1e-13  # a centre this close outside a face's edge still takes that face's map (both agree on the edge)
_FIT_GAIN = 4  # fit a base cell's maps from 7**depth references only when it has this many times more cells
_FIT_POINTS = 256  # reference centroids per face fit (evenly thinned); all of them check the fit


@functools.lru_cache(maxsize=1024)
def _face_maps(base: int, res: int, depth: int) -> _FaceMaps | None:
    """Fit the face maps of one hexagon base cell at one resolution from h3 centroids of 7**depth cells."""
    lat = _lattice(res)
    if lat is None or res < 1 or base in _PENTAGON_BASES:
        return None
    depth = min(res, depth)
    refs = _descendants(base, res, depth)
    pi, pj = _positions(refs.view(np.int64), lat)
    scale = float(max(np.abs(pi).max(), np.abs(pj).max(), 1))
    xyz = _unit_xyz(*cell_centroids(refs))
    face_sets = [h3i.get_icosahedron_faces(int(h)) for h in refs]
    single = np.array([f[0] if len(f) == 1 else -1 for f in face_sets])
    p = np.stack([np.ones(len(refs)), pi / scale, pj / scale], axis=1)
    faces, maps = [], []
    found, count = np.unique(single[single >= 0], return_counts=True)
    for f in found[np.argsort(-count, kind="stable")]:
        sel = np.flatnonzero(single == f)
        if len(sel) < 8:
            continue
        # cross(x, L p) = 0 is linear in the nine entries of L: three equations per reference point
        fit = sel[np.linspace(0, len(sel) - 1, min(len(sel), _FIT_POINTS)).astype(np.intp)]
        x, q = xyz[fit], p[fit]
        skew = np.zeros((len(x), 3, 3))
        skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -x[:, 2], x[:, 1], -x[:, 0]
        skew -= skew.transpose(0, 2, 1)
        m = np.linalg.svd(np.einsum("kab,kc->kabc", skew, q).reshape(-1, 9), full_matrices=False)[2][-1].reshape(3, 3)
        x, q = xyz[sel], p[sel]
        y = q @ m.T
        y /= np.linalg.norm(y, axis=1, keepdims=True)
        if np.median(np.einsum("ka,ka->k", y, x)) < 0:
            m, y = -m, -y
        if np.max(np.linalg.norm(np.cross(y, x), axis=1)) > _MAX_FIT_ERR or np.min(np.einsum("ka,ka->k", y, x)) < 0:
            log.debug("no centroid map for base cell %d face %d at res %d", base, f, res)
            continue
        faces.append(int(f))
        maps.append(m / np.median(np.linalg.norm(q @ m.T, axis=1)))
    if not faces:
        return None
    return _FaceMaps(np.array(faces, dtype=np.int64), np.array(maps), scale)


def cell_centroids_fast(cells: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Centroids (lat, lng) in degrees of one-resolution H3 cells, vectorised; within 1e-13 rad (< 1 µm) of h3's.

    Each hexagon base cell's lattice maps onto each icosahedron face it reaches by a projective
    map fitted to h3's own centroids (see :class:`_FaceMaps`); a cell takes the face whose
    triangle contains its image. Cells of pentagon base cells, or whose image lies on no fitted
    face, come from ``h3.cell_to_latlng``.

    Parameters
    ----------
    cells
        H3 cell ids, as for :func:`neighbor_arcs`.

    Returns
    -------
    lat, lng
        Degrees; lng in [-180, 180]. The fitted maps agree with ``h3.cell_to_latlng`` to ~2e-15 rad
        in general and 7e-14 rad at worst (near the poles, where h3's own arcsine rounding shows).

    Raises
    ------
    InvalidInputError
        As for :func:`neighbor_arcs`.
    """
    c, res = _check_cells(cells)
    n = len(c)
    lat_out, lng_out = np.zeros(n), np.zeros(n)
    if n == 0:
        return lat_out, lng_out
    x = c.view(np.int64)
    base = (x >> _BASE_SHIFT) & 127
    starts = np.flatnonzero(np.r_[True, base[1:] != base[:-1]])
    ends = np.r_[starts[1:], n]
    lat = _lattice(res) if res >= 1 and np.max(ends - starts) >= _FIT_GAIN * 7**3 else None
    if lat is None:  # no base cell is filled enough to repay a fit
        return cell_centroids(c)
    pi, pj = _positions(x, lat)
    normals = _icosahedron_faces()
    todo = []
    for s, e in zip(starts.tolist(), ends.tolist(), strict=True):
        # fitting costs two h3 calls per reference cell: only worth it for well-filled base cells
        depth = 4 if e - s >= _FIT_GAIN * 7**4 else 3 if e - s >= _FIT_GAIN * 7**3 else 0
        fm = _face_maps(int(base[s]), res, depth) if depth else None
        if fm is None:
            todo.append(np.arange(s, e))
            continue
        qi, qj = pi[s:e] / fm.scale, pj[s:e] / fm.scale
        xyz = np.zeros((3, e - s))
        left = np.arange(e - s)  # cells not yet placed on a face; faces are tried most-populated first
        for f, m in zip(fm.faces.tolist(), fm.maps, strict=True):
            a, b = (qi, qj) if len(left) == e - s else (qi[left], qj[left])
            # L @ (1, i, j), left unnormalised: |y| is ~1 (the maps are scaled so) and atan2 ignores the length
            y = m[:, :1] + m[:, 1:2] * a + m[:, 2:3] * b
            inside = (normals[f] @ y).min(axis=0) > -_EDGE_TOL
            if len(left) == e - s and inside.all():
                xyz, left = y, left[:0]
                break
            xyz[:, left[inside]] = y[:, inside]
            left = left[~inside]
            if len(left) == 0:
                break
        lat_out[s:e] = np.degrees(np.arctan2(xyz[2], np.hypot(xyz[0], xyz[1])))
        lng_out[s:e] = np.degrees(np.arctan2(xyz[1], xyz[0]))
        todo.append(s + left)
    rest = np.concatenate(todo) if todo else np.zeros(0, dtype=np.int64)
    if len(rest):
        lat_out[rest], lng_out[rest] = cell_centroids(c[rest])
    return lat_out, lng_out
