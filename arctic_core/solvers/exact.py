"""Certified-optimal routes: goal-directed Dijkstra on the arc-expanded graph, exact hop-indexed length window."""

from __future__ import annotations

import time

import numpy as np
import numpy.typing as npt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from arctic_core._types import FloatArray, IntArray
from arctic_core.errors import NoRouteError
from arctic_core.grid.graph import components
from arctic_core.routing.problem import RoutingProblem
from arctic_core.solvers import _astar_kernel
from arctic_core.solvers.base import SolveResult

#: Problems with at least this many turns use the compiled A* kernel (numba): it is ~2x faster, but
#: importing numba and loading the kernel costs 1-4 s once per process, more than the whole SciPy search
#: at resolution 5 (~25 ms). Once a process has loaded the kernel (large problem, or
#: ``_astar_kernel.warm_up()`` as the dashboard does at start) every problem takes the kernel.
KERNEL_MIN_TURNS = 1_000_000
#: Width (in cells) of the band around the guide route searched first for a tight cut-off.
BAND_RINGS = 3
#: Hard cap on hop layers of the length-window search (a route of more arcs is not searched).
MAX_HOP_LAYERS = 20_000


def solve_exact(problem: RoutingProblem, *, time_limit_s: float | None = None) -> SolveResult:
    """Solve the routing model exactly.

    With every arc cost > 0 and every turn weight >= 0, a minimum of
    sum(arc costs) + sum(turn weights) over s->g walks is a shortest path in the
    arc-expanded graph (states = arcs; moving (i,j)->(j,k) costs c_jk + omega_ijk). That
    search is run as A*: arc costs are reduced by the potential pi(i,j) = h(j), h being
    the exact cell-level distance to the goal without turn weights (a consistent lower
    bound), and Dijkstra on the reduced graph is cut at the cost of a known feasible route.
    When the optimum lies outside the length window [L_min, L_max], a hop-indexed search
    over exactly-h-arc walks finds min_h (D_h + Phi_len(h)) exactly.

    The result is certified (``optimal=True``) when the optimal walk is a simple path
    (visits no cell twice), as the model's degree constraints require. Otherwise the walk's
    objective is a lower bound, the returned route is that walk with its loops cut out,
    and ``gap`` says how far it may be from the optimum.

    Parameters
    ----------
    problem
        The instance.
    time_limit_s
        Unused (the search always completes); accepted for a uniform solver interface.
    """
    del time_limit_s
    t0 = time.perf_counter()
    P = problem
    s = P.start
    h, nxt = _distance_to_goal(P)
    if not np.isfinite(h[s]):
        raise NoRouteError(_unreachable_reason(P))
    guide = _guide_path(P, nxt)
    upper = _walk_cost(P, guide)

    if _astar_kernel.loaded() or (P.n_turns >= KERNEL_MIN_TURNS and _astar_kernel.available()):
        walk_cost, arcs = _astar_compiled(P, h, upper)
    else:
        valid_turn = _valid_turns(P, h)
        # a quick exact search in a band around the guide route tightens the cut-off of the full search
        band = _band(P, guide, rings=BAND_RINGS)
        upper_band, _ = _astar(P, h, valid_turn, upper, keep_nodes=band)
        walk_cost, arcs = _astar(P, h, valid_turn, min(upper, upper_band))
    nodes = _arcs_to_nodes(P, arcs)
    notes: list[str] = []
    hops = len(arcs)
    in_window = hops >= P.L_min and (P.L_max == 0 or hops <= P.L_max)
    bound = walk_cost + P.phi_len(hops)
    if not in_window:
        bound, nodes, layer_note = _length_window(P, _valid_turns(P, h), hops)
        notes.append(layer_note)

    simple = len(np.unique(nodes)) == len(nodes)
    if simple:
        objective = _walk_cost(P, nodes) + P.phi_len(len(nodes) - 1)
        status, optimal = "optimal", True
        gap = 0.0
    else:
        nodes = _cut_loops(nodes)
        objective = _walk_cost(P, nodes) + P.phi_len(len(nodes) - 1)
        gap = (objective - bound) / max(abs(objective), 1e-12)
        optimal = gap <= 1e-9
        status = "optimal" if optimal else "lower_bound"
        notes.append(
            f"the optimal walk revisits a cell; its objective {bound:.6g} is a lower bound and the route shown "
            f"is the walk with its loops cut ({objective:.6g}, gap {100 * gap:.3g}%)"
        )
    return SolveResult(
        solver="exact",
        nodes=np.asarray(nodes, dtype=np.int64),
        status=status,
        optimal=optimal,
        objective_reported=float(objective),
        bound=float(bound),
        gap=float(gap),
        solve_seconds=time.perf_counter() - t0,
        raw={"upper_bound_guide": float(upper), "walk_cost": float(walk_cost)},
        notes=tuple(notes),
    )


# ---------------------------------------------------------------------------- search pieces
def _distance_to_goal(P: RoutingProblem) -> tuple[FloatArray, IntArray]:
    """Exact cell-level distance to the goal using arc costs only (turns ignored), and next hops."""
    h, nxt = dijkstra(P.reverse_csr, directed=True, indices=P.goal, return_predecessors=True)
    return np.asarray(h, dtype=np.float64), np.asarray(nxt, dtype=np.int64)


def _guide_path(P: RoutingProblem, nxt: IntArray) -> IntArray:
    """The cell-level shortest path start->goal (a feasible route: an upper bound)."""
    nodes = [P.start]
    step = nxt.tolist()
    cur = P.start
    for _ in range(P.n_nodes):
        if cur == P.goal:
            break
        cur = step[cur]
        nodes.append(cur)
    return np.asarray(nodes, dtype=np.int64)


def _valid_turns(P: RoutingProblem, h: FloatArray) -> npt.NDArray[np.bool_]:
    """Transitions a simple s->g path may use: not out of the goal, not back into the start, goal reachable."""
    no_out = P.arc_v == P.goal  # per arc: a path stops at the goal
    no_in = (P.arc_v == P.start) | ~np.isfinite(h[P.arc_v])  # per arc: never re-enter the start
    return ~no_out[P.turn_a] & ~no_in[P.turn_b]


def _astar_compiled(P: RoutingProblem, h: FloatArray, upper: float) -> tuple[float, IntArray]:
    """The same search as :func:`_astar`, in the compiled kernel: it stops at the first goal arc settled."""
    s = P.start
    src = np.arange(P.arc_ptr[s], P.arc_ptr[s + 1], dtype=np.int64)
    slack = upper * (1 + 1e-9) + 1e-9 if np.isfinite(upper) else np.inf
    end, cost, pred = _astar_kernel.astar(P.turn_ptr, P.turn_b, P.turn_w, P.arc_cost, P.arc_v, h, src, s, P.goal,
                                          slack)
    if end < 0:  # cannot happen when upper is a real route; keep a clear error anyway
        raise NoRouteError(_unreachable_reason(P))
    chain = [int(end)]
    while pred[chain[-1]] >= 0:
        chain.append(int(pred[chain[-1]]))
    return float(cost), np.asarray(chain[::-1], dtype=np.int64)


def _band(P: RoutingProblem, route: IntArray, *, rings: int) -> npt.NDArray[np.bool_]:
    """Cells within ``rings`` steps of a route (vectorised breadth-first growth over the arcs)."""
    inside = np.zeros(P.n_nodes, dtype=bool)
    inside[route] = True
    for _ in range(rings):
        inside[P.arc_v[inside[P.arc_u]]] = True
    return inside


def _astar(
    P: RoutingProblem,
    h: FloatArray,
    valid: npt.NDArray[np.bool_],
    upper: float,
    *,
    keep_nodes: npt.NDArray[np.bool_] | None = None,
) -> tuple[float, IntArray]:
    """Shortest start->goal walk in the arc-expanded graph (A* via reduced costs and a cut-off).

    Only arc states that can lie on a walk no dearer than ``upper`` are searched; with
    ``keep_nodes`` the search is further restricted to arcs between those cells (the result
    is then a feasible walk, an upper bound, not the optimum).
    """
    m, s = P.n_arcs, P.start
    pot = h[P.arc_v]  # potential of each arc state (inf where the goal is unreachable)
    slack = upper * (1 + 1e-9) + 1e-9
    cost_pot = P.arc_cost + pot
    lo, hi = P.arc_ptr[s], P.arc_ptr[s + 1]
    src_arcs = np.arange(lo, hi, dtype=np.int64)
    src_ok = np.isfinite(pot[src_arcs]) & (P.arc_v[src_arcs] != s)
    if keep_nodes is None:
        # the whole arc-expanded graph in the problem's own turn CSR; excluded moves weigh inf
        with np.errstate(invalid="ignore"):
            red = cost_pot[P.turn_b] + P.turn_w - pot[P.turn_a]
        data_main = np.where(valid, np.maximum(red, 0.0), np.inf)
        del red
        indptr_main, indices_main = P.turn_csr
    else:
        keep_arc = keep_nodes[P.arc_u] & keep_nodes[P.arc_v] & np.isfinite(pot)
        arcs = np.flatnonzero(keep_arc)
        cnt = P.turn_ptr[arcs + 1] - P.turn_ptr[arcs]
        first = np.repeat(P.turn_ptr[arcs] - (np.cumsum(cnt) - cnt), cnt)
        tids = first + np.arange(int(cnt.sum()), dtype=np.int64)
        tids = tids[valid[tids] & keep_arc[P.turn_b[tids]]]
        a, b = P.turn_a[tids], P.turn_b[tids]
        data_main = np.maximum(cost_pot[b] + P.turn_w[tids] - pot[a], 0.0)
        counts = np.bincount(a, minlength=m)
        indptr_main = np.zeros(m + 1, dtype=np.int32)
        np.cumsum(counts, out=indptr_main[1:])
        indices_main = b.astype(np.int32)
        src_ok &= keep_arc[src_arcs]
    src_arcs = src_arcs[src_ok]
    src_red = np.maximum(cost_pot[src_arcs] - h[s], 0.0)
    indptr = np.concatenate([indptr_main, [indptr_main[-1] + len(src_arcs)]]).astype(np.int32)
    indices = np.concatenate([indices_main, src_arcs.astype(np.int32)])
    data = np.concatenate([data_main, src_red])
    del data_main
    M = csr_matrix((data, indices, indptr), shape=(m + 1, m + 1))
    limit = slack - h[s]
    dist, pred = dijkstra(M, directed=True, indices=m, return_predecessors=True, limit=limit)
    goal_arcs = P.in_arcs[P.in_ptr[P.goal]:P.in_ptr[P.goal + 1]]
    true = dist[goal_arcs] + h[s]
    best = int(np.argmin(true))
    if not np.isfinite(true[best]):  # cannot happen when upper is a real route; keep a clear error anyway
        raise NoRouteError(_unreachable_reason(P))
    chain = [int(goal_arcs[best])]
    while True:
        p = int(pred[chain[-1]])
        if p == m or p < 0:
            break
        chain.append(p)
    return float(true[best]), np.asarray(chain[::-1], dtype=np.int64)


def _length_window(P: RoutingProblem, valid: npt.NDArray[np.bool_], plain_hops: int) -> tuple[float, IntArray, str]:
    """min over h of (cheapest walk of exactly h arcs + Phi_len(h)), by hop layers."""
    m, s, g = P.n_arcs, P.start, P.goal
    a, b = P.turn_a[valid], P.turn_b[valid]
    wt = P.arc_cost[b] + P.turn_w[valid]
    order = np.argsort(b, kind="stable")
    a, b, wt = a[order], b[order], wt[order]
    heads, first = np.unique(b, return_index=True)
    goal_arcs = P.in_arcs[P.in_ptr[g] : P.in_ptr[g + 1]]
    lo, hi = P.arc_ptr[s], P.arc_ptr[s + 1]
    D = np.full(m, np.inf)
    D[lo:hi] = P.arc_cost[lo:hi]
    D[P.arc_v == s] = np.inf
    c_min = float(P.arc_cost.min())
    best_obj, best_h, best_end = np.inf, -1, -1
    preds: list[npt.NDArray[np.int32]] = []
    too_long = P.L_max and plain_hops > P.L_max
    h_max = plain_hops if too_long else MAX_HOP_LAYERS
    hop = 1
    while True:
        k = int(np.argmin(D[goal_arcs])) if len(goal_arcs) else -1
        cand = float(D[goal_arcs[k]]) + P.phi_len(hop) if k >= 0 else np.inf
        if cand < best_obj:
            best_obj, best_h, best_end = cand, hop, int(goal_arcs[k])
        if hop >= h_max:
            break
        if hop >= P.L_min and (hop + 1) * c_min >= best_obj:
            break
        vals = D[a] + wt
        newD = np.full(m, np.inf)
        newD[heads] = np.minimum.reduceat(vals, first)
        hit = np.isfinite(vals) & (vals == newD[b])
        pl = np.full(m, -1, dtype=np.int32)
        pl[b[hit]] = a[hit]
        preds.append(pl)
        D = newD
        hop += 1
    note = f"length window [{P.L_min}, {P.L_max or 'inf'}] arcs: unconstrained optimum had {plain_hops}; "
    if not np.isfinite(best_obj):
        raise NoRouteError("no route satisfies the length window; widen L_min/L_max or set W_len = 0")
    if best_h == hop and hop >= MAX_HOP_LAYERS:
        note += f"search stopped at {MAX_HOP_LAYERS} arcs. "
    chain = [best_end]
    for k in range(best_h - 1, 0, -1):
        chain.append(int(preds[k - 1][chain[-1]]))
    arcs = np.asarray(chain[::-1], dtype=np.int64)
    note += f"best has {best_h} arcs (searched 1..{hop})"
    return best_obj, _arcs_to_nodes(P, arcs), note


# ---------------------------------------------------------------------------- helpers
def _arcs_to_nodes(P: RoutingProblem, arcs: IntArray) -> IntArray:
    return np.concatenate([[P.arc_u[arcs[0]]], P.arc_v[arcs]]).astype(np.int64)


def _walk_cost(P: RoutingProblem, nodes: IntArray) -> float:
    """sum arc costs + sum turn weights of a node sequence (inf if it uses a missing arc/turn)."""
    arcs = P.arc_index(nodes[:-1], nodes[1:])
    if np.any(arcs < 0):
        return float("inf")
    total = float(P.arc_cost[arcs].sum())
    if len(arcs) > 1:
        t = P.turn_index(arcs[:-1], arcs[1:])
        if np.any(t < 0):
            return float("inf")
        total += float(P.turn_w[t].sum())
    return total


def _cut_loops(nodes: IntArray) -> IntArray:
    """Remove every cycle from a walk so each cell appears once (keeps first arrival, last departure)."""
    out: list[int] = []
    pos: dict[int, int] = {}
    for v in map(int, nodes):
        if v in pos:
            cut = pos[v]
            for w in out[cut + 1 :]:
                del pos[w]
            del out[cut + 1 :]
        else:
            pos[v] = len(out)
            out.append(v)
    return np.asarray(out, dtype=np.int64)


def _unreachable_reason(P: RoutingProblem) -> str:
    labels = components(P)
    ls, lg = labels[P.start], labels[P.goal]
    size = np.bincount(labels)
    ice = P.meta.get("ice_limit") or {}
    if ls != lg and ice.get("connected_without_limit") and ice.get("message"):
        return str(ice["message"])
    if ls != lg and ice.get("connected_without_limit"):
        return (
            f"the goal is ice-blocked: with the vessel limit max_thick_m = {ice['max_thick_m']:g} m, "
            f"{ice['closed_arcs']} arcs through thicker ice are closed and every water path from the start to "
            f"the goal crosses one; raise max_thick_m (0 = no limit) or pick another day or goal"
        )
    if ls != lg:
        return (
            f"the goal cannot be reached from the start: they lie in separate water bodies of the grid "
            f"({size[ls]} and {size[lg]} sea cells) divided by land or by the AOI boundary; widen the AOI "
            f"or move the start/goal"
        )
    return "the goal cannot be reached from the start: every connecting arc is excluded (pruned or blocked)"
