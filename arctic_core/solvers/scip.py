"""SCIP back end: a CQM as a PySCIPOpt MIQP/MIQCP (open source, no size limit); routes as a tight turn-flow MILP."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from scipy.sparse.csgraph import dijkstra

from arctic_core.errors import InfeasibleModelError
from arctic_core.routing.recovery import route_rows_feasible
from arctic_core.solvers.base import SampleRun, Solver, SolveResult, remaining_budget, require_model
from arctic_core.solvers.miqp import FlatCQM, check_budget, flatten_cqm, infeasible_text, no_solution_text

if TYPE_CHECKING:
    from arctic_core.routing.model import RoutingModel
    from arctic_core.routing.problem import RoutingProblem

#: Heuristics settings accepted by ``heuristics=`` (SCIP_PARAMSETTING names).
HEURISTICS = ("default", "aggressive", "fast", "off")
#: SCIP settings for the turn-flow routing MILP, measured on `small` (docs/benchmarks.md "SCIP on the presets"):
#: its root LP is a large, degenerate network LP that the primal simplex with quick steepest-edge pricing solves
#: 2-4x faster than the defaults, and presolve probing alone took 38 s of a 40 s run without finishing.
ROUTING_PARAMS: dict[str, Any] = {"lp/initalgorithm": "p", "lp/pricing": "q", "propagating/probing/maxprerounds": 0}
#: The model build checks the budget every this many rows.
BUILD_CHECK_ROWS = 5000


@dataclasses.dataclass(frozen=True)
class TurnFlow:
    """The routing model's turn products as a flow over arc states (the arc-expanded graph).

    ``pairs[p] = (x label of arc a, x label of arc b)`` for every allowed turn a -> b; ``out_rows`` maps the
    x label of an arc to the pairs leaving it (every route arc into a cell other than the goal is followed by
    exactly one turn), ``in_rows`` the x label of an arc to the pairs entering it (every route arc out of a
    cell other than the start is preceded by one). With y_p >= 0 and sum_p y_p = x on those rows, y_ab equals
    x_a x_b on every route, so the objective's products become linear; the LP relaxation then contains the
    arc-expanded shortest-walk relaxation instead of the products' weak McCormick one.
    """

    pairs: list[tuple[str, str]]
    out_rows: dict[str, list[int]]
    in_rows: dict[str, list[int]]


#: Seconds SCIP takes to free its model, per variable and constraint (measured 1.9-2.3 us on the 2-core test
#: machine for the small and nsr turn-flow models, 0.12 M and 0.81 M items): held back from its time limit.
FREE_S_PER_ITEM = 2.5e-6


def sample_cqm(
    cqm: Any,
    *,
    time_limit_s: float,
    mip_gap: float = 1e-9,
    seed: int | None = None,
    trajectory: bool = False,
    turn_flow: TurnFlow | None = None,
    warm_start: Mapping[Any, float] | None = None,
    heuristics: str = "default",
) -> SolveResult:
    """Minimise a ``dimod.ConstrainedQuadraticModel`` with SCIP.

    Parameters
    ----------
    cqm
        The model.
    time_limit_s
        Wall-clock budget from the call (building the PySCIPOpt model included).
    mip_gap, seed
        SCIP's ``limits/gap`` and ``randomization/randomseedshift`` (None: SCIP's default).
    trajectory
        Record incumbent and dual bound through a SCIP event handler (best solution found, node solved).
    turn_flow
        Linearise the objective's turn products with these flow rows (:func:`turn_flow`, routing models only);
        None: the quadratic objective goes to SCIP as one epigraph constraint.
    warm_start
        A feasible sample given to SCIP as its first solution (variables it lacks are 0).
    heuristics
        SCIP's primal heuristics setting, one of :data:`HEURISTICS`.

    Raises
    ------
    InfeasibleModelError
        If the model is infeasible or no feasible solution was found within the budget.
    """
    import pyscipopt as ps

    run = SampleRun("scip", time_limit_s)
    flat = flatten_cqm(cqm)
    m, xs, extra = _to_scip(flat, turn_flow, run)
    m.setParam("limits/gap", float(mip_gap))
    if seed is not None:
        m.setParam("randomization/randomseedshift", int(seed))
    if heuristics != "default":
        m.setHeuristics(getattr(ps.SCIP_PARAMSETTING, heuristics.upper()))
    if turn_flow is not None:
        for key, val in ROUTING_PARAMS.items():
            m.setParam(key, val)
    notes: list[str] = []
    if warm_start is not None:
        notes.append(_warm_start(m, flat, xs, extra, warm_start))
    # freeing the model when this returns is inside the budget too
    m.setParam("limits/time", max(0.01, run.built() - FREE_S_PER_ITEM * (m.getNVars() + m.getNConss())))
    if trajectory:
        events = (ps.SCIP_EVENTTYPE.BESTSOLFOUND, ps.SCIP_EVENTTYPE.NODESOLVED)

        class Recorder(ps.Eventhdlr):  # type: ignore[misc]
            def eventinit(self) -> None:
                for ev in events:
                    self.model.catchEvent(ev, self)

            def eventexit(self) -> None:
                for ev in events:
                    self.model.dropEvent(ev, self)

            def eventexec(self, event: Any) -> None:
                inc = self.model.getPrimalbound() if self.model.getNSols() else None
                run.add(inc, self.model.getDualbound())

        m.includeEventhdlr(Recorder(), "trajectory", "records incumbent and dual bound")
    m.optimize()
    st = m.getStatus()
    if st == "infeasible":
        raise InfeasibleModelError(infeasible_text("SCIP", st))
    if m.getNSols() == 0:
        raise InfeasibleModelError(no_solution_text("SCIP", time_limit_s, st))
    best = m.getBestSol()
    optimal = st == "optimal"
    return run.finish(
        {lab: float(m.getSolVal(best, x)) for lab, x in zip(flat.labels, xs, strict=True)},
        status="optimal" if optimal else ("time_limit" if st == "timelimit" else str(st)),
        optimal=optimal,
        objective=float(m.getSolObjVal(best)),
        bound=float(m.getDualbound()),
        raw={"scip_status": st, "nodes": int(m.getNNodes()), "turn_flow": turn_flow is not None,
             "heuristics": heuristics},
        notes=tuple(n for n in notes if n),
    )


class ScipSolver(Solver):
    """PySCIPOpt on the same CQM; for routes with the turn products as a flow and a fewest-hops warm start."""

    name: ClassVar[str] = "scip"
    label: ClassVar[str] = "SCIP (MIQP, open source)"
    extra: ClassVar[str] = "pip install pyscipopt"
    modules: ClassVar[tuple[str, ...]] = ("pyscipopt",)
    options: ClassVar[tuple[str, ...]] = ("mip_gap", "seed")  # SCIP runs single-threaded here

    def sample_cqm(self, cqm: Any, *, time_limit_s: float, trajectory: bool = False, **opts: Any) -> SolveResult:
        """See :func:`arctic_core.solvers.scip.sample_cqm`."""
        return sample_cqm(cqm, time_limit_s=time_limit_s, trajectory=trajectory, **opts)

    def solve(
        self, problem: RoutingProblem, *, model: RoutingModel | None, time_limit_s: float, **opts: Any
    ) -> SolveResult:
        """The routing model with its turn products as a flow over arc states (:class:`TurnFlow`: the same optimum,
        a far tighter LP) and the fewest-hops route as a warm start (``opts``: ``turn_flow=False`` /
        ``warm_start=False`` switch either off, ``heuristics=`` sets SCIP's heuristics)."""
        t0 = time.perf_counter()
        M = require_model(self.name, model)
        use_flow = bool(opts.pop("turn_flow", True))
        use_warm = bool(opts.pop("warm_start", True))
        heur = str(opts.pop("heuristics", "default"))
        warm = fewest_hops_sample(problem, M) if use_warm else None
        flow = turn_flow(M) if use_flow else None
        # the budget covers the warm start and the flow rows
        return sample_cqm(M.cqm, time_limit_s=remaining_budget(time_limit_s, time.perf_counter() - t0), turn_flow=flow,
                          warm_start=warm, heuristics=heur, **self.pick(opts))


def turn_flow(model: RoutingModel) -> TurnFlow:
    """The :class:`TurnFlow` of a routing model: every turn between two kept arcs that is not forbidden."""
    P = model.problem
    kept = np.zeros(P.n_arcs, dtype=bool)
    kept[model.arcs] = True
    ok = kept[P.turn_a] & kept[P.turn_b]
    ok[model.forbidden_turns] = False
    label = dict(zip(model.arcs.tolist(), model.x_labels, strict=True))
    pairs: list[tuple[str, str]] = []
    out_rows: dict[str, list[int]] = {}
    in_rows: dict[str, list[int]] = {}
    for p, (a, b) in enumerate(zip(P.turn_a[ok].tolist(), P.turn_b[ok].tolist(), strict=True)):
        la, lb = label[a], label[b]
        pairs.append((la, lb))
        if P.arc_v[a] != P.goal:
            out_rows.setdefault(la, []).append(p)
        if P.arc_u[b] != P.start:
            in_rows.setdefault(lb, []).append(p)
    for a in model.arcs.tolist():  # a kept arc with no allowed continuation (or origin) can carry no route
        la = label[a]
        if P.arc_v[a] != P.goal:
            out_rows.setdefault(la, [])
        if P.arc_u[a] != P.start:
            in_rows.setdefault(la, [])
    return TurnFlow(pairs, out_rows, in_rows)


def fewest_hops_sample(problem: RoutingProblem, model: RoutingModel) -> dict[str, float] | None:
    """The model sample of a fewest-hops route (breadth-first over the model's arcs; costs are not looked at).

    None when that route is not feasible in the model (a forbidden turn, an arc pruned away).
    """
    from scipy.sparse import csr_matrix

    P = problem
    a = model.arcs
    G = csr_matrix((np.ones(len(a)), (P.arc_u[a], P.arc_v[a])), shape=(P.n_nodes, P.n_nodes))
    _, pred = dijkstra(G, directed=True, indices=P.start, unweighted=True, return_predecessors=True)
    if pred[P.goal] < 0:
        return None
    back = [P.goal]
    while back[-1] != P.start:
        back.append(int(pred[back[-1]]))
    route = np.asarray(back[::-1], dtype=np.int64)
    try:
        sample = model.route_sample(route)
    except Exception:
        return None
    return sample if route_rows_feasible(model, sample, route) else None  # the rows a route can violate


# ---------------------------------------------------------------------------- translation
def _to_scip(flat: FlatCQM, flow: TurnFlow | None, run: SampleRun) -> tuple[Any, list[Any], dict[str, Any]]:
    """The PySCIPOpt model of a flattened CQM, its variables (in ``flat.labels`` order) and the added ones.

    Building checks the run's budget every :data:`BUILD_CHECK_ROWS` rows and stops with
    :class:`InfeasibleModelError` when it is spent (nothing to solve with).
    """
    import pyscipopt as ps

    m = ps.Model()
    m.hideOutput()
    vt = {"BINARY": "B", "INTEGER": "I", "REAL": "C"}
    xs = [
        m.addVar(name=str(lab), vtype=vt[t], lb=lo, ub=hi)
        for lab, t, lo, hi in zip(flat.labels, flat.vartypes, flat.lower, flat.upper, strict=True)
    ]
    extra: dict[str, Any] = {"y": [], "pairs": [], "z": None}

    def expr(lin: list[tuple[int, float]], quad: list[tuple[int, int, float]]) -> Any:
        e = ps.quicksum(b * xs[i] for i, b in lin)
        return e + ps.quicksum(b * xs[i] * xs[j] for i, j, b in quad) if quad else e

    quad = flat.obj_quadratic
    lin = expr(flat.obj_linear, [])
    if flow is not None:
        idx = {lab: k for k, lab in enumerate(flat.labels)}
        pairs = [(idx[a], idx[b]) for a, b in flow.pairs]
        where = {p: k for k, p in enumerate(pairs)} | {(b, a): k for k, (a, b) in enumerate(pairs)}
        coef = np.zeros(len(pairs))
        rest = []
        for i, j, b in quad:
            k = where.get((i, j))
            if k is None:
                rest.append((i, j, b))
            else:
                coef[k] += b
        quad = rest
        ys = [m.addVar(name=f"y{k}", vtype="C", lb=0.0, ub=None) for k in range(len(pairs))]
        lin = lin + ps.quicksum(float(c) * ys[k] for k, c in enumerate(coef) if c)
        for rows, tag in ((flow.out_rows, "yout"), (flow.in_rows, "yin")):
            for r, (lab, ps_) in enumerate(rows.items()):
                m.addCons(ps.quicksum(ys[p] for p in ps_) == xs[idx[lab]], name=f"{tag}[{lab}]")
                check_budget(run, "SCIP", r, BUILD_CHECK_ROWS)
        extra["y"], extra["pairs"] = ys, pairs
    if quad:
        # SCIP wants a linear objective: minimise z with z >= (quadratic part), the usual epigraph
        z = m.addVar(name="__obj_quadratic", vtype="C", lb=None, ub=None)
        m.addCons(z >= expr([], quad), name="__obj_epigraph")
        extra["z"], extra["quad"] = z, quad
        m.setObjective(lin + z + flat.obj_offset, "minimize")
    else:
        m.setObjective(lin + flat.obj_offset, "minimize")
    for r, (label, terms, cq, s, rhs) in enumerate(flat.constraints):
        e = expr(terms, cq)
        m.addCons(e <= rhs if s == "<=" else (e >= rhs if s == ">=" else e == rhs), name=label)
        check_budget(run, "SCIP", r, BUILD_CHECK_ROWS)
    return m, xs, extra


def _warm_start(m: Any, flat: FlatCQM, xs: list[Any], extra: dict[str, Any], sample: Mapping[Any, float]) -> str:
    """Hand ``sample`` to SCIP as a solution (turn-flow and epigraph variables completed); a note of the outcome."""
    vals = np.array([float(sample.get(lab, 0.0)) for lab in flat.labels])
    sol = m.createSol()
    for x, v in zip(xs, vals.tolist(), strict=True):
        if v:
            m.setSolVal(sol, x, v)
    for y, (i, j) in zip(extra["y"], extra["pairs"], strict=True):
        if vals[i] * vals[j]:
            m.setSolVal(sol, y, float(vals[i] * vals[j]))
    if extra["z"] is not None:
        m.setSolVal(sol, extra["z"], float(sum(b * vals[i] * vals[j] for i, j, b in extra["quad"])))
    ok = m.addSol(sol, free=True)
    return "SCIP warm start: the fewest-hops route" + ("" if ok else " (rejected by SCIP)")
