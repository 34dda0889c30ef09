"""Offline CQM back end: the model solved with D-Wave's open-source tools, decomposed the way a hybrid solver is.

Why decomposed: the whole model as one penalty BQM (``dimod.cqm_to_bqm``) is far beyond
what simulated annealing or tabu solve well (SPEC "Measured facts": 6x the optimum on 61
cells, nothing feasible on 217; here tabu finds no feasible sample of the whole res-3
model of the ``small`` preset, 270 binaries). So this back end works coarse-to-fine:

1. **H3 hierarchy** (:mod:`._hierarchy`): the problem coarsened to every parent resolution
   whose start and goal cells still differ, up to a top level of a few cells;
2. **top level**: its whole CQM (x-only flow, see below) as one BQM, sampled by
   ``TabuSampler`` (several seeded reads) and, when its treewidth allows, by
   ``TreeDecompositionSolver`` (dwave-samplers' exact tree-decomposition solver); the best
   feasible sample, through the paper's path recovery, is the first incumbent. The global
   shape of the route comes from here;
3. **each finer level**: the band = children of the coarser route plus ``band_rings``
   rings; the coarse route is carried down as a cost-blind fewest-hops stitch through its
   own children (bookkeeping) and then improved by **window subproblems**: a stretch of
   the incumbent plus the cells within 1 (or 2) rings of it, keeping only the arcs that do
   not run backwards along the stretch (``min_progress``), with the incumbent's entry/exit
   turn weights folded into linear terms and the length window shifted by the hops
   outside, written with the project's builder (:func:`arctic_core.routing.model.build_cqm`,
   ``flow_vartype="NONE"``) and turned into a BQM by ``dimod.cqm_to_bqm``. Such a strip
   has a small treewidth (min-fill: ~10 for 1 ring, ~15 for 2 rings), so each window is
   solved to its BQM ground state by ``TreeDecompositionSolver`` in 0.05-0.3 s. Windows
   overlap, their offsets rotate between sweeps, a window already solved for the same
   stretch is not solved again, and a level ends when no window kind improves it.

The BQM of a window. ``in[v] <= 1`` rows are left out of the BQM (not of the check): with
every arc cost > 0, turn weights >= 0 and no active length window, any x that satisfies
flow conservation contains a simple s->g path and costs at least that path, so those rows
never bind at the ground state; dropping them removes a slack binary per node. The
Lagrange multiplier is ``0.55 * incumbent`` (+1): every flow violation comes in pairs
(imbalances sum to zero), so an infeasible x has penalty >= 2 lambda > the incumbent's
cost, and the BQM's ground state is the window's optimum (a multiplier of 20 let the
empty solution win, SPEC). Every sample is checked against the *full* window CQM and
recovered by :func:`arctic_core.routing.recovery.recover_route`; a window replaces its stretch
only with a strictly cheaper route the sampler selected itself (no repaired arcs), so the
incumbent never gets worse.

Measured and not kept: tabu or simulated annealing on windows of 200-700 binaries (tabu
reached the window optimum in 2-4 of 8 windows even seeded with the incumbent); windows
without the arc filter (treewidth 17-23: 0.3-25 s each); one-sided and parallel-corridor
strips (they never improved the incumbent once the centred strips had converged).

The arc-expanded exact solver is never called; no cost-weighted shortest path is used to
shape the route. The result is a heuristic with no optimality proof (``optimal=False``,
status ``"feasible"``); :mod:`arctic_core.compare` reports its gap. Runs are reproducible
up to the time budget: the tree-decomposition windows are deterministic and tabu is
seeded from ``seed``, but how many windows fit into the budget depends on the machine.
"""

from __future__ import annotations

import time
from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt

from arctic_core._types import IntArray
from arctic_core.errors import InfeasibleModelError, InvalidInputError, NoRouteError
from arctic_core.routing.corridor import restrict_problem, ring_mask
from arctic_core.routing.metrics import evaluate_route
from arctic_core.routing.model import RoutingModel, build_cqm
from arctic_core.routing.problem import RoutingProblem
from arctic_core.routing.recovery import recover_route
from arctic_core.solvers import _hierarchy as hier
from arctic_core.solvers._common import Solver
from arctic_core.solvers.base import SolveResult

#: Default window kinds: (rings around the stretch, stretch length in arcs).
DEFAULT_WINDOWS = ((0, 1, 0, 24), (0, 2, 0, 16))


class CQMLocalSolver(Solver):
    """Coarse-to-fine window decomposition of the CQM, subproblems solved by dwave-samplers."""

    name: ClassVar[str] = "cqm-local"
    label: ClassVar[str] = "D-Wave CQM offline (dwave-samplers, decomposed)"
    extra: ClassVar[str] = "pip install dimod dwave-samplers"

    modules: ClassVar[tuple[str, ...]] = ("dimod", "dwave.samplers")

    def solve(
        self,
        problem: RoutingProblem,
        *,
        model: RoutingModel | None,
        time_limit_s: float,
        seed: int = 0,
        band_rings: int = 3,
        top_nodes: int = 16,
        windows: tuple[tuple[int, int, int, int], ...] = DEFAULT_WINDOWS,
        max_treewidth: int = 18,
        tabu_ms: int = 250,
        reads: int = 4,
        min_progress: float | None = -0.3,
        max_widen: int = 2,
        **opts: Any,
    ) -> SolveResult:
        """Run the decomposition within ``time_limit_s``.

        Parameters
        ----------
        seed
            Seed of the tabu reads.
        band_rings
            Rings added around the children of the coarser route at each finer level.
        top_nodes
            The hierarchy stops going up at the first level with at most this many cells.
        windows
            Window kinds ``(lo, hi, side, arcs)``: the cells at ring distance ``lo..hi`` from
            a stretch of ``arcs`` arcs of the incumbent, on both sides (``side`` 0) or one
            (+1/-1); ``lo >= 1`` is a parallel corridor without the incumbent. The stretch
            length adapts per kind (grows while windows are quick and narrow).
        max_treewidth
            Windows whose BQM has a larger (min-fill) treewidth are skipped and their stretch
            shortened (tabu on such windows was measured to help rarely).
        tabu_ms, reads
            Tabu timeout per read (ms) and reads per tabu call (top level).
        max_widen
            When the finest level converges before the deadline, its band is widened by one
            ring around the route and the search goes on, at most this many times.
        min_progress
            Windows keep only arcs whose direction has at least this cosine with the local
            direction of the stretch (near-monotone moves; None keeps every arc).
        """
        del opts
        if time_limit_s <= 0:
            msg = f"`time_limit_s` must be > 0, got {time_limit_s!r}"
            raise InvalidInputError(msg)
        t0 = time.perf_counter()
        deadline = t0 + 0.9 * float(time_limit_s)
        eng = _Engine(seed, [tuple(map(int, w)) for w in windows], max_treewidth, tabu_ms, reads)
        if min_progress is not None and not -1.0 <= float(min_progress) <= 1.0:
            msg = f"`min_progress` must lie in [-1, 1] or be None, got {min_progress!r}"
            raise InvalidInputError(msg)
        eng.min_progress = None if min_progress is None else float(min_progress)
        levels = hier.hierarchy(problem, top_nodes)
        log: list[str] = []
        route: IntArray | None = None
        for depth, Q in enumerate(levels):
            now = time.perf_counter()
            # a coarser level runs until no window helps (cheap, and it sets the band of the next),
            # capped at a share of what is left; the finest level gets the rest
            share = 1.0 if depth == len(levels) - 1 else self_share(depth, len(levels))
            level_deadline = now + share * max(0.0, deadline - now)
            n0, a0 = eng.windows, eng.accepted
            if route is None:
                sub = restrict_problem(Q, np.ones(Q.n_nodes, dtype=bool))
                init = eng.solve_whole(sub.problem)
                how = "whole BQM"
            else:
                core = hier.children_mask(Q, levels[depth - 1], route)
                sub, init = hier.band(Q, core, band_rings)
                how = "projected"
            local = eng.improve(sub.problem, init, level_deadline)
            route = sub.to_parent(local)
            c_init = evaluate_route(sub.problem, init).objective
            c_end = evaluate_route(sub.problem, local).objective
            widen = 0
            # the finest level converged early: widen its band around the route and go on
            while depth == len(levels) - 1 and widen < max_widen and time.perf_counter() < deadline - 1.0:
                widen += 1
                grow = core.copy() if depth else np.zeros(Q.n_nodes, dtype=bool)
                grow[route] = True
                sub = restrict_problem(Q, ring_mask(Q, np.flatnonzero(grow), band_rings + widen))
                local = eng.improve(sub.problem, np.searchsorted(sub.node_map, route), deadline)
                route = sub.to_parent(local)
                c_end = evaluate_route(sub.problem, local).objective
                how += f", band +{widen}"
            log.append(
                f"res {hier.resolution(Q)}: {sub.problem.n_nodes} cells, {how} {c_init:.6g} -> {c_end:.6g} "
                f"({eng.windows - n0} windows, {eng.accepted - a0} improved)"
            )
        if route is None:  # pragma: no cover - levels is never empty
            raise NoRouteError("no level was solved")
        reported = evaluate_route(problem, route).objective
        notes = [
            "heuristic (no optimality proof): H3 coarse-to-fine + window subproblems, "
            f"{eng.windows} windows ({eng.by_method.get('tree', 0)} tree-decomposition, "
            f"{eng.by_method.get('tabu', 0)} tabu), {eng.accepted} improved the incumbent",
            "; ".join(log),
        ]
        raw: dict[str, Any] = {
            "levels": log,
            "windows": eng.windows,
            "accepted": eng.accepted,
            "windows_by_method": dict(eng.by_method),
            "feasible_samples": eng.feasible,
            "skipped_windows": eng.skipped,
            "top_level": eng.top,
            "windows_by_kind": {
                str(k): {"windows": v[0], "improved": v[1], "seconds": round(v[2], 3)} for k, v in eng.stats.items()
            },
            "seed": seed,
        }
        if model is not None and model.contains_route(route):
            sample = model.route_sample(route)
            if not route_rows_feasible(model, sample, route):
                msg = "cqm-local: the route's sample violates the model (please report this)"
                raise InfeasibleModelError(msg)
            reported = model.energy(sample)
            raw["model_feasible"] = True
        secs = time.perf_counter() - t0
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


def self_share(depth: int, n_levels: int) -> float:
    """Cap on the share of the remaining budget a coarser level may use (the next-to-finest gets most)."""
    return 0.35 if depth == n_levels - 2 else 0.2


def route_rows_feasible(model: RoutingModel, sample: dict[str, float], route: IntArray) -> bool:
    """``model.is_feasible(sample)`` for a route's sample, checking only the rows it can violate.

    In the builder's rows every other row has all its variables at 0 in a route sample and
    holds there (flow 0 == 0 off the terminals, degree/link/noturn rows 0 <= rhs), so the
    rows of the route's nodes and arcs, the terminals and the length window decide. With
    cycle cuts (order variables on every node) the full check runs.
    """
    if model.cycle_cuts:
        return model.is_feasible(sample)
    P = model.problem
    v = np.asarray(route, dtype=np.int64)
    labels = [f"{fam}[{n}]" for n in {*v.tolist(), P.start, P.goal} for fam in ("flow", "in", "out")]
    labels += [f"link[{a},{b}]" for a, b in zip(v[:-1].tolist(), v[1:].tolist(), strict=True)]
    arcs = P.arc_index(v[:-1], v[1:])
    labels += [f"noturn[{a},{b}]" for a, b in zip(arcs[:-1].tolist(), arcs[1:].tolist(), strict=True)]
    labels += ["len_lo", "len_hi"]
    cons = model.cqm.constraints
    for lab in labels:
        c = cons.get(lab)
        if c is None:
            continue
        if not c.lhs.is_linear():  # pragma: no cover - the builder's rows are linear
            return model.is_feasible(sample)
        lhs = float(c.lhs.offset) + sum(float(b) * float(sample.get(x, 0.0)) for x, b in c.lhs.iter_linear())
        rhs = float(c.rhs)
        sense = c.sense.value
        if (
            (sense == "==" and abs(lhs - rhs) > 1e-6)
            or (sense == "<=" and lhs > rhs + 1e-6)
            or (sense == ">=" and lhs < rhs - 1e-6)
        ):
            return False
    return True


# ---------------------------------------------------------------------------- BQM of a (sub)problem
def window_bqm(S: RoutingProblem, lagrange: float) -> tuple[RoutingModel, Any, Any]:
    """(window CQM, its BQM without the non-binding ``in[v] <= 1`` rows, the sample inverter)."""
    import dimod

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


class _Engine:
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
