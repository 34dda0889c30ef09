"""cqm-local back end: CQMs solved offline with D-Wave's open-source samplers (dimod, dwave-samplers).

Two readings, one back end: a routing problem is solved coarse to fine over the H3
hierarchy with window subproblems (:class:`CQMLocalSolver`, engine in :mod:`._windows`);
any binary CQM whose reals are slacks is sampled by :func:`sample_cqm` (Lagrangian BQMs
through ``TabuSampler``). Neither proves optimality. How and why: ``docs/solvers.md``.
"""

from __future__ import annotations

import dataclasses
import time
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from arctic_core._types import IntArray
from arctic_core.errors import InfeasibleModelError, InvalidInputError, NoRouteError
from arctic_core.routing.corridor import restrict_problem, ring_mask
from arctic_core.routing.recovery import route_rows_feasible
from arctic_core.solvers import _hierarchy as hier
from arctic_core.solvers._hierarchy import strip_mask
from arctic_core.solvers._windows import DEFAULT_WINDOWS, WindowSearch, problem_cost, window_bqm
from arctic_core.solvers.base import SampleRun, Solver, SolveResult

if TYPE_CHECKING:
    from arctic_core.routing.model import RoutingModel
    from arctic_core.routing.problem import RoutingProblem

__all__ = [
    "CQMLocalSolver",
    "complete_slacks",
    "route_rows_feasible",
    "sample_cqm",
    "self_share",
    "strip_mask",
    "window_bqm",
]


class CQMLocalSolver(Solver):
    """Coarse-to-fine window decomposition of the CQM, subproblems solved by dwave-samplers."""

    name: ClassVar[str] = "cqm-local"
    label: ClassVar[str] = "D-Wave CQM offline (dwave-samplers, decomposed)"
    extra: ClassVar[str] = "pip install dimod dwave-samplers"

    modules: ClassVar[tuple[str, ...]] = ("dimod", "dwave.samplers")
    options: ClassVar[tuple[str, ...]] = ("seed",)

    def sample_cqm(self, cqm: Any, *, time_limit_s: float, trajectory: bool = False, **opts: Any) -> SolveResult:
        """See :func:`arctic_core.solvers.cqm_local.sample_cqm` (any binary CQM with slack reals)."""
        return sample_cqm(cqm, time_limit_s=time_limit_s, trajectory=trajectory, **opts)

    def solve(
        self,
        problem: RoutingProblem,
        *,
        model: RoutingModel | None,
        time_limit_s: float,
        seed: int = 0,
        band_rings: int = 5,
        top_nodes: int = 16,
        windows: tuple[tuple[int, int, int, int], ...] = DEFAULT_WINDOWS,
        max_treewidth: int = 16,
        tabu_ms: int = 250,
        reads: int = 4,
        min_progress: float | None = -0.3,
        passes: int = 4,
        trace: Any = None,
        **opts: Any,
    ) -> SolveResult:
        """Run the decomposition within ``time_limit_s``.

        Parameters
        ----------
        seed
            Seed of the tabu reads.
        band_rings
            Rings added around the children of the coarser route for the stitch at each finer
            level (windows may leave the band: every level is searched as its whole problem).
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
        min_progress
            Windows keep only arcs whose direction has at least this cosine with the local
            direction of the stretch (near-monotone moves; None keeps every arc).
        passes
            Once the finest level's windows converge, at most this many extra passes with other
            stretch lengths (0.6, 1.5, 0.8, 1.25 times), so windows and guide lines end elsewhere.
        trace
            Optional callable ``trace(depth, level_problem, band_subproblem, route)`` called after
            each level (benchmarks use it to ask whether a band holds the optimum).
        """
        del opts
        if time_limit_s <= 0:
            msg = f"`time_limit_s` must be > 0, got {time_limit_s!r}"
            raise InvalidInputError(msg)
        t0 = time.perf_counter()
        limit = float(time_limit_s)
        # kept for after the search: the route's model check (order bounds of every node with cycle cuts)
        reserve = 0.1 + 0.01 * limit + (4e-5 * model.problem.n_nodes if model is not None else 0.0)
        deadline = t0 + max(0.5 * limit, limit - reserve)
        eng = WindowSearch(seed, [tuple(map(int, w)) for w in windows], max_treewidth, tabu_ms, reads)
        if min_progress is not None and not -1.0 <= float(min_progress) <= 1.0:
            msg = f"`min_progress` must lie in [-1, 1] or be None, got {min_progress!r}"
            raise InvalidInputError(msg)
        eng.min_progress = None if min_progress is None else float(min_progress)
        eng.max_passes = max(0, int(passes))
        levels = hier.hierarchy(problem, top_nodes)
        log: list[str] = []
        route: IntArray | None = None
        mine: Any = None
        fine_accepted = 0
        for depth, Q in enumerate(levels):
            now = time.perf_counter()
            # a coarser level runs until no window helps (cheap, and it sets the band of the next),
            # capped at a share of what is left; the finest level gets the rest
            last = depth == len(levels) - 1
            share = 1.0 if last else self_share(depth, len(levels))
            level_deadline = now + share * max(0.0, deadline - now)
            n0, a0 = eng.windows, eng.accepted
            if route is None:
                sub = restrict_problem(Q, np.ones(Q.n_nodes, dtype=bool))
                init = eng.solve_whole(Q, level_deadline)
                own = np.ones(len(init) - 1, dtype=bool)
                how = "whole BQM"
            else:
                C = levels[depth - 1]
                core = hier.children_mask(Q, C, route)
                sub, init = hier.band(Q, core, band_rings)
                init = sub.to_parent(init)
                line = hier.line_stitch(Q, C, route, ring_mask(Q, np.flatnonzero(core), 1))
                if line is not None and problem_cost(Q, line) < problem_cost(Q, init):
                    init = line
                own = np.zeros(len(init) - 1, dtype=bool)  # the stitch: no sampler chose these arcs
                how = "projected"
            c_init = problem_cost(Q, init)
            route, own = eng.improve(Q, init, level_deadline, own, extra=last)
            mine = own
            c_end = problem_cost(Q, route)
            if last:
                fine_accepted = eng.accepted - a0
            log.append(
                f"res {hier.resolution(Q)}: {Q.n_nodes} cells, {how} {c_init:.6g} -> {c_end:.6g} "
                f"({eng.windows - n0} windows, {eng.accepted - a0} improved, {time.perf_counter() - now:.2f} s)"
            )
            if trace is not None:
                trace(depth, Q, sub, route)
        if route is None or mine is None:  # pragma: no cover - levels is never empty
            raise NoRouteError("no level was solved")
        search_s = time.perf_counter() - t0
        share = float(np.mean(mine)) if len(mine) else 0.0
        notes = [
            "heuristic (no optimality proof): H3 coarse-to-fine + window subproblems, "
            f"{eng.windows} windows ({eng.by_method.get('tree', 0)} tree-decomposition, "
            f"{eng.by_method.get('tabu', 0)} tabu), {eng.accepted} improved the incumbent",
            f"{100 * share:.1f} % of the route's {len(mine)} arcs come from accepted sampler solutions, "
            f"{int(len(mine) - mine.sum())} are the cost-blind stitch (grid lines, fewest hops) of the coarser route",
            "; ".join(log),
        ]
        if eng.accepted == 0:
            notes.append("no window improved the route: it is the top level's sampler route carried down by the stitch")
        elif fine_accepted == 0 and len(levels) > 1:
            notes.append(
                f"no window improved the finest level (res {hier.resolution(problem)}): the route is the coarser "
                "route carried down by the stitch"
            )
        if eng.priced:
            notes.append(
                f"length window [{problem.L_min}, {problem.L_max or 'inf'}] priced per arc in {eng.priced} windows "
                "(the Phi_len secant at the route's length); every candidate scored with the full Phi_len"
            )
        if eng.skipped_time:
            notes.append(f"{eng.skipped_time} window(s) not started: their predicted solve would pass the deadline")
        raw: dict[str, Any] = {
            "levels": log,
            "windows": eng.windows,
            "accepted": eng.accepted,
            "accepted_finest": fine_accepted,
            "windows_by_method": dict(eng.by_method),
            "feasible_samples": eng.feasible,
            "skipped_windows": eng.skipped,
            "skipped_for_time": eng.skipped_time,
            "priced_windows": eng.priced,
            "sampler_arc_share": share,
            "stitch_arcs": int(len(mine) - mine.sum()),
            "top_level": eng.top,
            "extra_passes": eng.passes,
            "windows_by_kind": {
                str(k): {"windows": v[0], "improved": v[1], "seconds": round(v[2], 3)} for k, v in eng.stats.items()
            },
            "search_seconds": round(search_s, 3),
            "seed": seed,
        }
        reported = problem_cost(problem, route)
        if model is not None and model.contains_route(route):
            sample = model.route_sample(route)
            if not route_rows_feasible(model, sample, route):
                msg = "cqm-local: the route's sample violates the model (please report this)"
                raise InfeasibleModelError(msg)
            reported = sparse_energy(model.cqm.objective, sample)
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


def sparse_energy(qm: Any, sample: dict[Any, float]) -> float:
    """``qm.energy(sample)`` touching only the sample's nonzero variables (a route's sample is mostly zeros)."""
    names = set(qm.variables)
    nz = {v: float(x) for v, x in sample.items() if x and v in names}
    e = float(qm.offset)
    seen: set[Any] = set()
    for v, x in nz.items():
        e += float(qm.get_linear(v)) * x
        for u, b in qm.iter_neighborhood(v):
            if u == v:
                e += float(b) * x * x
            elif u in seen:
                e += float(b) * x * nz.get(u, 0.0)
        seen.add(v)
    return e


def self_share(depth: int, n_levels: int) -> float:
    """Cap on the share of the remaining budget a coarser level may use (the next-to-finest gets most)."""
    return 0.25 if depth == n_levels - 2 else 0.12


# ---------------------------------------------------------------------------- any slack CQM (sample_cqm)
@dataclasses.dataclass(frozen=True, eq=False)
class _Dense:
    """A binary CQM whose reals are slacks, as dense arrays over the binaries (for batched scoring).

    ``cons`` rows: (label, lin, Q, offset, sense, rhs, slack) with ``slack`` None or
    (label, coeff a, objective cost, upper bound); the constraint reads
    ``e(x) + a s (sense) rhs``.
    """

    binaries: list[Any]
    lin: Any
    Q: Any
    offset: float
    cons: list[tuple[Any, Any, Any, float, str, float, tuple[Any, float, float, float] | None]]

    def _part(self, X: Any, lin: Any, Q: Any, off: float) -> Any:
        return X @ lin + ((X @ Q) * X).sum(axis=1) + off

    def score(self, X: Any) -> tuple[Any, Any, dict[Any, Any]]:
        """(energy with optimal slacks, feasible mask, slack values) of the rows of X."""
        E = self._part(X, self.lin, self.Q, self.offset)
        ok = np.ones(len(X), dtype=bool)
        slacks: dict[Any, Any] = {}
        for _, lin, Q, off, sense, rhs, sl in self.cons:
            e = self._part(X, lin, Q, off) - rhs
            if sl is None:
                tol = 1e-9 * max(1.0, abs(rhs))
                ok &= (e <= tol) if sense == "<=" else ((e >= -tol) if sense == ">=" else (np.abs(e) <= tol))
                continue
            r, a, cost, ub = sl
            need = np.maximum(0.0, e / -a if sense == "<=" else -e / a)
            ok &= need <= ub * (1 + 1e-9) + 1e-9
            s = np.minimum(need, ub)
            slacks[r] = s
            E = E + cost * s
        return E, ok, slacks


def _dense(cqm: Any) -> _Dense:
    import dimod

    reals = [v for v in cqm.variables if cqm.vartype(v) is dimod.REAL]
    binaries = [v for v in cqm.variables if cqm.vartype(v) is dimod.BINARY]
    if len(binaries) + len(reals) != len(cqm.variables):
        raise _unsupported("it has integer variables (binaries and slack reals only)")
    idx = {v: k for k, v in enumerate(binaries)}
    nb = len(binaries)

    def arrays(qm: Any) -> tuple[Any, Any]:
        lin, Q = np.zeros(nb), np.zeros((nb, nb))
        for v, b in qm.iter_linear():
            if v in idx:
                lin[idx[v]] += b
        for u, v, b in qm.iter_quadratic():
            if u not in idx or v not in idx:
                raise _unsupported(f"the real variable in the product {u!r}*{v!r} is not a slack")
            Q[idx[u], idx[v]] += b
        return lin, Q

    obj = cqm.objective
    lin, Q = arrays(obj)
    cons: list[Any] = []
    homes: dict[Any, int] = {}
    for lab, c in cqm.constraints.items():
        rs = [r for r in reals if r in c.lhs.variables]
        if len(rs) > 1:
            raise _unsupported(f"constraint {lab!r} holds {len(rs)} real variables (at most one slack)")
        sl = None
        if rs:
            r = rs[0]
            cost, a = float(obj.get_linear(r)), float(c.lhs.get_linear(r))
            if cost <= 0 or a == 0 or (a > 0) == (c.sense.value == "<=") or c.sense.value == "==":
                raise _unsupported(f"real {r!r} is not a slack of {lab!r} with a positive cost")
            sl = (r, a, cost, float(cqm.upper_bound(r)))
            homes[r] = homes.get(r, 0) + 1
        cl, cq = arrays(c.lhs)
        cons.append((lab, cl, cq, float(c.lhs.offset), c.sense.value, float(c.rhs), sl))
    if any(homes.get(r, 0) != 1 for r in reals):
        raise _unsupported("a real variable is not the slack of exactly one constraint")
    return _Dense(binaries, lin, Q, float(obj.offset), cons)


def _unsupported(reason: str) -> InvalidInputError:
    return InvalidInputError(
        f"cqm-local's sample_cqm cannot read this CQM: {reason}; solve it with a MIQP back end (scip, gurobi, cplex)"
    )


def _better(a: float, b: float) -> bool:
    """a is a real improvement on b (b may be inf)."""
    return bool(np.isfinite(a) and (not np.isfinite(b) or a < b - 1e-9 * max(1.0, abs(b))))


def _polish(D: _Dense, x: Any, deadline: float) -> tuple[Any, float]:
    """Steepest descent on the true energy over 1-flip and swap moves (feasible moves only), until ``deadline``."""
    n = len(x)
    x = np.asarray(x, dtype=float)
    E, ok, _ = D.score(x[None, :])
    cur = float(E[0]) if ok[0] else np.inf
    while time.perf_counter() < deadline:
        ones, zeros = np.flatnonzero(x > 0.5), np.flatnonzero(x < 0.5)
        flips = np.repeat(x[None, :], n, axis=0)
        flips[np.arange(n), np.arange(n)] = 1.0 - x
        ii, jj = np.repeat(ones, len(zeros)), np.tile(zeros, len(ones))
        swaps = np.repeat(x[None, :], len(ii), axis=0)
        swaps[np.arange(len(ii)), ii] = 0.0
        swaps[np.arange(len(ii)), jj] = 1.0
        X = np.vstack([flips, swaps])
        E, ok, _ = D.score(X)
        E = np.where(ok, E, np.inf)
        k = int(np.argmin(E))
        if not _better(float(E[k]), cur):
            break
        x, cur = X[k], float(E[k])
    return x, cur


def sample_cqm(cqm: Any, *, time_limit_s: float, seed: int = 0, trajectory: bool = False) -> SolveResult:
    """Minimise a binary ``dimod.ConstrainedQuadraticModel`` whose real variables are slacks, offline.

    Every pattern of "which slack constraints are violated" turns the CQM into a quadratic
    objective over the binaries; here the slack constraints enter as Lagrangian terms
    (multipliers drawn in ``[0, cost / |a|]``), the linear constraints as one penalty BQM
    (``dimod.cqm_to_bqm``), and ``dwave.samplers.TabuSampler`` samples the BQMs until the
    budget ends. Every sample is polished by steepest descent on the CQM's energy with its
    optimal slacks. No optimality proof (``optimal=False``, no bound).

    Parameters
    ----------
    cqm
        Binary variables plus reals that are each the slack of one constraint, with a
        positive objective cost, appearing linearly.
    time_limit_s
        Wall-clock budget from the call.
    seed
        Seed of the multipliers and the tabu reads.
    trajectory
        Unused: every improvement of the incumbent is recorded (it costs nothing).

    Raises
    ------
    InvalidInputError
        If the CQM is not of that form (the message names the variable or constraint).
    InfeasibleModelError
        If no feasible sample was found within the budget.
    """
    del trajectory
    import dimod
    from dwave.samplers import TabuSampler

    run = SampleRun("cqm-local", time_limit_s)
    D = _dense(cqm)
    rng = np.random.default_rng(seed)
    deadline = run.t0 + 0.97 * run.time_limit_s
    slack_cons = [c for c in D.cons if c[6] is not None]
    linear_cons = [c for c in D.cons if c[6] is None]
    base = dimod.ConstrainedQuadraticModel()
    base.add_variables("BINARY", D.binaries)
    for lab, cl, _, off, sense, rhs, _ in linear_cons:
        terms = [(D.binaries[i], float(b)) for i, b in enumerate(cl) if b != 0]
        base.add_constraint_from_iterable(terms, sense, rhs=rhs - off, label=str(lab))
    scale = 1.0 + float(np.abs(D.lin).sum() + np.abs(D.Q).sum())
    # the linear constraints as a penalty BQM once (dimod adds its slack binaries); objectives are added to it
    penalty, invert = dimod.cqm_to_bqm(base, lagrange_multiplier=scale)
    sampler = TabuSampler()
    run.built()
    best_x, best_e = None, np.inf
    rounds = 0
    while time.perf_counter() < deadline:
        # the Lagrangian of "e(x) - rhs <= -a s, cost s": multiplier in [0, cost / |a|] per constraint
        lin, Q, off = D.lin.copy(), D.Q.copy(), D.offset
        for _, cl, cq, coff, sense, rhs, (_, a, cost, _) in slack_cons:
            lam = rng.uniform(0.0, cost / abs(a)) * (1.0 if sense == "<=" else -1.0)
            lin, Q, off = lin + lam * cl, Q + lam * cq, off + lam * (coff - rhs)
        obj = dimod.BinaryQuadraticModel(
            {D.binaries[i]: float(b) for i, b in enumerate(lin)},
            {(D.binaries[i], D.binaries[j]): float(Q[i, j]) for i, j in zip(*np.nonzero(Q), strict=True)},
            off,
            "BINARY",
        )
        bqm = penalty.copy()
        bqm.update(obj)
        left_ms = int(1000 * (deadline - time.perf_counter()))
        if left_ms <= 5:
            break
        ss = sampler.sample(bqm, num_reads=2, timeout=min(50, left_ms), seed=int(rng.integers(2**31 - 1)))
        for rec in ss.samples():
            full = invert(dict(rec))
            x, e = _polish(D, np.array([full[v] for v in D.binaries], dtype=float), deadline)
            if _better(e, best_e):
                best_x, best_e = x, e
                run.add(e, None)
            if time.perf_counter() >= deadline:
                break
        rounds += 1
    if best_x is None:
        msg = f"cqm-local found no feasible sample within {time_limit_s:g} s; try increasing time_limit_s"
        raise InfeasibleModelError(msg)
    note = (
        f"heuristic (no proof): {rounds} Lagrangian BQMs sampled by TabuSampler, each sample polished by "
        f"steepest descent on the CQM's energy"
    )
    sample = _with_slacks(D, dict(zip(D.binaries, best_x.tolist(), strict=True)))
    return run.finish(sample, status="feasible", optimal=False, objective=best_e, notes=(note,))


def complete_slacks(cqm: Any, x: dict[Any, float]) -> dict[Any, float]:
    """``x`` (values of the binaries) plus each slack real at its optimal (smallest feasible) value."""
    return _with_slacks(_dense(cqm), x)


def _with_slacks(D: _Dense, x: dict[Any, float]) -> dict[Any, float]:
    _, _, slacks = D.score(np.array([[float(x[v]) for v in D.binaries]]))
    out = dict(x)
    out.update({r: float(s[0]) for r, s in slacks.items()})
    return out
