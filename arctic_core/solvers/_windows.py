"""cqm-local's window search: stretches of the incumbent route re-solved as BQMs by dwave-samplers."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from arctic_core._types import IntArray
from arctic_core.errors import NoRouteError
from arctic_core.routing.corridor import restrict_problem, ring_mask
from arctic_core.routing.metrics import evaluate_route
from arctic_core.routing.problem import RoutingProblem
from arctic_core.solvers import _hierarchy as hier

if TYPE_CHECKING:
    from arctic_core.routing.model import RoutingModel

#: Default window kinds: (lo, hi, side, arcs) = cells at ring distance lo..hi of a stretch of ``arcs`` arcs.
DEFAULT_WINDOWS = ((0, 1, 0, 24), (0, 2, 0, 16))


def window_bqm(S: RoutingProblem, lagrange: float) -> tuple[RoutingModel, Any, Any]:
    """(window CQM, its BQM without the non-binding ``in[v] <= 1`` rows, the sample inverter)."""
    import dimod

    from arctic_core.routing.model import build_cqm

    W = build_cqm(S, flow_vartype="NONE", cycle_cuts=False)
    relaxed = dimod.ConstrainedQuadraticModel()
    obj = W.cqm.objective
    qm = dimod.QuadraticModel()
    for v in obj.variables:
        vt = obj.vartype(v)
        qm.add_variable(vt, v, lower_bound=obj.lower_bound(v), upper_bound=obj.upper_bound(v))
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
        self.windows = self.accepted = self.feasible = 0
        self.by_method: dict[str, int] = {}
        self.stats: dict[int, list[float]] = {}
        self.skipped = 0
        self.top: dict[str, Any] = {}
        self.done: set[tuple[int, bytes]] = set()  # (kind, stretch) windows that improved nothing
        self.min_progress: float | None = -0.3  # windows keep near-monotone arcs only (None: all)
        self.max_len = 40  # longest stretch (arcs) of a window
        self.tabu_wide = False  # hand windows too wide for tree decomposition to tabu (measured: rarely helps)
        self.target_s = 0.6  # grow tree-decomposition stretches while a window takes less

    # ------------------------------------------------------------------ sampling
    def _sample(
        self,
        W: RoutingModel,
        bqm: Any,
        invert: Any,
        init: dict[str, float] | None,
        method: str,
        order: list[Any] | None = None,
    ) -> list[IntArray]:
        """Routes (sub-problem nodes) of the feasible, unrepaired samples, best energy first."""
        from arctic_core.routing.recovery import recover_route

        self.by_method[method] = self.by_method.get(method, 0) + 1
        if method == "tree":
            ss = self.tree.sample(bqm, num_reads=1, elimination_order=order)
        else:
            kw: dict[str, Any] = {}
            if init is not None:
                s0 = {v: round(init.get(v, 0.0)) for v in bqm.variables}
                kw = {"initial_states": [s0], "initial_states_generator": "tile"}
            seed = int(self.rng.integers(0, 2**31 - 1))
            ss = self.tabu.sample(bqm, num_reads=self.reads, timeout=self.tabu_ms, seed=seed, **kw)
        out = []
        for rec in ss.data(["sample"], sorted_by="energy"):
            s = invert(rec.sample)
            if not W.cqm.check_feasible(s):
                continue
            self.feasible += 1
            r = recover_route(W, s)
            if r.is_solver_route and r.unused_active_arcs == 0:
                out.append(r.nodes)
        return out

    def solve_whole(self, S: RoutingProblem) -> IntArray:
        """The top level: its whole CQM as one BQM, tree decomposition (if narrow) and tabu reads."""
        W, bqm, invert = window_bqm(S, 0.55 * path_cost_bound(S) + 1.0)
        from dwave.samplers.tree.utilities import min_fill_heuristic

        tw, order = min_fill_heuristic(bqm)
        tree: list[IntArray] = []
        if tw <= self.max_tw + 4:
            tree = self._sample(W, bqm, invert, None, "tree", order)
        tabu: list[IntArray] = []
        tabu += self._sample(W, bqm, invert, None, "tabu")
        found = tree + tabu
        self.windows += 1
        best = {
            name: min((evaluate_route(S, r).objective for r in rs), default=None)
            for name, rs in (("tree", tree), ("tabu", tabu))
        }
        self.top = {
            "cells": S.n_nodes,
            "binaries": bqm.num_variables,
            "treewidth": int(tw),
            "best_tabu": best["tabu"],
            "best_tree": best["tree"],
        }
        if not found:
            msg = (
                f"cqm-local: no feasible sample of the top level ({S.n_nodes} cells, {bqm.num_variables} "
                f"binaries); try a smaller `top_nodes`"
            )
            raise NoRouteError(msg)
        return min(found, key=lambda r: evaluate_route(S, r).objective)

    # ------------------------------------------------------------------ windows
    def improve(self, Q: RoutingProblem, route: IntArray, deadline: float) -> IntArray:
        """Sweep overlapping windows of each kind along the route until no kind improves it any more.

        A kind is *quiet* after two sweeps (at different offsets) without an improvement; any
        improvement wakes every kind. Stretch lengths adapt: tree-decomposition kinds grow
        while their windows are quick and narrow, and shrink when the treewidth exceeds the
        budget (such a window is skipped, not handed to a weaker sampler).
        """
        R = np.asarray(route, dtype=np.int64)
        self.done.clear()  # stretches are sub-problem indices: valid for this call only
        n_k = len(self.kinds)
        lengths = [kd[3] for kd in self.kinds]
        est = [0.0] * n_k  # seconds of the last window of each kind
        quiet = [0] * n_k
        sweeps = [0] * n_k
        k = 0
        while any(q < 2 for q in quiet):
            if quiet[k] >= 2:
                k = (k + 1) % n_k
                continue
            kind, L = self.kinds[k], lengths[k]
            step = max(1, L // 2)
            i = 0 if len(R) - 1 <= L else (sweeps[k] * max(1, L // 3)) % step
            sweeps[k] += 1
            improved = False
            while i < len(R) - 1:
                j = min(i + L, len(R) - 1)
                key = (k, R[i : j + 1].tobytes())
                if key in self.done:  # solved before with this stretch: it is its own optimum
                    if j == len(R) - 1:
                        break
                    i += step
                    continue
                if time.perf_counter() + 1.5 * est[k] > deadline:
                    return R
                tk = time.perf_counter()
                new, tw = self._window(Q, R, i, j, kind)
                est[k] = time.perf_counter() - tk
                st = self.stats.setdefault(kind[:3], [0, 0, 0.0])
                st[0] += 1
                st[1] += new is not None
                st[2] += est[k]
                if tw is not None:
                    if tw > self.max_tw:
                        lengths[k] = max(3, int(L * 0.75))
                    elif tw + 2 <= self.max_tw and est[k] < self.target_s and j - i >= L and self.max_len > L:
                        lengths[k] = int(L * 1.25) + 1
                    L, step = lengths[k], max(1, lengths[k] // 2)
                if new is not None:
                    R = new
                    improved = True
                elif tw is None or tw <= self.max_tw:
                    self.done.add(key)
                if j == len(R) - 1:
                    break
                i += step
            if improved:
                quiet = [0] * n_k
            else:
                quiet[k] += 1
            k = (k + 1) % n_k if not improved or k != 0 else k  # kind 0 repeats while it helps
        return R

    def _window(
        self, Q: RoutingProblem, R: IntArray, i: int, j: int, kind: tuple[int, int, int, int]
    ) -> tuple[IntArray | None, int | None]:
        """Solve the window of R[i..j] of one kind; (the new route or None, its BQM treewidth)."""
        from dwave.samplers.tree.utilities import min_fill_heuristic

        mask = strip_mask(Q, R[i : j + 1], kind[0], kind[1], kind[2])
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
        sub = restrict_problem(
            Q,
            mask,
            start=int(R[i]),
            goal=int(R[j]),
            arc_cost_add=add,
            L_min=max(0, Q.L_min - n_out),
            L_max=max(1, Q.L_max - n_out) if Q.L_max else 0,
        )
        S = sub.problem
        if S.n_arcs == 0:
            return None, None
        arcs = Q.arc_index(R[i:j], R[i + 1 : j + 1])
        inc_cost = float(Q.arc_cost[arcs].sum() + add[arcs].sum() + S.phi_len(j - i))
        if len(arcs) > 1:
            inc_cost += float(Q.turn_w[Q.turn_index(arcs[:-1], arcs[1:])].sum())
        F = S
        if self.min_progress is not None:
            seg = R[i : j + 1]
            F = hier.forward_arcs(S, Q.lat[seg], Q.lng[seg], self.min_progress)
            if F.n_arcs == 0:
                return None, None
        W, bqm, invert = window_bqm(F, 0.55 * inc_cost + 1.0)
        tw, order = min_fill_heuristic(bqm)
        if tw > self.max_tw:
            if not self.tabu_wide:
                self.skipped += 1
                return None, tw
            method = "tabu"
        else:
            method = "tree"
        self.windows += 1
        inside = bool(np.all(mask[R[i : j + 1]]))
        init = None
        if inside and method == "tabu" and W.contains_route(np.searchsorted(sub.node_map, R[i : j + 1])):
            init = W.route_sample(np.searchsorted(sub.node_map, R[i : j + 1]))
        found = self._sample(W, bqm, invert, init, method, order)
        best_cost, best = inc_cost, None
        for r in found:
            c = evaluate_route(S, r).objective
            if c < best_cost - 1e-9 * max(1.0, abs(best_cost)):
                best_cost, best = c, r
        if best is None:
            return None, tw
        self.accepted += 1
        return np.concatenate([R[:i], sub.node_map[best], R[j + 1 :]]).astype(np.int64), tw


def strip_mask(Q: RoutingProblem, seg: IntArray, lo: int, hi: int, side: int) -> npt.NDArray[np.bool_]:
    """Cells at ring distance lo..hi from the stretch ``seg``, on one side of it (``side`` +1/-1) or both (0).

    ``lo >= 1`` leaves the stretch itself out (but for its end cells): such a window holds
    only a parallel corridor, so its best route is a genuine alternative to the incumbent.
    """
    from arctic_core import geo

    dist = np.full(Q.n_nodes, -1, dtype=np.int64)
    prev = np.zeros(Q.n_nodes, dtype=bool)
    for r in range(hi + 1):
        m = ring_mask(Q, seg, r)
        dist[m & ~prev] = r
        prev = m
    keep = (dist >= lo) & (dist <= hi)
    if side and len(seg) > 1:
        cand = np.flatnonzero(keep & (dist > 0))
        xyz = geo.to_xyz(Q.lat, Q.lng)
        sx = xyz[seg]
        near = ((xyz[cand][:, None, :] - sx[None]) ** 2).sum(-1).argmin(1)
        tangent = sx[np.minimum(near + 1, len(seg) - 1)] - sx[np.maximum(near - 1, 0)]
        lateral = np.einsum("ij,ij->i", np.cross(tangent, sx[near]), xyz[cand] - sx[near])
        keep[cand[lateral * side <= 0]] = False
    keep[seg[[0, -1]]] = True
    return keep
