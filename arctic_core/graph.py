"""Adjacency of sea cells as arrays: directed arcs (CSR by tail), turn pairs and their angles; problem assembly."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import h3.api.basic_int as h3i
import numpy as np
import numpy.typing as npt

from arctic_core import costs, geo
from arctic_core.config import Weights
from arctic_core.errors import InvalidInputError
from arctic_core.problem import RoutingProblem

IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]
CellArray = npt.NDArray[np.uint64]


@dataclasses.dataclass(frozen=True, eq=False)
class CellGraph:
    """Topology and geometry of a sea-cell grid, independent of weights and data.

    Arcs are sorted by (arc_u, arc_v); turns (a, b) are every arc a = (i, j) followed by an
    arc b = (j, k) with k != i, sorted by (a, b); ``turn_cos`` is cos(theta) of the turning
    angle at j from true spherical bearings.
    """

    cells: CellArray
    lat: FloatArray
    lng: FloatArray
    arc_u: IntArray
    arc_v: IntArray
    arc_km: FloatArray
    turn_a: IntArray
    turn_b: IntArray
    turn_cos: FloatArray
    geometry: costs.ArcGeometry

    @property
    def res(self) -> int:
        """H3 resolution of the cells."""
        return int(h3i.get_resolution(int(self.cells[0]))) if len(self.cells) else -1

    @property
    def n_nodes(self) -> int:
        """Number of cells."""
        return len(self.cells)

    def index_of(self, cells: npt.ArrayLike) -> IntArray:
        """Node indices of H3 int ids; -1 where a cell is not in the graph."""
        want = np.atleast_1d(np.asarray(cells, dtype=np.uint64))
        pos = np.clip(np.searchsorted(self.cells, want), 0, max(len(self.cells) - 1, 0))
        return np.where(self.cells[pos] == want, pos, -1).astype(np.int64)


def build_graph(cells: npt.ArrayLike) -> CellGraph:
    """Build the arc/turn arrays of a set of H3 cells (all of one resolution).

    Parameters
    ----------
    cells
        H3 ids as uint64 (or anything ``np.asarray(..., uint64)`` accepts); sorted here.
    """
    c = np.unique(np.asarray(cells, dtype=np.uint64))
    if len(c) < 2:
        msg = f"a routing grid needs at least 2 sea cells, got {len(c)}; enlarge the AOI or raise the resolution"
        raise InvalidInputError(msg)
    res = {h3i.get_resolution(int(x)) for x in c[:: max(1, len(c) // 64)]}
    if len(res) != 1:
        msg = f"all cells must share one H3 resolution, found {sorted(res)}"
        raise InvalidInputError(msg)
    ll = np.array([h3i.cell_to_latlng(int(x)) for x in c], dtype=np.float64)
    lat, lng = ll[:, 0], geo.wrap_lng(ll[:, 1])
    # neighbours: h3 has no vectorised call; one grid_disk per cell (pentagon-safe), then vectorised lookup
    ring_lists = [h3i.grid_disk(int(x), 1) for x in c]
    counts = np.fromiter((len(r) for r in ring_lists), dtype=np.int64, count=len(c))
    nb = np.fromiter((y for r in ring_lists for y in r), dtype=np.uint64, count=int(counts.sum()))
    src = np.repeat(np.arange(len(c), dtype=np.int64), counts)
    pos = np.clip(np.searchsorted(c, nb), 0, len(c) - 1)
    keep = (c[pos] == nb) & (pos != src)
    arc_u, arc_v = src[keep], pos[keep].astype(np.int64)
    order = np.lexsort((arc_v, arc_u))
    return graph_from_arcs(c, lat, lng, arc_u[order], arc_v[order])


def graph_from_arcs(cells: CellArray, lat: FloatArray, lng: FloatArray, arc_u: IntArray, arc_v: IntArray) -> CellGraph:
    """The CellGraph of known cells (sorted), centroids and arcs (sorted by (u, v)): turns, angles, geometry.

    :func:`build_graph` finds the arcs with h3; a graph cached on disk comes back through here.
    """
    arc_u, arc_v = np.asarray(arc_u, dtype=np.int64), np.asarray(arc_v, dtype=np.int64)
    arc_km = geo.haversine_km(lat[arc_u], lng[arc_u], lat[arc_v], lng[arc_v])
    turn_a, turn_b = _turn_pairs(len(cells), arc_u, arc_v)
    # turning angle = departure bearing of b at its tail - arrival bearing of a at its head;
    # both are per-arc quantities, so the trigonometry runs once per arc, not once per turn
    la_u, lo_u, la_v, lo_v = lat[arc_u], lng[arc_u], lat[arc_v], lng[arc_v]
    arrive = geo.final_bearing_rad(la_u, lo_u, la_v, lo_v)
    depart = geo.initial_bearing_rad(la_u, lo_u, la_v, lo_v)
    tcos = np.cos(depart[turn_b] - arrive[turn_a])
    geometry = costs.arc_geometry(lat, lng, arc_u, arc_v)
    return CellGraph(cells, lat, lng, arc_u, arc_v, arc_km, turn_a, turn_b, tcos, geometry)


def _turn_pairs(n: int, arc_u: IntArray, arc_v: IntArray) -> tuple[IntArray, IntArray]:
    """All (a, b) with head(a) == tail(b) and head(b) != tail(a), sorted by (a, b)."""
    ptr = np.searchsorted(arc_u, np.arange(n + 1))
    deg = np.diff(ptr)
    cnt = deg[arc_v]
    turn_a = np.repeat(np.arange(len(arc_u), dtype=np.int64), cnt)
    first = np.repeat(np.cumsum(cnt) - cnt, cnt)
    offs = np.arange(len(turn_a), dtype=np.int64) - first
    turn_b = ptr[arc_v[turn_a]] + offs
    keep = arc_v[turn_b] != arc_u[turn_a]
    return turn_a[keep], turn_b[keep].astype(np.int64)


def graph_to_problem(
    G: CellGraph,
    cell_values: Mapping[str, FloatArray],
    *,
    start: int,
    goal: int,
    weights: Weights,
    thresholds: costs.Thresholds,
    meta: dict[str, Any] | None = None,
) -> RoutingProblem:
    """Attach the cost model (arc costs by term, turn weights, length window) to a graph."""
    if start == goal:
        msg = "start and goal snap to the same sea cell; choose points farther apart"
        raise InvalidInputError(msg)
    ac = costs.arc_costs(
        G.lat,
        G.lng,
        G.arc_u,
        G.arc_v,
        cell_values,
        start=start,
        goal=goal,
        weights=weights,
        thresholds=thresholds,
        arc_km=G.arc_km,
        geometry=G.geometry,
    )
    tw = costs.turn_weights(G.turn_cos, weights)
    info: dict[str, Any] = {"weights": weights.to_dict(), "thresholds": thresholds.to_dict(), "res": G.res}
    info.update(meta or {})
    arc_u, arc_v, arc_km, arc_cost, terms = G.arc_u, G.arc_v, G.arc_km, ac.total, dict(ac.terms)
    turn_a, turn_b = G.turn_a, G.turn_b
    if weights.max_thick_m > 0:  # the vessel's ice limit closes arcs through thicker ice
        thick = np.nan_to_num(np.asarray(cell_values.get(costs.THICK, np.zeros(G.n_nodes)), dtype=np.float64))
        keep = np.maximum(thick[G.arc_u], thick[G.arc_v]) <= weights.max_thick_m
        new_id = np.cumsum(keep) - 1
        tkeep = keep[G.turn_a] & keep[G.turn_b]
        arc_u, arc_v, arc_km, arc_cost = G.arc_u[keep], G.arc_v[keep], G.arc_km[keep], arc_cost[keep]
        terms = {k: v[keep] for k, v in terms.items()}
        turn_a, turn_b, tw = new_id[G.turn_a[tkeep]], new_id[G.turn_b[tkeep]], tw[tkeep]
        labels = components(G)
        info["ice_limit"] = {
            "max_thick_m": weights.max_thick_m,
            "closed_arcs": int((~keep).sum()),
            "connected_without_limit": bool(labels[start] == labels[goal]),
        }
    return RoutingProblem(
        cells=G.cells,
        lat=G.lat,
        lng=G.lng,
        arc_u=arc_u,
        arc_v=arc_v,
        arc_cost=arc_cost,
        arc_km=arc_km,
        turn_a=turn_a,
        turn_b=turn_b,
        turn_w=tw,
        start=int(start),
        goal=int(goal),
        L_min=weights.L_min,
        L_max=weights.L_max,
        W_len=weights.W_len,
        arc_terms=terms,
        meta=info,
    )


def components(G: CellGraph | RoutingProblem) -> IntArray:
    """Connected-component label of every node."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    n = len(G.cells)
    m = csr_matrix((np.ones(len(G.arc_u)), (G.arc_u, G.arc_v)), shape=(n, n))
    _, labels = connected_components(m, directed=False)
    return labels.astype(np.int64)
