"""Offline CQM back end: the model solved with D-Wave's open-source samplers, decomposed the way a hybrid solver is.

Why decomposed: the whole model as one penalty BQM (``dimod.cqm_to_bqm``) is far beyond
what simulated annealing or tabu solve well (SPEC "Measured facts": 6x the optimum on 61
cells, nothing feasible on 217). So this back end

1. builds an H3 hierarchy: the problem coarsened to parent resolutions (a coarse cell is
   the set of its sea children; coarse arcs exist where a fine arc crosses; a coarse arc
   costs the children's mean cost per km times the coarse distance; turns keep W_turn);
2. on the coarsest level starts from a cost-blind fewest-hops path (a feasible incumbent)
   and improves it by *window subproblems*: a stretch of the incumbent plus the cells within
   1-2 rings of it, with the incumbent's entry/exit turn weights folded into linear terms
   and the length window shifted by the hops outside, written with the same builder
   (:func:`arctic_core.model.build_cqm`, x-only flow), turned into a BQM by
   ``dimod.cqm_to_bqm`` with a Lagrange multiplier above the window's path cost, and sampled
   with ``dwave.samplers.TabuSampler`` (or simulated annealing). A window's best feasible
   sample replaces the stretch only if it is cheaper, so the incumbent never gets worse;
3. projects the route to the next finer resolution as a band (children of the route plus
   ``band_rings`` rings) and repeats there, down to the problem's own resolution.

The exact solver is never called here; the route is what the samplers produced. The global
shape comes from the coarse levels, so the result is a heuristic with no optimality proof
(``optimal=False``, status ``"feasible"``); its gap is reported by :mod:`arctic_core.compare`.
"""

from __future__ import annotations

import time
from typing import Any, ClassVar

import h3.api.basic_int as h3i
import numpy as np
import numpy.typing as npt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import shortest_path

from arctic_core import geo
from arctic_core.corridor import SubProblem, restrict_problem, ring_mask
from arctic_core.errors import InfeasibleModelError, InvalidInputError, NoRouteError
from arctic_core.metrics import evaluate_route
from arctic_core.model import RoutingModel, build_cqm
from arctic_core.problem import RoutingProblem
from arctic_core.recovery import recover_route
from arctic_core.solvers._common import Solver, module_missing
from arctic_core.solvers.base import SolveResult

IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]


class CQMLocalSolver(Solver):
    """Hierarchical window decomposition of the CQM, subproblems sampled by dwave-samplers."""

    name: ClassVar[str] = "cqm-local"
    label: ClassVar[str] = "D-Wave CQM offline (dwave-samplers, decomposed)"
    extra: ClassVar[str] = "pip install dimod dwave-samplers"

    def unavailable_reason(self) -> str:
        """'' if dimod and dwave-samplers import."""
        missing = module_missing("dimod", "dwave.samplers")
        return missing + "; " + self.extra if missing else ""

    def solve(
        self,
        problem: RoutingProblem,
        *,
        model: RoutingModel | None,
        time_limit_s: float,
        seed: int = 0,
        sampler: str = "tabu",
        window_arcs: int = 160,
        band_rings: int = 2,
        coarse_nodes: int = 40,
        reads: int = 4,
        sample_ms: int = 40,
        **opts: Any,
    ) -> SolveResult:
        """Run the decomposition within ``time_limit_s``.

        Parameters
        ----------
        seed
            Seed of the samplers and window order.
        sampler
            ``"tabu"`` (TabuSampler) or ``"sa"`` (SimulatedAnnealingSampler).
        window_arcs
            Target number of arc binaries per window subproblem.
        band_rings
            Rings added around the projected coarse route at each finer level.
        coarse_nodes
            The coarsest level is the first parent resolution with at most this many cells.
        reads, sample_ms
            Tabu reads per window and the tabu timeout per read (ms).
        """
        del opts
        if sampler not in ("tabu", "sa"):
            msg = f"`sampler` must be 'tabu' or 'sa', got {sampler!r}"
            raise InvalidInputError(msg)
        t0 = time.perf_counter()
        deadline = t0 + 0.92 * float(time_limit_s)
        eng = _Engine(sampler, seed, window_arcs, reads, sample_ms, deadline)
        levels = _hierarchy(problem, coarse_nodes)
        log: list[str] = []
        route: IntArray | None = None
        prev: RoutingProblem | None = None
        for depth, Q in enumerate(levels):
            last = depth == len(levels) - 1
            if route is None or prev is None:
                sub = restrict_problem(Q, np.ones(Q.n_nodes, dtype=bool))
                init = _fewest_hops(sub.problem, None)
            else:
                sub, init = _band(Q, prev, route, band_rings)
            n0 = eng.windows
            # coarse levels get a share of the budget; the finest level gets the rest
            level_deadline = deadline if last else min(deadline, time.perf_counter() + 0.15 * (deadline - t0))
            local = eng.improve(sub.problem, init, level_deadline)
            route, prev = sub.to_parent(local), Q
            res = h3i.get_resolution(int(Q.cells[0]))
            c_init = evaluate_route(sub.problem, init).objective
            c_end = evaluate_route(sub.problem, local).objective
            log.append(
                f"res {res}: {sub.problem.n_nodes} cells, {eng.windows - n0} windows, "
                f"{c_init:.6g} -> {c_end:.6g}"
            )
        if route is None:  # pragma: no cover - levels is never empty
            raise NoRouteError("no level was solved")
        secs = time.perf_counter() - t0
        reported = evaluate_route(problem, route).objective
        notes = [
            "heuristic (no optimality proof): H3 hierarchy + window subproblems, "
            f"{eng.windows} windows sampled by {sampler}, {eng.accepted} improved the incumbent",
            "; ".join(log),
        ]
        raw: dict[str, Any] = {
            "levels": log,
            "windows": eng.windows,
            "accepted": eng.accepted,
            "feasible_windows": eng.feasible,
            "sampler": sampler,
        }
        if model is not None and model.contains_route(route):
            sample = model.route_sample(route)
            if not model.is_feasible(sample):
                msg = "cqm-local: the route's sample violates the model (please report this)"
                raise InfeasibleModelError(msg)
            reported = model.energy(sample)
            raw["model_feasible"] = True
        return SolveResult(
            solver=self.name,
            nodes=np.asarray(route, dtype=np.int64),
            status="feasible",
            optimal=False,
            objective_reported=float(reported),
            solve_seconds=secs,
            raw=raw,
            notes=tuple(notes),
        )


# ---------------------------------------------------------------------------- hierarchy
def _hierarchy(P: RoutingProblem, coarse_nodes: int) -> list[RoutingProblem]:
    """[coarsest, ..., P]: parent resolutions down to the first with <= coarse_nodes cells."""
    res = h3i.get_resolution(int(P.cells[0]))
    levels = [P]
    r = res - 1
    while r >= 0 and levels[0].n_nodes > coarse_nodes:
        C = coarsen(P, r)
        if C is None:
            break
        levels.insert(0, C)
        r -= 1
    return levels


def coarsen(P: RoutingProblem, res: int) -> RoutingProblem | None:
    """The problem at parent resolution ``res``; None if start and goal share a parent there."""
    parents = np.fromiter((h3i.cell_to_parent(int(c), res) for c in P.cells), dtype=np.uint64, count=P.n_nodes)
    cells, inv = np.unique(parents, return_inverse=True)
    s, g = int(inv[P.start]), int(inv[P.goal])
    if s == g or len(cells) < 2:
        return None
    xyz = np.zeros((len(cells), 3))
    np.add.at(xyz, inv, geo.to_xyz(P.lat, P.lng))
    lat, lng = geo.from_xyz(xyz)
    lng = geo.wrap_lng(lng)
    rate_sum = np.zeros(len(cells))
    rate_n = np.zeros(len(cells))
    np.add.at(rate_sum, inv[P.arc_u], P.arc_cost / np.maximum(P.arc_km, 1e-9))
    np.add.at(rate_n, inv[P.arc_u], 1.0)
    rate = rate_sum / np.maximum(rate_n, 1.0)
    cu, cv = inv[P.arc_u], inv[P.arc_v]
    keep = cu != cv
    key = np.unique(cu[keep] * len(cells) + cv[keep])
    au, av = (key // len(cells)).astype(np.int64), (key % len(cells)).astype(np.int64)
    km = geo.haversine_km(lat[au], lng[au], lat[av], lng[av])
    cost = 0.5 * (rate[au] + rate[av]) * km
    ta, tb = _turn_pairs(len(cells), au, av)
    i, j, k = au[ta], av[ta], av[tb]
    tcos = geo.turn_cos(lat[i], lng[i], lat[j], lng[j], lat[k], lng[k])
    w_turn = _estimate_w_turn(P)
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
        turn_w=w_turn * np.clip(1.0 - tcos, 0.0, 2.0),
        start=s,
        goal=g,
        L_min=0,
        L_max=0,
        W_len=0.0,
        meta={"coarsened_from": int(h3i.get_resolution(int(P.cells[0]))), "res": res},
    )


def _estimate_w_turn(P: RoutingProblem) -> float:
    """W_turn recovered from the fine turn weights (omega / (1 - cos theta))."""
    if not P.n_turns:
        return 0.0
    i, j, k = P.arc_u[P.turn_a], P.arc_v[P.turn_a], P.arc_v[P.turn_b]
    c = geo.turn_cos(P.lat[i], P.lng[i], P.lat[j], P.lng[j], P.lat[k], P.lng[k])
    d = 1.0 - c
    ok = d > 0.2
    return float(np.median(P.turn_w[ok] / d[ok])) if np.any(ok) else 0.0


def _turn_pairs(n: int, arc_u: IntArray, arc_v: IntArray) -> tuple[IntArray, IntArray]:
    """(a, b) with head(a) == tail(b), head(b) != tail(a), sorted by a (arcs sorted by (u, v))."""
    ptr = np.searchsorted(arc_u, np.arange(n + 1))
    cnt = np.diff(ptr)[arc_v]
    ta = np.repeat(np.arange(len(arc_u), dtype=np.int64), cnt)
    first = np.repeat(np.cumsum(cnt) - cnt, cnt)
    tb = ptr[arc_v[ta]] + (np.arange(len(ta)) - first)
    keep = arc_v[tb] != arc_u[ta]
    return ta[keep], tb[keep].astype(np.int64)


def _band(Q: RoutingProblem, coarse: RoutingProblem, route: IntArray, rings: int) -> tuple[SubProblem, IntArray]:
    """Q restricted to the children of the coarse route plus ``rings`` rings, and a first path in it."""
    res_c = h3i.get_resolution(int(coarse.cells[0]))
    on_route = set(coarse.cells[route].tolist())
    par = np.fromiter((h3i.cell_to_parent(int(c), res_c) for c in Q.cells), dtype=np.uint64, count=Q.n_nodes)
    core = np.fromiter((p in on_route for p in par.tolist()), dtype=bool, count=Q.n_nodes)
    core[[Q.start, Q.goal]] = True
    for r in range(rings, rings + 6):
        mask = ring_mask(Q, np.flatnonzero(core), r)
        sub = restrict_problem(Q, mask)
        core_sub = core[sub.node_map]
        init = _fewest_hops(sub.problem, core_sub)
        if init is not None:
            return sub, init
    sub = restrict_problem(Q, np.ones(Q.n_nodes, dtype=bool))
    init = _fewest_hops(sub.problem, None)
    if init is None:
        raise NoRouteError("the goal cannot be reached from the start")
    return sub, init


def _fewest_hops(P: RoutingProblem, prefer: npt.NDArray[np.bool_] | None) -> IntArray | None:
    """A cost-blind feasible incumbent: fewest hops, inside ``prefer`` when that connects, else anywhere."""
    masks = [prefer, None] if prefer is not None else [None]
    for m in masks:
        ok = np.ones(P.n_arcs, dtype=bool) if m is None else (m[P.arc_u] & m[P.arc_v])
        G = csr_matrix((np.ones(int(ok.sum())), (P.arc_u[ok], P.arc_v[ok])), shape=(P.n_nodes, P.n_nodes))
        dist, pred = shortest_path(G, directed=True, unweighted=True, indices=P.start, return_predecessors=True)
        if np.isfinite(dist[P.goal]):
            out = [P.goal]
            while out[-1] != P.start:
                out.append(int(pred[out[-1]]))
            return np.asarray(out[::-1], dtype=np.int64)
    return None


# ---------------------------------------------------------------------------- windows
class _Engine:
    """Large-neighbourhood search over window subproblems sampled by a dwave-samplers sampler."""

    def __init__(self, sampler: str, seed: int, window_arcs: int, reads: int, sample_ms: int, deadline: float):
        from dwave.samplers import SimulatedAnnealingSampler, TabuSampler

        self.sampler = TabuSampler() if sampler == "tabu" else SimulatedAnnealingSampler()
        self.kind = sampler
        self.rng = np.random.default_rng(seed)
        self.window_arcs = window_arcs
        self.reads = reads
        self.sample_ms = sample_ms
        self.deadline = deadline
        self.windows = self.accepted = self.feasible = 0

    def improve(self, Q: RoutingProblem, route: IntArray, deadline: float) -> IntArray:
        """Sweep windows along the route (ring radius 1 and 2, shifting offsets) until no window helps."""
        R = np.asarray(route, dtype=np.int64)
        seg = {1: 10, 2: 6}
        quiet = 0
        sweep = 0
        while time.perf_counter() < deadline and quiet < 2:
            rho = 1 + sweep % 2
            improved = False
            L = seg[rho]
            offset = int(self.rng.integers(0, max(L // 2, 1)))
            i = 0 if sweep < 2 else offset
            while i < len(R) - 1 and time.perf_counter() < deadline:
                j = min(i + L, len(R) - 1)
                new, n_arcs = self._window(Q, R, i, j, rho)
                if n_arcs > 1.4 * self.window_arcs and L > 2:
                    seg[rho] = L = max(2, int(L * 0.8))
                elif n_arcs < 0.7 * self.window_arcs and len(R) > L:
                    seg[rho] = L = L + 1
                if new is not None:
                    R = new
                    improved = True
                i += max(1, L // 2)
            quiet = 0 if improved else quiet + 1
            sweep += 1
        return R

    def _window(self, Q: RoutingProblem, R: IntArray, i: int, j: int, rho: int) -> tuple[IntArray | None, int]:
        import dimod

        mask = ring_mask(Q, R[i : j + 1], rho)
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
            return None, 0
        pos = np.searchsorted(sub.node_map, R[i : j + 1])
        inc_cost = evaluate_route(S, pos).objective
        W = build_cqm(S, flow_vartype="NONE", cycle_cuts=False)
        bqm, invert = dimod.cqm_to_bqm(W.cqm, lagrange_multiplier=1.5 * inc_cost + 1.0)
        self.windows += 1
        seed = int(self.rng.integers(0, 2**31 - 1))
        if self.kind == "tabu":
            ss = self.sampler.sample(bqm, num_reads=self.reads, timeout=self.sample_ms, seed=seed)
        else:
            ss = self.sampler.sample(bqm, num_reads=self.reads, num_sweeps=2000, seed=seed)
        best_cost, best = inc_cost, None
        for rec in ss.data(["sample"], sorted_by="energy"):
            s = invert(rec.sample)
            if not W.cqm.check_feasible(s):
                continue
            self.feasible += 1
            r = recover_route(W, s)
            if not r.is_solver_route:
                continue
            c = evaluate_route(S, r.nodes).objective
            if c < best_cost - 1e-9 * max(1.0, abs(best_cost)):
                best_cost, best = c, r.nodes
        if best is None:
            return None, S.n_arcs
        self.accepted += 1
        return np.concatenate([R[:i], sub.node_map[best], R[j + 1 :]]).astype(np.int64), S.n_arcs
