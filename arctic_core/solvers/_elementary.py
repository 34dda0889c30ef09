"""Simple routes from the exact solver's walk bound: hop-indexed labels with decremental state-space relaxation."""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any

import numpy as np
from scipy.sparse.csgraph import dijkstra

from arctic_core import _jit
from arctic_core._types import BoolArray, FloatArray, IntArray
from arctic_core.routing.problem import RoutingProblem

#: Critical cells a label can remember (63 a mask word).
MAX_CRITICAL = 63 * 16
#: Largest completion table (hop layers x arcs, float32 entries) the search builds (~320 MB).
MAX_TABLE_ENTRIES = 80_000_000
#: Labels one hop layer may generate before the search gives up (memory guard).
MAX_LAYER_LABELS = 6_000_000
#: Turns one call of the table kernel visits (layers per call = this / turns), so the deadline is checked between.
TABLE_CHUNK = 20_000_000
#: The completion table covers walks up to this much above the walk bound at first (grown when needed).
TABLE_MARGIN = 0.02
#: First cut-off above the current lower bound, relative; doubled while no relaxed walk lies below it.
FIRST_STEP = 2e-4
#: First cut-off of the heuristic incumbent above the walk bound, relative (doubled while it finds nothing).
HEURISTIC_MARGIN = 2e-3
#: Seconds (at most a tenth of the budget) the relaxations run before the heuristic incumbent is built.
HEURISTIC_AFTER_S = 1.0
#: Goal labels of one hop layer (cheapest first) checked for a simple route.
SIMPLE_CHECKS = 16
#: Relative tolerance of "the bound meets the best route" (certified).
CERT_RTOL = 1e-9


@dataclasses.dataclass(frozen=True)
class Elementary:
    """Outcome of :func:`solve`: the best simple route found, a lower bound and whether they meet."""

    nodes: IntArray | None  # best simple route found (None: none)
    objective: float  # its objective (inf without one)
    bound: float  # proven lower bound on every simple route
    certified: bool
    reason: str  # "certified", or why the search stopped: "time", "labels", "critical", "table"
    walk_bound: float  # min over walks (the relaxation without memory)
    walk: IntArray  # its arcs
    stats: dict[str, Any]


# ---------------------------------------------------------------------------- kernels (numba when available)
def _table_impl(B, nxt, k_top, k_low, move_w, turn_ptr, turn_b, goal_arc, lo, hi, phi):  # type: ignore[no-untyped-def]
    """Rows k_top down to k_low of B[k, a], the cheapest completion (later moves + Phi_len of the final hop count)
    of a walk of k arcs ending in arc a; ``nxt`` holds row k_top + 1 in float64 on entry, row k_low on return.

    Only layers lo[a] <= k <= hi[a] are computed (a walk needs at least as many arcs as the hop distances from
    the start and to the goal allow); the rest are inf. Rows are exact in float64 and stored in float32
    rounded down, so every entry stays a lower bound.
    """
    m = goal_arc.shape[0]
    n_layers = B.shape[0] - 1
    cur = np.empty(m)
    down = 1.0 - 2.5e-7
    for k in range(k_top, k_low - 1, -1):
        for a in range(m):
            best = np.inf
            if lo[a] <= k <= hi[a]:
                if goal_arc[a]:
                    best = phi[k]
                elif k < n_layers:
                    for t in range(turn_ptr[a], turn_ptr[a + 1]):
                        best = min(best, move_w[t] + nxt[turn_b[t]])
            cur[a] = best
            B[k, a] = best * down
        nxt[:] = cur


def _move(t, c, move_w, turn_b, brow, cap):  # type: ignore[no-untyped-def]
    """(arc, cost) of move t from a label of cost c; arc -1 when the move is barred or its completion exceeds cap."""
    w = move_w[t]
    if w == np.inf:
        return -1, np.inf
    b = turn_b[t]
    x = c + w
    if x + brow[b] > cap:
        return -1, x
    return b, x


def _extend_impl(cur_arc, cur_mask, cur_cost, brow, turn_ptr, turn_b, move_w, arc_v, node_bit, reach, cap,
                 max_out):  # type: ignore[no-untyped-def]
    """Extend one hop layer of labels by every allowed move, prune by ``cost + B <= cap``, drop dominated labels.

    A label is (last arc, mask of critical cells visited or out of reach, cost); masks are rows of int64 words,
    63 cells a word. A move into a critical cell already in the mask is refused. Label p dominates q at the
    same arc when cost_p <= cost_q and mask_p is a subset of mask_q. Returns the survivors grouped by arc,
    with the index of their parent label, and -1 as count when ``max_out`` labels would be exceeded.
    """
    nb = reach.shape[0]
    nw = cur_mask.shape[1]
    total = 0
    for i in range(cur_arc.shape[0]):
        a = cur_arc[i]
        total += turn_ptr[a + 1] - turn_ptr[a]
    total = min(total, max_out)
    c_arc = np.empty(total, dtype=np.int64)
    c_mask = np.empty((total, nw), dtype=np.int64)
    c_cost = np.empty(total, dtype=np.float64)
    c_par = np.empty(total, dtype=np.int64)
    j = 0
    for i in range(cur_arc.shape[0]):
        a = cur_arc[i]
        c = cur_cost[i]
        for t in range(turn_ptr[a], turn_ptr[a + 1]):
            b, x = _move(t, c, move_w, turn_b, brow, cap)
            if b < 0:
                continue
            v = arc_v[b]
            bit = node_bit[v]
            if bit >= 0 and (cur_mask[i, bit // 63] >> np.int64(bit % 63)) & 1:
                continue
            if j == total:
                return c_arc[:0], c_mask[:0], c_cost[:0], c_par[:0], -1
            for q in range(nw):
                c_mask[j, q] = cur_mask[i, q]
            if bit >= 0:
                c_mask[j, bit // 63] |= np.int64(1) << np.int64(bit % 63)
            for q in range(nb):
                if x + reach[q, v] > cap:  # cell q can no longer be reached within the cut-off: as good as visited
                    c_mask[j, q // 63] |= np.int64(1) << np.int64(q % 63)
            c_arc[j] = b
            c_cost[j] = x
            c_par[j] = i
            j += 1
    order = np.argsort(c_cost[:j], kind="mergesort")
    order = order[np.argsort(c_arc[:j][order], kind="mergesort")]
    keep = np.zeros(j, dtype=np.bool_)
    n_keep = 0
    s = 0
    while s < j:
        a = c_arc[order[s]]
        e = s
        while e < j and c_arc[order[e]] == a:
            e += 1
        for p in range(s, e):
            ip = order[p]
            dominated = False
            for q in range(s, p):
                iq = order[q]
                if keep[iq]:
                    sub = True
                    for r in range(nw):
                        if c_mask[iq, r] & ~c_mask[ip, r]:
                            sub = False
                            break
                    if sub:
                        dominated = True
                        break
            if not dominated:
                keep[ip] = True
                n_keep += 1
        s = e
    sel = order[keep[order]]
    return c_arc[sel], c_mask[sel], c_cost[sel], c_par[sel], n_keep


def _simple_layer_impl(cur, cur_cost, flat_arc, flat_par, brow, turn_ptr, turn_b, move_w, arc_v, cap, best,
                       best_par, stamp):  # type: ignore[no-untyped-def]
    """One hop layer of the heuristic search over simple prefixes: per arc the cheapest extension of a label whose
    route does not already hold the arc's head. Labels go cheapest first; a label's route is stamped into
    ``stamp`` (per cell, the label id) only when one of its moves would improve an arc. ``best``/``best_par``
    are scratch per arc (inf / -1 on entry); returns the arcs reached, their costs and parents, and resets them.
    """
    order = np.argsort(cur_cost, kind="mergesort")
    for oi in range(order.shape[0]):
        i = order[oi]
        gid = cur[i]
        c = cur_cost[i]
        a = flat_arc[gid]
        marked = False
        for t in range(turn_ptr[a], turn_ptr[a + 1]):
            b, x = _move(t, c, move_w, turn_b, brow, cap)
            if b < 0 or x >= best[b]:
                continue
            if not marked:
                g = gid
                while g >= 0:
                    stamp[arc_v[flat_arc[g]]] = gid
                    g = flat_par[g]
                marked = True
            if stamp[arc_v[b]] != gid:
                best[b] = x
                best_par[b] = gid
    n = 0
    for b in range(best.shape[0]):
        if best[b] < np.inf:
            n += 1
    arcs = np.empty(n, dtype=np.int64)
    costs = np.empty(n)
    pars = np.empty(n, dtype=np.int64)
    j = 0
    for b in range(best.shape[0]):
        if best[b] < np.inf:
            arcs[j] = b
            costs[j] = best[b]
            pars[j] = best_par[b]
            best[b] = np.inf
            best_par[b] = -1
            j += 1
    return arcs, costs, pars


_KERNELS: dict[str, Any] = {}


def _kernels() -> dict[str, Any]:
    """The kernels, compiled by numba once per process (cached on disk); plain Python without numba."""
    if not _KERNELS:
        impls = (_table_impl, _extend_impl, _simple_layer_impl)
        kernels = _jit.compile_kernels(globals(), (_move,), *impls)
        _KERNELS.update(zip(("table", "extend", "simple_layer"), kernels or impls, strict=True))
        _KERNELS["compiled"] = kernels is not None
    return _KERNELS


# ---------------------------------------------------------------------------- the search
class _Search:
    """Hop-indexed label setting over walks that visit each critical cell at most once (a relaxation of R(Θ))."""

    def __init__(self, P: RoutingProblem, move_w: FloatArray, src: IntArray, h: FloatArray, plain_cost: float,
                 deadline: float) -> None:
        self.P, self.move_w, self.src, self.h, self.deadline = P, move_w, src, h, deadline
        self.plain_cost = plain_cost  # the cheapest walk without Phi_len: no walk costs less
        self.K = _kernels()
        self.c_min = float(P.arc_cost.min())
        self.goal_arc: BoolArray = P.arc_v == P.goal
        self.B: Any = None
        self.table_cap = -math.inf
        self.critical: list[int] = []
        self.node_bit = np.full(P.n_nodes, -1, dtype=np.int64)
        self.reach = np.zeros((0, P.n_nodes))
        self.labels = 0
        self.searches = 0
        # per arc: fewest arcs of a walk from the start ending in it, fewest arcs after it to the goal
        hop_s = dijkstra(P.forward_csr, directed=True, indices=P.start, unweighted=True)
        hop_g = dijkstra(P.reverse_csr, directed=True, indices=P.goal, unweighted=True)
        big = np.iinfo(np.int64).max // 4
        self.hops_from = np.where(np.isfinite(hop_s[P.arc_v]), hop_s[P.arc_v], big).astype(np.int64)
        self.hops_to = np.where(np.isfinite(hop_g[P.arc_v]), hop_g[P.arc_v], big).astype(np.int64)

    def ensure_table(self, cap: float) -> str:
        """Build the completion table for walks worth up to ``cap``: "ok", "table" (too large) or "time"."""
        if cap <= self.table_cap:
            return "ok"
        n_layers = self.layers_for(cap)
        if (n_layers + 1) * self.P.n_arcs > MAX_TABLE_ENTRIES:
            return "table"
        phi = np.array([self.P.phi_len(k) for k in range(n_layers + 1)])
        B = np.empty((n_layers + 1, self.P.n_arcs), dtype=np.float32)
        nxt = np.full(self.P.n_arcs, np.inf)
        chunk = max(1, TABLE_CHUNK // max(self.P.n_turns, 1))
        for top in range(n_layers, -1, -chunk):
            if time.perf_counter() > self.deadline:
                self.B, self.table_cap = None, -math.inf
                return "time"
            self.K["table"](B, nxt, top, max(0, top - chunk + 1), self.move_w, self.P.turn_ptr, self.P.turn_b,
                            self.goal_arc, self.hops_from, n_layers - self.hops_to, phi)
        self.B, self.table_cap = B, cap
        return "ok"

    def layers_for(self, cap: float) -> int:
        """Hop layers holding every walk worth <= ``cap``: h * min(arc cost) <= cap, plain cost + Phi_len(h) <= cap."""
        n = int(cap / self.c_min) + 1
        P = self.P
        if P.L_max and P.W_len > 0:
            over = math.sqrt(max(0.0, cap - self.plain_cost) / P.W_len)
            n = min(n, P.L_max + int(over) + 1)
        return max(n, 1)

    def walk_bound(self) -> tuple[float, IntArray]:
        """The walk bound read off the table, min over start arcs of c + B[1], and a walk attaining it."""
        B, P = self.B, self.P
        vals = P.arc_cost[self.src] + B[1, self.src]
        if not len(vals) or not np.isfinite(vals.min()):
            return math.inf, np.zeros(0, dtype=np.int64)
        a = int(self.src[int(np.argmin(vals))])
        chain = [a]
        k = 1
        while not self.goal_arc[a] and k < B.shape[0] - 1:
            t = np.arange(P.turn_ptr[a], P.turn_ptr[a + 1])
            nxt = self.move_w[t] + B[k + 1, P.turn_b[t]]
            if not len(t) or not np.isfinite(nxt.min()):
                break
            a = int(P.turn_b[t[int(np.argmin(nxt))]])
            chain.append(a)
            k += 1
        return float(vals.min()), np.asarray(chain, dtype=np.int64)

    def add_critical(self, cells: list[int]) -> bool:
        """Track ``cells`` in every label's mask; False when that exceeds :data:`MAX_CRITICAL`."""
        new = [c for c in dict.fromkeys(cells) if self.node_bit[c] == -1]
        if len(self.critical) + len(new) > MAX_CRITICAL:
            return False
        if new:
            d = dijkstra(self.P.reverse_csr, directed=True, indices=new)  # row q: distance of every cell to new[q]
            self.reach = np.vstack([self.reach, np.atleast_2d(d) + self.h[new][:, None]])
            for c in new:
                self.node_bit[c] = len(self.critical)
                self.critical.append(c)
        return True

    def run(self, cap: float, upper: float) -> dict[str, Any]:
        """Every label of R(Θ) with cost + completion bound <= ``cap``: the cheapest relaxed walk and simple route.

        Returns a dict: ``status`` ("done", "time", "labels"), ``value``/``arcs`` of the cheapest relaxed walk
        (inf/None when none is within the cut-off) and ``simple_value``/``simple_arcs`` of the cheapest goal
        label whose route is simple and cheaper than ``upper``.
        """
        P, B = self.P, self.B
        node_bit, reach, critical = self.node_bit, self.reach, self.critical
        self.searches += 1
        tol = cap + 1e-9 * max(1.0, abs(cap))
        out: dict[str, Any] = {"status": "done", "value": math.inf, "arcs": None, "simple_value": upper,
                               "simple_arcs": None}
        arcs = self.src[P.arc_cost[self.src] + B[1, self.src] <= tol]
        cost = P.arc_cost[arcs].astype(np.float64)
        mask = np.zeros((len(arcs), max(1, -(-len(critical) // 63))), dtype=np.int64)
        for q, _ in enumerate(critical):
            hit = (node_bit[P.arc_v[arcs]] == q) | (cost + reach[q, P.arc_v[arcs]] > tol)
            mask[hit, q // 63] |= np.int64(1) << np.int64(q % 63)
        layers: list[tuple[IntArray, IntArray]] = [(arcs, np.full(len(arcs), -1, dtype=np.int64))]
        k = 1
        n_layers = B.shape[0] - 1
        while len(arcs):
            self.labels += len(arcs)
            self._goal_labels(layers, arcs, cost, k, out)
            if k >= n_layers:
                break
            if time.perf_counter() > self.deadline:
                out["status"] = "time"
                break
            arcs, mask, cost, par, n = self.K["extend"](arcs, mask, cost, B[k + 1], P.turn_ptr, P.turn_b,
                                                        self.move_w, P.arc_v, node_bit, reach, tol,
                                                        MAX_LAYER_LABELS)
            if n < 0:
                out["status"] = "labels"
                break
            layers.append((arcs, par))
            k += 1
        return out

    def simple_routes(self, cap: float) -> tuple[float, IntArray] | None:
        """A heuristic simple route: hop layers keeping, per arc, the cheapest label whose route is simple.

        Every label is a simple path from the start, so the cheapest goal label (+ Phi_len) is a simple route;
        pruned by the completion bound at ``cap``. None when no label reaches the goal.
        """
        P, B = self.P, self.B
        m = P.n_arcs
        arcs = self.src[P.arc_cost[self.src] + B[1, self.src] <= cap]
        flat_arc = np.zeros(max(1024, 4 * m), dtype=np.int64)
        flat_par = np.full(len(flat_arc), -1, dtype=np.int64)
        n = len(arcs)
        flat_arc[:n] = arcs
        cur, cost = np.arange(n, dtype=np.int64), P.arc_cost[arcs].astype(np.float64)
        best_sc, best_par = np.full(m, np.inf), np.full(m, -1, dtype=np.int64)
        stamp = np.full(P.n_nodes, -1, dtype=np.int64)
        found: tuple[float, int] | None = None
        for k in range(1, B.shape[0]):
            if not len(cur) or time.perf_counter() > self.deadline:
                break
            goal = np.flatnonzero(self.goal_arc[flat_arc[cur]])
            if goal.size:
                i = goal[int(np.argmin(cost[goal]))]
                val = float(cost[i]) + P.phi_len(k)
                if found is None or val < found[0]:
                    found = (val, int(cur[i]))
            if k == B.shape[0] - 1:
                break
            nxt, cost, par = self.K["simple_layer"](cur, cost, flat_arc, flat_par, B[k + 1], P.turn_ptr, P.turn_b,
                                                    self.move_w, P.arc_v, cap, best_sc, best_par, stamp)
            self.labels += len(nxt)
            if n + len(nxt) > len(flat_arc):
                grow = max(len(flat_arc), len(nxt))
                flat_arc = np.concatenate([flat_arc, np.zeros(grow, dtype=np.int64)])
                flat_par = np.concatenate([flat_par, np.full(grow, -1, dtype=np.int64)])
            flat_arc[n : n + len(nxt)] = nxt
            flat_par[n : n + len(nxt)] = par
            cur = np.arange(n, n + len(nxt), dtype=np.int64)
            n += len(nxt)
        if found is None:
            return None
        chain, g = [], found[1]
        while g >= 0:
            chain.append(int(flat_arc[g]))
            g = int(flat_par[g])
        return found[0], _nodes(P, np.asarray(chain[::-1], dtype=np.int64))

    def _goal_labels(self, layers: list[tuple[IntArray, IntArray]], arcs: IntArray, cost: FloatArray, k: int,
                     out: dict[str, Any]) -> None:
        at_goal = np.flatnonzero(self.goal_arc[arcs])
        if not at_goal.size:
            return
        vals = cost[at_goal] + self.P.phi_len(k)
        for i in at_goal[np.argsort(vals, kind="stable")][:SIMPLE_CHECKS]:
            val = float(cost[i]) + self.P.phi_len(k)
            if val >= out["value"] and val >= out["simple_value"]:
                break
            chain = _trace(layers, int(i))
            if val < out["value"]:
                out["value"], out["arcs"] = val, chain
            if val < out["simple_value"] and _is_simple(self.P, chain):
                out["simple_value"], out["simple_arcs"] = val, chain


def _trace(layers: list[tuple[IntArray, IntArray]], i: int) -> IntArray:
    """The arcs of label ``i`` of the last layer, first arc first."""
    chain = []
    for arcs, par in reversed(layers):
        chain.append(int(arcs[i]))
        i = int(par[i])
    return np.asarray(chain[::-1], dtype=np.int64)


def _nodes(P: RoutingProblem, arcs: IntArray) -> IntArray:
    return np.concatenate([[P.arc_u[arcs[0]]], P.arc_v[arcs]]).astype(np.int64)


def _is_simple(P: RoutingProblem, arcs: IntArray) -> bool:
    return len(np.unique(_nodes(P, arcs))) == len(arcs) + 1


def _repeats(P: RoutingProblem, arcs: IntArray) -> list[int]:
    u, c = np.unique(_nodes(P, arcs), return_counts=True)
    return [int(x) for x in u[c > 1]]


# ---------------------------------------------------------------------------- the driver
def solve(
    P: RoutingProblem,
    move_w: FloatArray,
    src: IntArray,
    h: FloatArray,
    *,
    plain_cost: float,
    plain_hops: int,
    walk: IntArray | None = None,
    deadline: float,
) -> Elementary:
    """The cheapest simple route, certified, or the best found by the deadline with a proven lower bound.

    The relaxation without memory is the walk bound: the cheapest walk (cells may repeat) plus Phi_len of its
    hop count, read off the completion table B[k, a] (cheapest finish of a walk of k arcs ending in arc a, one
    backward pass per hop layer); when its walk is simple it is the optimum. Otherwise a decremental state-space
    relaxation over hop-indexed labels: R(Θ) allows walks that visit each *critical* cell of Θ at most once (a
    label carries a mask of the critical cells it visited; a cheaper label with a smaller mask at the same arc
    and hop count dominates). Its optimum is a lower bound on every simple route, and the optimum when it is
    a simple route. Θ starts as the cells the walk revisits and grows by those each relaxed optimum revisits.
    Each relaxation is searched below a cut-off (cost so far + B <= cap); finding nothing there proves that
    the bound rises to it, so the cut-off climbs from the bound in doubling steps until it meets the best
    simple route found (a simple goal label, the heuristic incumbent or the walk with its loops cut), which
    is then certified.

    ``move_w``, ``src``, ``h``: the moves of the arc-expanded graph (arc cost + turn weight, inf where not
    allowed), the start arcs and the cell-level distance to the goal. ``plain_cost``, ``plain_hops``: cost
    (without Phi_len) and arcs of the plain A* walk; ``walk``: that walk when it already lies inside the
    window. ``deadline``: ``time.perf_counter()`` value at which the search stops and reports what it has.
    """
    t0 = time.perf_counter()
    S = _Search(P, move_w, src, h, plain_cost, deadline)
    if walk is not None:
        bound = plain_cost + P.phi_len(len(walk))
    else:
        # a first guess of the walk bound sizes the table: the plain walk's cost per arc over the window's minimum
        guess = plain_cost * max(1.0, P.L_min / max(plain_hops, 1)) + P.phi_len(max(P.L_min, plain_hops))
        built = S.ensure_table(guess * (1 + 2 * TABLE_MARGIN))
        if built != "ok":
            return _give_up(P, S, math.inf, None, built, t0)
        bound, walk = S.walk_bound()
        while not np.isfinite(bound) or bound * (1 + TABLE_MARGIN) > S.table_cap:  # the guess was too low
            built = S.ensure_table(2 * S.table_cap if not np.isfinite(bound) else bound * (1 + TABLE_MARGIN))
            if built != "ok":
                return _give_up(P, S, bound, walk, built, t0)
            bound, walk = S.walk_bound()
    if _is_simple(P, walk):
        value = route_value(P, _nodes(P, walk))
        return Elementary(_nodes(P, walk), value, value, True, "certified", bound, walk, _stats(S, t0))
    built = S.ensure_table(bound * (1 + TABLE_MARGIN))
    if built != "ok":
        return _give_up(P, S, bound, walk, built, t0)
    cut = _cut_loops(_nodes(P, walk))
    upper, best_nodes = route_value(P, cut), cut
    lower = bound
    reason = "certified"
    step = FIRST_STEP * max(abs(bound), 1.0)
    if not S.add_critical(_repeats(P, walk)):
        reason = "critical"
    # the heuristic incumbent runs once the relaxations have had a short head start (most windows certify
    # before), and at the latest when they reach half the budget
    heuristic_at = t0 + min(HEURISTIC_AFTER_S, 0.1 * (deadline - t0))
    S.deadline = t0 + 0.5 * (deadline - t0)
    while reason == "certified" and upper > lower + CERT_RTOL * max(abs(upper), 1.0):
        if S.deadline < deadline and time.perf_counter() >= heuristic_at:
            S.deadline = deadline
            upper, best_nodes = _heuristic(S, lower, upper, best_nodes)
            continue
        cap = min(upper, lower + step)
        built = S.ensure_table(min(upper, max(cap, bound * (1 + TABLE_MARGIN))))
        if built != "ok":
            reason = built
            break
        cap = min(cap, S.table_cap)
        res = S.run(cap, upper)
        if res["simple_arcs"] is not None and res["simple_value"] < upper:
            upper, best_nodes = res["simple_value"], _nodes(P, res["simple_arcs"])
        if res["status"] == "time" and S.deadline < deadline:
            heuristic_at = t0  # half the budget spent: the heuristic now, then this relaxation again
            continue
        if res["status"] != "done":
            reason = res["status"]
            break
        if res["arcs"] is None:  # nothing of R(Θ) at or below the cut-off: the bound rises to it
            lower = max(lower, cap)
            step *= 2.0
            continue
        lower = max(lower, res["value"])
        if _is_simple(P, res["arcs"]):
            upper, best_nodes = res["value"], _nodes(P, res["arcs"])
            break
        if not S.add_critical(_repeats(P, res["arcs"])):
            reason = "critical"
    certified = upper <= lower + CERT_RTOL * max(abs(upper), 1.0)
    if certified:
        lower, reason = upper, "certified"
    return Elementary(best_nodes, float(upper), float(lower), certified, reason, bound, walk, _stats(S, t0))


def _heuristic(S: _Search, lower: float, upper: float, best: IntArray) -> tuple[float, IntArray]:
    """The heuristic incumbent (:meth:`_Search.simple_routes`), tight cut-off first, doubled while it finds none."""
    margin = HEURISTIC_MARGIN
    while time.perf_counter() < S.deadline:
        cap = min(upper, S.table_cap, lower * (1 + margin))
        found = S.simple_routes(cap)
        if found is not None and found[0] < upper:
            upper, best = found
        if found is not None or cap >= min(upper, S.table_cap):
            break
        margin *= 2
    return upper, best


def _give_up(P: RoutingProblem, S: _Search, bound: float, walk: IntArray | None, reason: str,
             t0: float) -> Elementary:
    """No table (too large, or out of time): no search; the walk bound if known, else the plain walk cost."""
    lower = bound if np.isfinite(bound) else S.plain_cost  # Phi_len >= 0: no route costs less than the plain walk
    w = np.zeros(0, dtype=np.int64) if walk is None else walk
    return Elementary(None, math.inf, lower, False, reason, bound, w, _stats(S, t0))


def _stats(S: _Search, t0: float) -> dict[str, Any]:
    return {"relaxations": S.searches, "critical_cells": len(S.critical), "labels": S.labels,
            "table_layers": 0 if S.B is None else S.B.shape[0] - 1, "seconds": time.perf_counter() - t0,
            "compiled": bool(S.K["compiled"])}


def route_value(P: RoutingProblem, nodes: IntArray) -> float:
    """Objective of a node sequence: arc costs + turn weights + Phi_len (inf if it uses a missing arc or turn)."""
    arcs = P.arc_index(nodes[:-1], nodes[1:])
    if np.any(arcs < 0):
        return math.inf
    total = float(P.arc_cost[arcs].sum())
    if len(arcs) > 1:
        t = P.turn_index(arcs[:-1], arcs[1:])
        if np.any(t < 0):
            return math.inf
        total += float(P.turn_w[t].sum())
    return total + P.phi_len(len(arcs))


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
