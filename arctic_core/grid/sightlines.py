"""Which H3 cells a great-circle leg crosses, and ring-2 arcs (cells two rings away) as a wider graph option."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from itertools import chain, repeat
from typing import TYPE_CHECKING, Any

import h3
import h3.api.basic_int as h3i
import numpy as np
import numpy.typing as npt

from arctic_core import geo
from arctic_core._types import BoolArray, CellArray, FloatArray, IntArray
from arctic_core.config import EARTH_RADIUS_KM
from arctic_core.errors import InvalidInputError

if TYPE_CHECKING:
    from arctic_core.grid.graph import CellGraph


STEP_FRACTION = 0.25
"""Default sample spacing along a segment, as a fraction of the resolution's average hexagon edge."""
TOL_FRACTION = 0.05
"""Default widening: a cell counts as crossed when the segment passes within this fraction of an edge of it."""
PIECE_KM = 1000.0
"""Long segments are traced in pieces of at most this length (one gnomonic projection per piece)."""
STRAIGHT_MIN_RATIO = 0.933
"""km(u, k) / (km(u, j) + km(j, k)) above this: a straight ring-2 step (1.0 on a regular grid)."""
OBLIQUE_MIN_RATIO = 0.7
"""... between this and STRAIGHT_MIN_RATIO: an oblique ring-2 step (sqrt(3)/2 = 0.866 on a regular grid)."""
_CACHE_MAX_CELLS = 400_000


class _CellShapes:
    """Memoised 1-rings and boundary vertices of H3 cells (h3-py has no array calls for either)."""

    def __init__(self, max_cells: int = _CACHE_MAX_CELLS) -> None:
        self.max_cells = max_cells
        self._disk: dict[int, tuple[int, ...]] = {}
        self._boundary: dict[int, tuple[tuple[float, float], ...]] = {}

    def _lookup(self, cache: dict[int, Any], cells: CellArray, compute: Callable[[int], Any]) -> list[Any]:
        """``compute(c)`` of every cell, from ``cache`` where known (the cache is emptied when full)."""
        if len(cache) > self.max_cells:
            cache.clear()
        out = []
        for c in cells.tolist():
            v = cache.get(c)
            if v is None:
                v = cache[c] = compute(c)
            out.append(v)
        return out

    def disk_union(self, cells: CellArray) -> CellArray:
        """Sorted unique union of the 1-ring disks (cell included) of ``cells``."""
        rings = self._lookup(self._disk, cells, lambda c: tuple(h3i.grid_disk(c, 1)))
        return np.unique(np.fromiter(chain.from_iterable(rings), dtype=np.uint64))

    def boundaries(self, cells: CellArray) -> tuple[IntArray, FloatArray]:
        """Boundary vertices of ``cells`` as CSR: ``ptr`` (n + 1,) and unit vectors ``xyz`` (ptr[-1], 3)."""
        polys = self._lookup(self._boundary, cells, h3i.cell_to_boundary)
        counts = np.fromiter(map(len, polys), dtype=np.int64, count=len(polys))
        ll = np.fromiter(chain.from_iterable(chain.from_iterable(polys)), dtype=np.float64, count=2 * int(counts.sum()))
        ll = ll.reshape(-1, 2)
        ptr = np.concatenate([[0], np.cumsum(counts)])
        return ptr, geo.to_xyz(ll[:, 0], ll[:, 1])


_SHAPES = _CellShapes()


def _check_res(res: int) -> int:
    if not isinstance(res, (int, np.integer)) or not 0 <= int(res) <= 15:
        msg = f"H3 resolution must be an integer in 0..15, got {res!r}; pass the graph's resolution (G.res)"
        raise InvalidInputError(msg)
    return int(res)


def _step_and_tol_km(res: int, max_step_km: float | None, tol_frac: float) -> tuple[float, float, float]:
    """(sample spacing, widening, average edge) in km for a resolution; validates the options."""
    edge_km = float(h3.average_hexagon_edge_length(res, "km"))
    if max_step_km is None:
        step_km = STEP_FRACTION * edge_km
    else:
        step_km = float(max_step_km)
        if not (math.isfinite(step_km) and 0.0 < step_km <= 0.5 * edge_km):
            msg = (
                f"max_step_km={max_step_km!r} must be in (0, {0.5 * edge_km:.4g}] km (half the res-{res} edge "
                f"length) or every crossed cell is no longer guaranteed to be found; pass None for the default"
            )
            raise InvalidInputError(msg)
    if not (math.isfinite(tol_frac) and 0.0 <= tol_frac <= 0.25):
        msg = f"tol_frac={tol_frac!r} must be in [0, 0.25] (a fraction of the hexagon edge); the default is 0.05"
        raise InvalidInputError(msg)
    return step_km, tol_frac * edge_km, edge_km


def _slerp(a: FloatArray, b: FloatArray, s: FloatArray) -> FloatArray:
    """Points (len(s), 3) at fractions ``s`` of the great-circle arc from unit vector a to b."""
    theta = math.acos(min(1.0, max(-1.0, float(a @ b))))
    if theta < 1e-12:
        return np.repeat(a[None, :], len(s), axis=0)
    w_a = np.sin((1.0 - s) * theta) / math.sin(theta)
    w_b = np.sin(s * theta) / math.sin(theta)
    p = w_a[:, None] * a[None, :] + w_b[:, None] * b[None, :]
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def _cells_of_points(xyz: FloatArray, res: int) -> CellArray:
    """H3 cells of unit vectors: one ``latlng_to_cell`` per point (h3-py 4 has no vectorised call)."""
    lat, lng = geo.from_xyz(xyz)
    return np.fromiter(map(h3i.latlng_to_cell, lat.tolist(), lng.tolist(), repeat(res)), dtype=np.uint64)


def _convex_edges(ptr: IntArray, x: FloatArray, y: FloatArray) -> tuple[IntArray, FloatArray, FloatArray, FloatArray]:
    """Edges of the convexified polygons (CSR ``ptr`` over vertices x, y): polygon id, outward unit normal, offset.

    Zero-length edges are dropped and reflex vertices (the slight kinks H3 puts where an edge crosses an
    icosahedron face) are removed, which replaces the polygon by a superset (its hull, for isolated kinks).
    An edge is the half-plane ``nx * X + ny * Y <= c``.
    """
    n_poly = len(ptr) - 1
    poly = np.repeat(np.arange(n_poly, dtype=np.int64), np.diff(ptr))
    for _ in range(3):
        idx = np.arange(len(x), dtype=np.int64)
        start, count = ptr[poly], np.diff(ptr)[poly]
        nxt = start + (idx - start + 1) % count
        prv = start + (idx - start - 1) % count
        dx1, dy1 = x - x[prv], y - y[prv]
        dx2, dy2 = x[nxt] - x, y[nxt] - y
        scale = np.maximum(np.hypot(dx1, dy1), np.hypot(dx2, dy2))
        cross = dx1 * dy2 - dy1 * dx2
        area2 = np.bincount(poly, weights=x * y[nxt] - x[nxt] * y, minlength=n_poly)
        orient = np.sign(area2)[poly]
        tiny = np.hypot(dx2, dy2) <= 1e-12 * np.maximum(scale, 1e-300)
        reflex = cross * orient < -1e-9 * scale * scale
        drop = tiny | reflex
        if not drop.any() or (count <= 3).all():
            break
        keep = ~drop | (count <= 3)
        counts = np.bincount(poly[keep], minlength=n_poly)
        ptr = np.concatenate([[0], np.cumsum(counts)])
        x, y, poly = x[keep], y[keep], poly[keep]
    idx = np.arange(len(x), dtype=np.int64)
    start, count = ptr[poly], np.diff(ptr)[poly]
    nxt = start + (idx - start + 1) % count
    dx, dy = x[nxt] - x, y[nxt] - y
    length = np.hypot(dx, dy)
    ok = length > 0.0
    nx, ny = dy[ok] / length[ok], -dx[ok] / length[ok]
    x0, y0, poly = x[ok], y[ok], poly[ok]
    cnt = np.maximum(np.bincount(poly, minlength=n_poly), 1)
    cx = np.bincount(poly, weights=x0, minlength=n_poly) / cnt
    cy = np.bincount(poly, weights=y0, minlength=n_poly) / cnt
    flip = nx * (cx[poly] - x0) + ny * (cy[poly] - y0) > 0.0  # normal must point away from the centre
    nx, ny = np.where(flip, -nx, nx), np.where(flip, -ny, ny)
    return poly, nx, ny, nx * x0 + ny * y0


def _trace_piece(
    a: FloatArray, b: FloatArray, res: int, step_km: float, tol_km: float, edge_km: float, shapes: _CellShapes
) -> tuple[CellArray, int]:
    """Cells within ``tol_km`` of the arc a-b (at most ~PIECE_KM long), ordered by entry; and #samples."""
    theta = math.acos(min(1.0, max(-1.0, float(a @ b))))
    n_s = max(2, math.ceil(theta * EARTH_RADIUS_KM / step_km) + 1)
    seeds = np.unique(_cells_of_points(_slerp(a, b, np.linspace(0.0, 1.0, n_s)), res))
    cand = shapes.disk_union(seeds)
    ptr, bxyz = shapes.boundaries(cand)
    # gnomonic projection about the arc's midpoint: great circles (the leg and every H3 edge) are straight lines,
    # and the leg is the x-axis segment [-T, T]
    c = a + b
    if np.linalg.norm(c) < 1e-12 or theta < 1e-12:
        c = a.copy()
    c = c / np.linalg.norm(c)
    e1 = b - (b @ c) * c
    if np.linalg.norm(e1) < 1e-12:
        helper = np.eye(3)[int(np.argmin(np.abs(c)))]
        e1 = helper - (helper @ c) * c
    e1 = e1 / np.linalg.norm(e1)
    e2 = np.cross(c, e1)
    w = bxyz @ c
    if np.any(w <= 0.5):
        msg = "segment piece too long for its projection; this is a bug (pieces are at most PIECE_KM)"
        raise InvalidInputError(msg)
    x, y = (bxyz @ e1) / w, (bxyz @ e2) / w
    half = math.tan(theta / 2.0)
    # gnomonic scale >= 1 grows as 1/cos^2 from the centre: widen so the tolerance holds everywhere on the piece
    rho = theta / 2.0 + 3.0 * edge_km / EARTH_RADIUS_KM
    tol = tol_km / EARTH_RADIUS_KM / math.cos(rho) ** 2
    poly, nx, _ny, off = _convex_edges(ptr, x, y)
    # offset half-plane nx*X + ny*Y <= off + tol restricted to Y = 0: a bound on X
    rhs = off + tol
    upper = np.where(nx > 0.0, rhs / np.where(nx > 0.0, nx, 1.0), np.inf)
    lower = np.where(nx < 0.0, rhs / np.where(nx < 0.0, nx, 1.0), -np.inf)
    lower = np.where((nx == 0.0) & (rhs < 0.0), np.inf, lower)
    n_poly = len(cand)
    x_hi = np.full(n_poly, half)
    x_lo = np.full(n_poly, -half)
    np.minimum.at(x_hi, poly, upper)
    np.maximum.at(x_lo, poly, lower)
    hit = x_lo <= x_hi
    order = np.argsort(x_lo[hit], kind="stable")
    return cand[hit][order], n_s


def segment_cells_xyz(
    a_xyz: npt.ArrayLike,
    b_xyz: npt.ArrayLike,
    res: int,
    *,
    max_step_km: float | None = None,
    tol_frac: float = TOL_FRACTION,
) -> tuple[CellArray, int]:
    """:func:`segment_cells` of unit vectors; also returns the number of ``latlng_to_cell`` samples taken.

    Parameters
    ----------
    a_xyz, b_xyz
        Unit vectors (3,) of the segment's ends (see :func:`arctic_core.geo.to_xyz`).
    res, max_step_km, tol_frac
        As in :func:`segment_cells`.

    Returns
    -------
    cells, n_samples
        Crossed cells (uint64, ordered from a to b, unique) and the number of sample points looked up.
    """
    res = _check_res(res)
    step_km, tol_km, edge_km = _step_and_tol_km(res, max_step_km, tol_frac)
    a = np.asarray(a_xyz, dtype=np.float64).reshape(3)
    b = np.asarray(b_xyz, dtype=np.float64).reshape(3)
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    theta = math.acos(min(1.0, max(-1.0, float(a @ b))))
    if theta > math.pi - 1e-6:
        msg = "segment ends are antipodal, so the great circle between them is undefined; add a waypoint"
        raise InvalidInputError(msg)
    n_piece = max(1, math.ceil(theta * EARTH_RADIUS_KM / PIECE_KM))
    ends = _slerp(a, b, np.linspace(0.0, 1.0, n_piece + 1))
    parts, n_samples = [], 0
    for p in range(n_piece):
        cells, n_s = _trace_piece(ends[p], ends[p + 1], res, step_km, tol_km, edge_km, _SHAPES)
        parts.append(cells)
        n_samples += n_s
    allc = np.concatenate(parts) if n_piece > 1 else parts[0]
    if n_piece > 1:
        _, first = np.unique(allc, return_index=True)
        allc = allc[np.sort(first)]
    return allc, n_samples


def segment_cells(
    lat1: float,
    lng1: float,
    lat2: float,
    lng2: float,
    res: int,
    *,
    max_step_km: float | None = None,
    tol_frac: float = TOL_FRACTION,
) -> CellArray:
    """The H3 cells a great-circle segment crosses, in order from the first point, each once.

    The great circle is sampled by slerp on unit vectors (antimeridian- and pole-safe) every ``max_step_km``;
    the cells of the samples and their 1-rings are candidates, and each candidate is tested exactly: in a
    gnomonic projection about the segment (where the segment and every H3 edge, both great-circle arcs, are
    straight) the segment is clipped against the cell polygon pushed outward by ``tol_frac`` edge lengths.

    Exactness: every cell whose interior the segment enters is returned (candidates cover every cell within
    well over an edge length of the segment, so no sliver is missed however thin). The widening makes the
    answer conservative: a cell is also returned when the segment passes within ``tol_frac`` x the average
    edge of its boundary (up to twice that near a corner, where offset edges meet), so a leg grazing a
    corner counts as crossing it, and both cells of a boundary the leg runs along are returned. Cells with
    a kink where they cross an icosahedron face are tested against their convex hull (a superset).

    Parameters
    ----------
    lat1, lng1, lat2, lng2
        Segment ends in degrees.
    res
        H3 resolution of the cells wanted.
    max_step_km
        Sample spacing in km; default a quarter of ``h3.average_hexagon_edge_length(res)``, at most half.
    tol_frac
        Widening as a fraction of the average edge length (0 gives exactly the cells whose interior is
        crossed, plus measure-zero touches).

    Returns
    -------
    numpy.ndarray
        uint64 H3 ids ordered by where the segment first comes within the tolerance of each cell; with
        ``tol_frac=0`` consecutive cells are neighbours.
    """
    vals = np.array([lat1, lng1, lat2, lng2], dtype=np.float64)
    if not np.all(np.isfinite(vals)) or abs(vals[0]) > 90.0 or abs(vals[2]) > 90.0:
        msg = f"segment ends must be finite degrees with |lat| <= 90, got ({lat1}, {lng1}) -> ({lat2}, {lng2})"
        raise InvalidInputError(msg)
    xyz = geo.to_xyz(vals[[0, 2]], vals[[1, 3]])
    cells, _ = segment_cells_xyz(xyz[0], xyz[1], res, max_step_km=max_step_km, tol_frac=tol_frac)
    return cells


@dataclasses.dataclass(frozen=True, eq=False)
class Ring2Arcs:
    """Arcs from every cell to the cells exactly two rings away whose crossed intermediate cells are all sea.

    Straight arcs (two spacings along a hex axis) cross the middle neighbour j; oblique arcs (sqrt(3)
    spacings) run along the boundary between the two common neighbours j1, j2 and cross both. ``via`` lists
    those intermediate node indices as CSR over arcs (``via[via_ptr[a]:via_ptr[a + 1]]``), sorted, so a
    cost can take the worst of u, v and the via cells.
    """

    arc_u: IntArray
    arc_v: IntArray
    arc_km: FloatArray
    via_ptr: IntArray
    via: IntArray
    straight: BoolArray

    @property
    def n_arcs(self) -> int:
        """Number of ring-2 arcs."""
        return len(self.arc_u)


def _ring2_chunk(
    G: CellGraph, t0: int, t1: int, nbr: IntArray
) -> tuple[IntArray, IntArray, IntArray, BoolArray, FloatArray]:
    """Ring-2 groups of the turns t0:t1 (whole tails): keys, path counts, via j's, straight flag, km."""
    n = np.int64(G.n_nodes)
    ta, tb = G.turn_a[t0:t1], G.turn_b[t0:t1]
    u, j, k = G.arc_u[ta], G.arc_v[ta], G.arc_v[tb]
    far = np.ones(len(u), dtype=bool)  # k is not a 1-ring neighbour of u (column by column: no (m, 6) temporary)
    for col in range(nbr.shape[1]):
        far &= nbr[:, col][u] != k
    u, j, k, two_hop_km = u[far], j[far], k[far], G.arc_km[ta[far]] + G.arc_km[tb[far]]
    key = u * n + k
    # stable: within a (u, k) group the paths stay in turn order, i.e. by ascending j
    order = np.argsort(key, kind="stable")
    key, u, j, k, two_hop_km = key[order], u[order], j[order], k[order], two_hop_km[order]
    first = np.flatnonzero(np.concatenate([[True], key[1:] != key[:-1]]))
    count = np.diff(np.append(first, len(key)))
    uf, kf = u[first], k[first]
    km = geo.haversine_km(G.lat[uf], G.lng[uf], G.lat[kf], G.lng[kf])
    ratio = km / two_hop_km[first]
    straight = ratio >= STRAIGHT_MIN_RATIO
    oblique = (ratio >= OBLIQUE_MIN_RATIO) & ~straight & (count == 2)  # both j1 and j2 must be sea
    ok = straight | oblique
    path_ok = np.repeat(ok, count)
    return key[first][ok], count[ok], j[path_ok], straight[ok], km[ok]


def ring2_arcs(G: CellGraph, *, max_turns_per_chunk: int = 4_000_000) -> Ring2Arcs:
    """Arcs to the cells exactly two rings away, derived from G's 1-ring arcs (12 per cell on an open grid).

    Two-hop paths u -> j -> k (G's turn pairs) with k not a neighbour of u are grouped by (u, k); the group's
    geometry classifies it: km(u, k) / (km(u, j) + km(j, k)) ~ 1.0 is straight (via j, which is sea since
    the path exists), ~ 0.866 oblique, allowed only when both common neighbours j1, j2 are in the graph.
    Other ratios (pentagon distortion) are dropped.

    Parameters
    ----------
    G
        The 1-ring cell graph.
    max_turns_per_chunk
        Turn pairs processed at once (bounds memory on 660k-cell graphs).

    Returns
    -------
    Ring2Arcs
        Arcs sorted by (arc_u, arc_v) with great-circle km and via cells.
    """
    arc_ptr = np.searchsorted(G.arc_u, np.arange(G.n_nodes + 1))
    deg = np.diff(arc_ptr)
    nbr = np.full((G.n_nodes, max(int(deg.max(initial=0)), 1)), -1, dtype=np.int64)  # padded 1-ring table
    nbr[G.arc_u, np.arange(len(G.arc_u)) - arc_ptr[G.arc_u]] = G.arc_v
    tail = G.arc_u[G.turn_a]
    node_ptr = np.searchsorted(tail, np.arange(G.n_nodes + 1))
    parts = []
    t0 = 0
    while t0 < len(tail):
        want = min(len(tail), t0 + max_turns_per_chunk)
        # end the chunk on a tail boundary so no (u, k) group is split
        t1 = int(node_ptr[np.searchsorted(node_ptr, want, side="left")]) if want < len(tail) else len(tail)
        if t1 <= t0:
            t1 = int(node_ptr[np.searchsorted(node_ptr, t0, side="right")])
        parts.append(_ring2_chunk(G, t0, t1, nbr))
        t0 = t1
    if parts:
        key, count, via, straight, km = (np.concatenate(p) for p in zip(*parts, strict=True))
    else:
        key, count, via = (np.zeros(0, dtype=np.int64) for _ in range(3))
        straight, km = np.zeros(0, dtype=bool), np.zeros(0)
    n = np.int64(G.n_nodes)
    via_ptr = np.concatenate([[0], np.cumsum(count)]).astype(np.int64)
    return Ring2Arcs(
        arc_u=(key // n).astype(np.int64),
        arc_v=(key % n).astype(np.int64),
        arc_km=km.astype(np.float64),
        via_ptr=via_ptr,
        via=via.astype(np.int64),
        straight=straight.astype(bool),
    )


def merge_arcs(G: CellGraph, ring2: Ring2Arcs) -> tuple[IntArray, IntArray, IntArray, IntArray]:
    """Union of G's 1-ring arcs (no via cells) and ring-2 arcs, sorted by (u, v).

    Returns
    -------
    arc_u, arc_v, via_ptr, via
        Node indices; ``via[via_ptr[a]:via_ptr[a + 1]]`` are the intermediate cells of arc a (empty for 1-ring).
    """
    n = np.int64(G.n_nodes)
    key_g = G.arc_u * n + G.arc_v
    key_r = ring2.arc_u * n + ring2.arc_v
    # both key lists are sorted: merge by rank instead of sorting again
    pos_r = np.searchsorted(key_g, key_r) + np.arange(len(key_r), dtype=np.int64)
    if len(key_r) and np.any(key_g[np.clip(pos_r - np.arange(len(key_r)), 0, max(len(key_g) - 1, 0))] == key_r):
        msg = "ring-2 arcs overlap the graph's 1-ring arcs; build them with ring2_arcs(G) from the same graph"
        raise InvalidInputError(msg)
    pos_g = np.searchsorted(key_r, key_g) + np.arange(len(key_g), dtype=np.int64)
    total = len(key_g) + len(key_r)
    u, v = np.empty(total, dtype=np.int64), np.empty(total, dtype=np.int64)
    u[pos_g], v[pos_g], u[pos_r], v[pos_r] = G.arc_u, G.arc_v, ring2.arc_u, ring2.arc_v
    cnt = np.zeros(total, dtype=np.int64)
    cnt[pos_r] = np.diff(ring2.via_ptr)
    via_ptr = np.concatenate([[0], np.cumsum(cnt)]).astype(np.int64)
    # ring-2 arcs keep their relative order, so their via lists stay contiguous and in order
    return u, v, via_ptr, ring2.via.copy()
