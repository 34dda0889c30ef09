"""cqm-local's window search: stretches of the incumbent route re-solved as BQMs by dwave-samplers."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from arctic_core._types import FloatArray, IntArray
from arctic_core.errors import NoRouteError
from arctic_core.routing.corridor import restrict_problem
from arctic_core.routing.problem import RoutingProblem
from arctic_core.solvers import _hierarchy as hier

if TYPE_CHECKING:
    from arctic_core.routing.model import RoutingModel

#: Default window kinds: (lo, hi, side, arcs) = cells at ring distance lo..hi of a stretch of ``arcs`` arcs.
DEFAULT_WINDOWS = ((0, 1, 0, 40), (0, 1, 3, 40), (0, 1, 4, 40), (0, 2, 0, 24))
#: Stretch-length factors of the extra passes once the windows have converged (shifted window ends).
_RESHUFFLE = (0.6, 1.5, 0.8, 1.25)
#: Seconds per unit of tree-decomposition work (sum of 2^bag over the elimination) before any window ran.
_TREE_RATE0 = 4e-7


def window_bqm(S: RoutingProblem, lagrange: float) -> tuple[RoutingModel, Any, Any]:
    """(window CQM, its BQM via ``dimod.cqm_to_bqm`` without the non-binding ``in[v] <= 1`` rows, the inverter)."""
    import dimod

    from arctic_core.routing.model import build_cqm

    W = build_cqm(S, flow_vartype="NONE", cycle_cuts=False)
    relaxed = dimod.ConstrainedQuadraticModel()
    obj = W.cqm.objective
    qm = dimod.QuadraticModel()
    for v in obj.variables:
        qm.add_variable(obj.vartype(v), v, lower_bound=obj.lower_bound(v), upper_bound=obj.upper_bound(v))
    qm.add_linear_from(obj.iter_linear())
    qm.add_quadratic_from(obj.iter_quadratic())
    qm.offset = obj.offset
    relaxed.set_objective(qm)
    for lab, c in W.cqm.constraints.items():
        if str(lab).startswith("in[") and c.sense is dimod.sym.Sense.Le:
            continue
        relaxed.add_constraint_from_iterable(list(c.lhs.iter_linear()), c.sense, c.rhs - c.lhs.offset, label=lab)
    bqm, invert = dimod.cqm_to_bqm(relaxed, lagrange_multiplier=float(lagrange))
    return W, bqm, invert


def flow_bqm(S: RoutingProblem, lagrange: float, price: float = 0.0) -> Any:
    """The BQM of :func:`window_bqm` for a problem without a length window, built directly (labels = arc ids).

    Objective sum c x + sum omega x_a x_b plus ``lagrange`` times the squared residual of every
    row the x-only CQM keeps in its BQM: ``flow[v]`` (out - in = b_v) for every node with an
    arc, ``out[s] == 1`` and ``in[g] == 1``. Same energies as ``window_bqm``'s (tested). ``price`` is
    added to every arc's cost (a priced length window; arc costs may then be < 0).
    """
    import dimod

    nodes = np.unique(np.concatenate([S.arc_u, S.arc_v, [S.start, S.goal]]))
    arcs = np.arange(S.n_arcs, dtype=np.int64)
    # incidence entries (row, arc, sign): flow rows of tail (+1) and head (-1), then out[s], in[g]
    n = S.n_nodes
    row = np.concatenate([S.arc_u, S.arc_v, np.full(S.n_arcs, n), np.full(S.n_arcs, n + 1)])
    arc = np.concatenate([arcs, arcs, arcs, arcs])
    sgn = np.concatenate([np.ones(S.n_arcs), -np.ones(S.n_arcs), np.ones(S.n_arcs), np.ones(S.n_arcs)])
    keep = np.ones(len(row), dtype=bool)
    keep[2 * S.n_arcs : 3 * S.n_arcs] = S.arc_u == S.start
    keep[3 * S.n_arcs :] = S.arc_v == S.goal
    row, arc, sgn = row[keep], arc[keep], sgn[keep]
    b = np.zeros(n + 2)
    b[S.start], b[S.goal], b[n], b[n + 1] = 1.0, -1.0, 1.0, 1.0
    lam = float(lagrange)
    lin = S.arc_cost.astype(np.float64) + float(price)
    np.add.at(lin, arc, lam * (1.0 - 2.0 * b[row] * sgn))
    offset = lam * float((b[nodes] ** 2).sum() + b[n] ** 2 + b[n + 1] ** 2)
    order = np.lexsort((arc, row))
    row, arc, sgn = row[order], arc[order], sgn[order]
    qi, qj, qv = [S.turn_a], [S.turn_b], [S.turn_w.astype(np.float64)]
    for k in range(1, 16):
        same = row[:-k] == row[k:]
        if not same.any():
            break
        qi.append(arc[:-k][same])
        qj.append(arc[k:][same])
        qv.append(2.0 * lam * sgn[:-k][same] * sgn[k:][same])
    return dimod.BinaryQuadraticModel.from_numpy_vectors(
        lin, (np.concatenate(qi), np.concatenate(qj), np.concatenate(qv)), offset, dimod.BINARY
    )


def sample_route(S: RoutingProblem, x: npt.ArrayLike) -> IntArray | None:
    """The s->g route of an arc sample that satisfies every row of the x-only window CQM and has no other arc."""
    on = np.asarray(x) > 0.5
    if not on.any():
        return None
    bal = np.zeros(S.n_nodes)
    np.add.at(bal, S.arc_u[on], 1.0)
    np.add.at(bal, S.arc_v[on], -1.0)
    want = np.zeros(S.n_nodes)
    want[S.start], want[S.goal] = 1.0, -1.0
    indeg = np.bincount(S.arc_v[on], minlength=S.n_nodes)
    if np.any(bal != want) or indeg.max() > 1 or indeg[S.start] != 0:
        return None
    nxt = np.full(S.n_nodes, -1, dtype=np.int64)
    nxt[S.arc_u[on]] = S.arc_v[on]
    route = [S.start]
    while route[-1] != S.goal and len(route) <= on.sum():
        route.append(int(nxt[route[-1]]))
    if route[-1] != S.goal or len(route) - 1 != on.sum():
        return None  # a detached cycle beside the path
    return np.asarray(route, dtype=np.int64)


def route_cost(P: RoutingProblem, R: IntArray, arc_add: FloatArray | None = None) -> float:
    """Arc costs (+ ``arc_add``) and turn weights of a route, without the length term."""
    arcs = P.arc_index(R[:-1], R[1:])
    c = float(P.arc_cost[arcs].sum()) + (float(arc_add[arcs].sum()) if arc_add is not None else 0.0)
    if len(arcs) > 1:
        c += float(P.turn_w[P.turn_index(arcs[:-1], arcs[1:])].sum())
    return c


def length_price(P: RoutingProblem, n: int, reach: int = 1) -> float:
    """Per-arc price of the length window at a route of ``n`` arcs: the Phi_len secant over ``reach`` arcs.

    The secant towards the window (longer when the route is short, shorter when long; 0 inside
    or without a window) prices a gain of ``reach`` arcs at what it saves in Phi_len.
    """
    if not P.W_len or not (P.L_min or P.L_max):
        return 0.0
    if P.L_min and n < P.L_min:
        return (P.phi_len(n + reach) - P.phi_len(n)) / reach
    if P.L_max and n > P.L_max:
        return (P.phi_len(n) - P.phi_len(max(0, n - reach))) / reach
    return 0.0


def path_cost_bound(S: RoutingProblem) -> float:
    """An upper bound on any simple s->g path's objective (all arcs, the dearest turn after each)."""
    worst_turn = np.zeros(S.n_arcs)
    if S.n_turns:
        np.maximum.at(worst_turn, S.turn_a, S.turn_w)
    return float(S.arc_cost.sum() + worst_turn.sum() + S.phi_len(0))


class WindowSearch:
    """Large-neighbourhood search over window subproblems, each sampled by a dwave-samplers solver."""

    def __init__(self, seed: int, kinds: list[tuple[int, ...]], max_tw: int, tabu_ms: int, reads: int):
        from dwave.samplers import TabuSampler, TreeDecompositionSolver

        self.tabu = TabuSampler()
        self.tree = TreeDecompositionSolver()
        self.rng = np.random.default_rng(seed)
        self.kinds = [(int(k[0]), int(k[1]), int(k[2]), max(2, int(k[3]))) for k in kinds] or list(DEFAULT_WINDOWS)
        self.max_tw = max_tw
        self.tabu_ms = tabu_ms
        self.reads = max(1, reads)
        self.windows = self.accepted = self.feasible = self.skipped = self.skipped_time = 0
        self.by_method: dict[str, int] = {}
        self.stats: dict[tuple[int, ...], list[float]] = {}
        self.top: dict[str, Any] = {}
        self.min_progress: float | None = -0.3  # windows keep near-monotone arcs only (None: all)
        self.max_len = 160  # longest stretch (arcs) of a window
        self.target_s = 0.4  # grow stretches while a window takes less
        self.rate = _TREE_RATE0  # seconds per unit of tree-decomposition work, learnt from the windows
        self.overhead = 0.02  # seconds of a window outside the sampler, learnt likewise
        self.priced = 0  # windows whose length window was priced per arc
        self.passes = 0  # extra passes with other stretch lengths
        self.max_passes = len(_RESHUFFLE)  # at most this many in a row without an improvement
        self.lengths = [kd[3] for kd in self.kinds]
        self.done: set[tuple[Any, ...]] = set()

    # ------------------------------------------------------------------ sampling
    def _tree(self, bqm: Any, order: list[Any], work: float) -> Any:
        """Ground state of a BQM by TreeDecompositionSolver, learning the rate of its work estimate."""
        self.by_method["tree"] = self.by_method.get("tree", 0) + 1
        t = time.perf_counter()
        ss = self.tree.sample(bqm, num_reads=1, elimination_order=order)
        dt = time.perf_counter() - t
        if work > 2e4:  # small solves measure the call overhead, not the rate
            self.rate = max(0.7 * self.rate + 0.3 * dt / work, 0.5 * dt / work)
        return ss

    def _routes(self, S: RoutingProblem, ss: Any) -> list[IntArray]:
        """Routes of the samples that satisfy every window CQM row and have no arc off the route."""
        out = []
        for rec in ss.data(["sample"], sorted_by="energy"):
            x = np.zeros(S.n_arcs)
            for a, val in rec.sample.items():
                x[int(a)] = val
            r = sample_route(S, x)
            if r is not None:
                self.feasible += 1
                out.append(r)
        return out

    def confirm(self, S: RoutingProblem, route: IntArray) -> bool:
        """An accepted route: checked against the window's CQM rows it can violate, recovered the paper's way."""
        from arctic_core.routing.model import build_cqm
        from arctic_core.routing.recovery import recover_route, route_rows_feasible

        W = build_cqm(S, flow_vartype="NONE", cycle_cuts=False)
        sample = W.route_sample(route)
        if not route_rows_feasible(W, sample, route):  # pragma: no cover - sample_route checks the same rows
            return False
        rec = recover_route(W, sample)
        return bool(rec.is_solver_route and rec.unused_active_arcs == 0 and np.array_equal(rec.nodes, route))

    def solve_whole(self, S: RoutingProblem, deadline: float) -> IntArray:
        """The top level: its whole CQM as one BQM, tree decomposition (if narrow) and tabu reads."""
        bqm = flow_bqm(S, 0.55 * path_cost_bound(S) + 1.0)
        tw, order, work = hier.min_fill(bqm, self.max_tw + 4)
        found: dict[str, list[IntArray]] = {"tree": [], "tabu": []}
        if np.isfinite(work) and time.perf_counter() + self.rate * work < deadline:
            found["tree"] = self._routes(S, self._tree(bqm, order, work))
        left_ms = int(1000 * (deadline - time.perf_counter()))
        # tabu's timeout is per read: all reads within half of what is left (a little when the tree solved it)
        ms = max(10, min(self.tabu_ms if not found["tree"] else 50, left_ms // (2 * self.reads)))
        self.by_method["tabu"] = self.by_method.get("tabu", 0) + 1
        seed = int(self.rng.integers(0, 2**31 - 1))
        found["tabu"] = self._routes(S, self.tabu.sample(bqm, num_reads=self.reads, timeout=ms, seed=seed))
        self.windows += 1
        best = {k: min((route_cost(S, r) for r in rs), default=None) for k, rs in found.items()}
        self.top = {"cells": S.n_nodes, "binaries": bqm.num_variables, "treewidth": int(tw), "tabu_ms": ms}
        self.top.update({f"best_{k}": v for k, v in best.items()})
        routes = [r for rs in found.values() for r in rs if self.confirm(S, r)]
        if not routes:
            msg = (
                f"cqm-local: no feasible sample of the top level ({S.n_nodes} cells, {bqm.num_variables} "
                f"binaries); try a smaller `top_nodes`"
            )
            raise NoRouteError(msg)
        return min(routes, key=lambda r: route_cost(S, r))

    # ------------------------------------------------------------------ windows
    def improve(
        self, Q: RoutingProblem, route: IntArray, deadline: float, mine: Any = None, *, extra: bool = True
    ) -> tuple[IntArray, Any]:
        """Window sweeps until no kind improves the route; with ``extra`` then passes with other stretch lengths.

        After an extra pass helped, the sweeps run again. ``mine`` marks the route's arcs that a
        sampler chose (accepted solutions); the stitch's are False. Nothing is started that is
        predicted to pass ``deadline``.
        """
        R = np.asarray(route, dtype=np.int64)
        own = np.zeros(len(R) - 1, dtype=bool) if mine is None else np.asarray(mine, dtype=bool)
        self.lengths = [kd[3] for kd in self.kinds]
        self.done = set()  # windows that improved nothing: (kind, stretch and its ends, route length)
        base = [kd[3] for kd in self.kinds]
        rounds = 0  # passes with other stretch lengths since the last improvement
        while time.perf_counter() < deadline:
            before = problem_cost(Q, R)
            R, own = self._sweep(Q, R, own, deadline)
            if problem_cost(Q, R) < before - 1e-9 * max(1.0, abs(before)):
                rounds = 0
            if not extra or rounds >= min(self.max_passes, len(_RESHUFFLE)):
                break
            # a second pass with other stretch lengths: windows (and their guide lines) end elsewhere
            self.lengths = [max(4, min(self.max_len, int(b * _RESHUFFLE[rounds]))) for b in base]
            self.passes += 1
            rounds += 1
        return R, own

    def _sweep(self, Q: RoutingProblem, R: IntArray, own: Any, deadline: float) -> tuple[IntArray, Any]:
        """Overlapping windows of each kind along R until no kind improves it.

        A kind is *quiet* after two sweeps (at different offsets) without an improvement; any
        improvement wakes every kind. Stretches grow while their windows are quick and narrow
        and shrink when the treewidth exceeds ``max_tw``.
        """
        n_k = len(self.kinds)
        done = self.done
        est = [self.overhead] * n_k  # seconds of the last window of each kind
        quiet, sweeps = [0] * n_k, [0] * n_k
        k = 0
        while any(q < 2 for q in quiet):
            if quiet[k] >= 2:
                k = (k + 1) % n_k
                continue
            kind, L = self.kinds[k], self.lengths[k]
            step = max(1, L // 2)
            i = 0 if len(R) - 1 <= L else (sweeps[k] * max(1, L // 3)) % step
            sweeps[k] += 1
            improved = False
            while i < len(R) - 1:
                j = min(i + L, len(R) - 1)
                key = (k, R[max(0, i - 1) : j + 2].tobytes(), len(R) if Q.W_len and (Q.L_min or Q.L_max) else 0)
                if key not in done:
                    if time.perf_counter() + min(est[k], 2.0) > deadline:
                        return R, own
                    tk = time.perf_counter()
                    mask = hier.window_mask(Q, R[i : j + 1], kind)
                    new, tw = self._window(Q, R, i, j, mask, deadline)
                    if tw < 0:  # its sampler call would overrun the deadline
                        return R, own
                    est[k] = time.perf_counter() - tk
                    st = self.stats.setdefault(kind[:3], [0, 0, 0.0])
                    st[0] += 1
                    st[1] += new is not None
                    st[2] += est[k]
                    if tw > self.max_tw:
                        self.lengths[k] = max(3, int(L * 0.75))
                    elif tw and est[k] < self.target_s and j - i >= L and self.max_len > L:
                        self.lengths[k] = min(self.max_len, int(L * 1.25) + 1)
                    L, step = self.lengths[k], max(1, self.lengths[k] // 2)
                    if new is not None:
                        own = np.concatenate([own[:i], np.ones(len(new) - len(R) + j - i, dtype=bool), own[j:]])
                        j += len(new) - len(R)
                        R = new
                        improved = True
                    elif tw <= self.max_tw:
                        done.add(key)
                if j >= len(R) - 1:
                    break
                i += step
            if improved:
                quiet = [0] * n_k
            else:
                quiet[k] += 1
            k = (k + 1) % n_k if not improved or k != 0 else k  # kind 0 repeats while it helps
        return R, own

    def _window(
        self, Q: RoutingProblem, R: IntArray, i: int, j: int, mask: Any, deadline: float
    ) -> tuple[IntArray | None, int]:
        """Solve R[i..j] again within the cells of ``mask``: (cheaper route or None, treewidth; 0 empty, -1 no time).

        Only a strictly cheaper route is returned (the incumbent never gets worse). The length
        window is priced: every arc of the window costs ``length_price`` more (the Phi_len secant
        at the route's length), so the BQM has no dense length row; when that makes arcs
        negative the window keeps only arcs along a potential (no cycle can pay). Candidates are
        scored on the true objective, Phi_len of the whole route included.
        """
        t0 = time.perf_counter()
        seg = R[i : j + 1]
        mask = np.asarray(mask, dtype=bool).copy()
        mask[R[:i]] = False
        mask[R[j + 1 :]] = False
        mask[R[i]] = mask[R[j]] = True
        add = np.zeros(Q.n_arcs)
        if i > 0:
            a_in = int(Q.arc_index(R[i - 1], R[i])[0])
            lo, hi = Q.turn_ptr[a_in], Q.turn_ptr[a_in + 1]
            np.add.at(add, Q.turn_b[lo:hi], Q.turn_w[lo:hi])
        if j < len(R) - 1:
            a_out = int(Q.arc_index(R[j], R[j + 1])[0])
            hit = Q.turn_b == a_out
            np.add.at(add, Q.turn_a[hit], Q.turn_w[hit])
        n_out = (len(R) - 1) - (j - i)
        sub = restrict_problem(Q, mask, start=int(R[i]), goal=int(R[j]), arc_cost_add=add, L_min=0, L_max=0)
        S = sub.problem
        if S.n_arcs == 0:
            return None, 0
        local = np.searchsorted(sub.node_map, seg)
        inside = bool(np.all(mask[seg]))
        inc_cost = route_cost(S, local) + Q.phi_len(len(R) - 1) if inside else np.inf
        price = length_price(Q, len(R) - 1, max(1, (j - i) // 4))
        acyclic = price < -0.9 * float(S.arc_cost.min())  # some arcs cost < 0: only a cycle-free window is safe
        self.priced += bool(price)
        F = S
        if self.min_progress is not None or acyclic:
            mp = -1.0 if self.min_progress is None else self.min_progress
            F = hier.forward_arcs(S, Q.lat[seg], Q.lng[seg], mp, acyclic=acyclic)
            if F.n_arcs == 0:
                return None, 0
        ref = route_cost(S, local) + price * (j - i) if inside else path_cost_bound(F)
        # every infeasible x pays >= 2 lambda: more than the incumbent (or any path, without one)
        # and than any chain of negative arcs gains
        neg = float(np.maximum(-(F.arc_cost + price), 0.0).sum())
        bqm = flow_bqm(F, 0.55 * max(ref, 0.0) + neg + 1.0, price)
        tw, order, work = hier.min_fill(bqm, self.max_tw)
        if tw > self.max_tw:
            self.skipped += 1
            return None, tw
        self.overhead = 0.8 * self.overhead + 0.2 * (time.perf_counter() - t0)
        if time.perf_counter() + 1.5 * self.rate * work > deadline:
            self.skipped_time += 1
            return None, -1
        self.windows += 1
        found = self._routes(F, self._tree(bqm, order, work))
        best_cost, best = inc_cost, None
        for r in found:
            c = route_cost(S, r) + Q.phi_len(n_out + len(r) - 1)
            if not np.isfinite(best_cost) or c < best_cost - 1e-9 * max(1.0, abs(best_cost)):
                best_cost, best = c, r
        if best is None or not self.confirm(F, best):
            return None, tw
        self.accepted += 1
        return np.concatenate([R[:i], sub.node_map[best], R[j + 1 :]]).astype(np.int64), tw


def problem_cost(P: RoutingProblem, route: IntArray) -> float:
    """The objective of a route of ``P`` (arc costs, turn weights, Phi_len), as the evaluator computes it."""
    R = np.asarray(route, dtype=np.int64)
    return route_cost(P, R) + P.phi_len(len(R) - 1)
