"""H3 hierarchy for the offline CQM back end: parent-resolution problems, bands and route projection.

Classical bookkeeping only: these functions build the coarse problems the samplers solve
and map a coarse route to the next finer resolution. None of them optimises a cost.
"""

from __future__ import annotations

import h3.api.basic_int as h3i
import numpy as np
import numpy.typing as npt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order

from arctic_core import geo
from arctic_core._types import BoolArray, FloatArray, IntArray
from arctic_core.errors import NoRouteError
from arctic_core.routing.corridor import SubProblem, restrict_problem, ring_mask
from arctic_core.routing.problem import RoutingProblem


def resolution(P: RoutingProblem) -> int:
    """H3 resolution of a problem's cells."""
    return int(h3i.get_resolution(int(P.cells[0])))


def hierarchy(P: RoutingProblem, top_nodes: int = 16, max_levels: int = 6) -> list[RoutingProblem]:
    """[coarsest, ..., P]: every parent resolution whose start and goal cells still differ.

    Stops going up once a level has at most ``top_nodes`` cells (small enough for a sampler
    to solve whole) or after ``max_levels`` levels.
    """
    levels = [P]
    r = resolution(P) - 1
    while r >= 0 and len(levels) < max_levels and levels[0].n_nodes > top_nodes:
        C = coarsen(P, r)
        if C is None:
            break
        levels.insert(0, C)
        r -= 1
    return levels


def coarsen(P: RoutingProblem, res: int) -> RoutingProblem | None:
    """The problem at parent resolution ``res``; None if start and goal share a parent there.

    A coarse cell is the set of its sea children (centroid of their centres); a coarse arc
    exists where a fine arc crosses between two parents and costs the two parents' mean
    fine cost per km times the coarse distance; turn weights use the fine W_turn.
    """
    parents = np.fromiter((h3i.cell_to_parent(int(c), res) for c in P.cells), dtype=np.uint64, count=P.n_nodes)
    cells, inv = np.unique(parents, return_inverse=True)
    s, g = int(inv[P.start]), int(inv[P.goal])
    if s == g or len(cells) < 2:
        return None
    n = len(cells)
    xyz = np.zeros((n, 3))
    np.add.at(xyz, inv, geo.to_xyz(P.lat, P.lng))
    lat, lng = geo.from_xyz(xyz)
    lng = geo.wrap_lng(lng)
    rate = parent_rate(inv[P.arc_u], P.arc_cost / np.maximum(P.arc_km, 1e-9), n)
    cu, cv = inv[P.arc_u], inv[P.arc_v]
    keep = cu != cv
    key = np.unique(cu[keep] * n + cv[keep])
    au, av = (key // n).astype(np.int64), (key % n).astype(np.int64)
    km = geo.haversine_km(lat[au], lng[au], lat[av], lng[av])
    cost = 0.5 * (rate[au] + rate[av]) * km
    ta, tb = turn_pairs(n, au, av)
    i, j, k = au[ta], av[ta], av[tb]
    tcos = geo.turn_cos(lat[i], lng[i], lat[j], lng[j], lat[k], lng[k])
    return RoutingProblem(
        cells=cells,
        lat=lat,
        lng=lng,
        arc_u=au,
        arc_v=av,
        arc_cost=np.maximum(cost, 1e-9),
        arc_km=km,
        turn_a=ta,
        turn_b=tb,
        turn_w=estimate_w_turn(P) * np.clip(1.0 - tcos, 0.0, 2.0),
        start=s,
        goal=g,
        meta={"coarsened_from": resolution(P), "res": res},
    )


def parent_rate(parent: IntArray, rate: FloatArray, n: int) -> FloatArray:
    """Mean fine cost per km of each parent's children's out-arcs."""
    tot = np.zeros(n)
    cnt = np.zeros(n)
    np.add.at(tot, parent, rate)
    np.add.at(cnt, parent, 1.0)
    return tot / np.maximum(cnt, 1.0)


def estimate_w_turn(P: RoutingProblem) -> float:
    """W_turn recovered from the fine turn weights (omega / (1 - cos theta))."""
    if not P.n_turns:
        return 0.0
    i, j, k = P.arc_u[P.turn_a], P.arc_v[P.turn_a], P.arc_v[P.turn_b]
    c = geo.turn_cos(P.lat[i], P.lng[i], P.lat[j], P.lng[j], P.lat[k], P.lng[k])
    d = 1.0 - c
    ok = d > 0.2
    return float(np.median(P.turn_w[ok] / d[ok])) if np.any(ok) else 0.0


def turn_pairs(n: int, arc_u: IntArray, arc_v: IntArray) -> tuple[IntArray, IntArray]:
    """(a, b) with head(a) == tail(b), head(b) != tail(a), sorted by a (arcs sorted by (u, v))."""
    ptr = np.searchsorted(arc_u, np.arange(n + 1))
    cnt = np.diff(ptr)[arc_v]
    ta = np.repeat(np.arange(len(arc_u), dtype=np.int64), cnt)
    first = np.repeat(np.cumsum(cnt) - cnt, cnt)
    tb = ptr[arc_v[ta]] + (np.arange(len(ta)) - first)
    keep = arc_v[tb] != arc_u[ta]
    return ta[keep], tb[keep].astype(np.int64)


def children_mask(Q: RoutingProblem, coarse: RoutingProblem, route: IntArray) -> BoolArray:
    """Cells of ``Q`` whose parent (at the coarse resolution) lies on the coarse route."""
    res_c = resolution(coarse)
    on_route = set(coarse.cells[np.asarray(route)].tolist())
    par = np.fromiter((h3i.cell_to_parent(int(c), res_c) for c in Q.cells), dtype=np.uint64, count=Q.n_nodes)
    core = np.fromiter((p in on_route for p in par.tolist()), dtype=bool, count=Q.n_nodes)
    core[[Q.start, Q.goal]] = True
    return core


def band(Q: RoutingProblem, core: BoolArray, rings: int) -> tuple[SubProblem, IntArray]:
    """Q restricted to ``core`` plus ``rings`` rings, and the projected incumbent in it.

    The projection is the coarse route carried down: a fewest-hops (cost-blind) s->g path
    through the core cells, i.e. through the children of the coarse route. When the core
    does not connect (land between children) the band widens until it does.
    """
    for r in range(rings, rings + 6):
        mask = ring_mask(Q, np.flatnonzero(core), r)
        sub = restrict_problem(Q, mask)
        for prefer in (core[sub.node_map], ring_mask(Q, np.flatnonzero(core), 1)[sub.node_map], None):
            init = fewest_hops(sub.problem, prefer)
            if init is not None:
                return sub, init
    msg = "the goal cannot be reached from the start"
    raise NoRouteError(msg)


def fewest_hops(P: RoutingProblem, inside: BoolArray | None) -> IntArray | None:
    """A cost-blind s->g path with fewest hops using only ``inside`` cells (all if None); None if none."""
    ok = np.ones(P.n_arcs, dtype=bool) if inside is None else (inside[P.arc_u] & inside[P.arc_v])
    G = csr_matrix((np.ones(int(ok.sum())), (P.arc_u[ok], P.arc_v[ok])), shape=(P.n_nodes, P.n_nodes))
    order, pred = breadth_first_order(G, P.start, directed=True, return_predecessors=True)
    if P.goal not in set(order.tolist()):
        return None
    out = [P.goal]
    while out[-1] != P.start:
        out.append(int(pred[out[-1]]))
    return np.asarray(out[::-1], dtype=np.int64)


def forward_arcs(
    S: RoutingProblem, seg_lat: npt.ArrayLike, seg_lng: npt.ArrayLike, min_progress: float
) -> RoutingProblem:
    """S without the arcs running backwards along a stretch: cos(arc, local direction) < ``min_progress``.

    A window keeps only near-monotone moves along the stretch it replaces: a smaller
    neighbourhood with a much smaller treewidth (measured: 10 instead of 17 for a 3-cell-wide
    strip, 15 instead of 23 for a 5-cell-wide one). Nodes and their order are unchanged.
    """
    from arctic_core.routing.problem import RoutingProblem as RP

    sx = geo.to_xyz(np.asarray(seg_lat), np.asarray(seg_lng))
    if len(sx) < 2 or not S.n_arcs:
        return S
    xyz = geo.to_xyz(S.lat, S.lng)
    near = ((xyz[:, None, :] - sx[None]) ** 2).sum(-1).argmin(1)
    tang = sx[np.minimum(near + 1, len(sx) - 1)] - sx[np.maximum(near - 1, 0)]
    tang /= np.maximum(np.linalg.norm(tang, axis=1, keepdims=True), 1e-15)
    d = xyz[S.arc_v] - xyz[S.arc_u]
    d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-15)
    t = tang[S.arc_u] + tang[S.arc_v]
    t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-15)
    keep = np.einsum("ij,ij->i", d, t) >= min_progress
    idx = np.flatnonzero(keep)
    remap = np.full(S.n_arcs, -1, dtype=np.int64)
    remap[idx] = np.arange(len(idx))
    tk = keep[S.turn_a] & keep[S.turn_b]
    return RP(
        cells=S.cells,
        lat=S.lat,
        lng=S.lng,
        arc_u=S.arc_u[idx],
        arc_v=S.arc_v[idx],
        arc_cost=S.arc_cost[idx],
        arc_km=S.arc_km[idx],
        turn_a=remap[S.turn_a[tk]],
        turn_b=remap[S.turn_b[tk]],
        turn_w=S.turn_w[tk],
        start=S.start,
        goal=S.goal,
        L_min=S.L_min,
        L_max=S.L_max,
        W_len=S.W_len,
    )
