"""Solving any dimod CQM (quadratic constraints allowed) with each back end, recording the incumbent/bound trajectory.

The routing adapters (:mod:`arctic_core.solvers.gurobi`, ``cplex``, ``scip``) read a
:class:`~arctic_core.routing.model.RoutingModel` and recover a route; the synthetic benchmark
(:mod:`arctic_core.experiments.synthetic`) has neither, and two quadratic constraints that
:func:`arctic_core.solvers._common.flatten_cqm` rejects. This module reuses the adapters'
model builders (``_to_gurobi``, ``_to_docplex``, ``_to_scip``) and licence checks for the
linear part, adds the quadratic constraints, and records the run through each solver's
own callback: Gurobi MIP callback, docplex progress listeners, a SCIP event handler.

``cqm-local`` here is a generic offline CQM heuristic (the routing ``cqm-local`` is a
route decomposition and cannot read an arbitrary CQM): for binary CQMs whose real
variables are slacks (each with a positive objective cost, appearing linearly), every
pattern of "which slack constraints are violated" turns the CQM into a quadratic
objective over the binaries; the linear constraints go through ``dimod.cqm_to_bqm`` and
``dwave.samplers.TabuSampler`` samples the BQM, restarted from the incumbent, until the
budget ends. Every sample is scored on the original CQM with its optimal slacks. No
optimality proof (``optimal=False``).

Times are wall-clock from the call, so they include building the solver's model.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from typing import Any

import numpy as np

from arctic_core.errors import InfeasibleModelError, InvalidInputError, LicenceLimitError, SolverUnavailableError
from arctic_core.solvers._common import FlatCQM, module_missing, relative_gap

log = logging.getLogger(__name__)

#: Back ends :func:`solve_cqm` knows.
GENERIC_BACKENDS = ("gurobi", "cplex", "scip", "cqm-local", "dwave-hybrid")
#: Relative tolerance of "reached the final objective" (time to best).
BEST_RTOL = 1e-6

QuadCons = tuple[str, list[tuple[int, float]], list[tuple[int, int, float]], str, float]


@dataclasses.dataclass(frozen=True, eq=False)
class GenericResult:
    """Outcome of one :func:`solve_cqm` run.

    ``trajectory`` rows are ``(t_s, incumbent, bound)`` with ``t_s`` from the call
    (model build included); ``time_to_best_s`` is when the final objective was first
    reached; ``total_s`` the whole call. ``licence`` says what the size check found.
    """

    backend: str
    status: str
    optimal: bool
    objective: float | None
    bound: float | None
    gap: float | None
    sample: dict[Any, float]
    time_to_best_s: float | None
    total_s: float
    build_s: float
    trajectory: list[tuple[float, float | None, float | None]]
    licence: str = ""
    notes: tuple[str, ...] = ()

    def row(self) -> dict[str, Any]:
        """Flat dict for tables (no sample, no trajectory)."""
        return {
            "backend": self.backend,
            "status": self.status,
            "optimal": self.optimal,
            "objective": self.objective,
            "bound": self.bound,
            "gap_pct": None if self.gap is None else 100.0 * self.gap,
            "time_to_best_s": self.time_to_best_s,
            "time_to_optimal_s": self.total_s if self.optimal else None,
            "total_s": self.total_s,
            "build_s": self.build_s,
            "licence": self.licence,
            "notes": " | ".join(self.notes),
        }


def unavailable_reason(backend: str) -> str:
    """'' if ``backend`` can run here, else why not (never raises)."""
    try:
        if backend == "gurobi":
            from arctic_core.solvers.gurobi import GurobiSolver

            return GurobiSolver().unavailable_reason()
        if backend == "cplex":
            from arctic_core.solvers.cplex import CplexSolver

            return CplexSolver().unavailable_reason()
        if backend == "scip":
            return module_missing("pyscipopt")
        if backend == "cqm-local":
            return module_missing("dimod", "dwave.samplers")
        if backend == "dwave-hybrid":
            from arctic_core.solvers.dwave_hybrid import DWaveHybridSolver

            return DWaveHybridSolver().unavailable_reason()
    except Exception as exc:
        return f"check failed: {exc}"
    return f"unknown back end {backend!r}; known: {', '.join(GENERIC_BACKENDS)}"


def flatten_with_quadratic(cqm: Any) -> tuple[FlatCQM, list[QuadCons]]:
    """Index form of a CQM: linear constraints in the :class:`FlatCQM`, quadratic ones listed apart."""
    labels = list(cqm.variables)
    idx = {v: k for k, v in enumerate(labels)}
    obj = cqm.objective
    lin_cons: list[tuple[str, list[tuple[int, float]], str, float]] = []
    quad_cons: list[QuadCons] = []
    for label, c in cqm.constraints.items():
        terms = [(idx[v], float(b)) for v, b in c.lhs.iter_linear() if b != 0]
        rhs = float(c.rhs - c.lhs.offset)
        if c.lhs.is_linear():
            lin_cons.append((str(label), terms, c.sense.value, rhs))
        else:
            q = [(idx[u], idx[v], float(b)) for u, v, b in c.lhs.iter_quadratic() if b != 0]
            quad_cons.append((str(label), terms, q, c.sense.value, rhs))
    flat = FlatCQM(
        labels=labels,
        vartypes=[cqm.vartype(v).name for v in labels],
        lower=[float(cqm.lower_bound(v)) for v in labels],
        upper=[float(cqm.upper_bound(v)) for v in labels],
        obj_linear=[(idx[v], float(b)) for v, b in obj.iter_linear() if b != 0],
        obj_quadratic=[(idx[u], idx[v], float(b)) for u, v, b in obj.iter_quadratic() if b != 0],
        obj_offset=float(obj.offset),
        constraints=lin_cons,
    )
    return flat, quad_cons


def check_licence(backend: str, cqm: Any) -> str:
    """Probe the installed licence with a model of this size; raise :class:`LicenceLimitError` if too small.

    Returns a one-line statement of what was checked.
    """
    n_vars, n_cons = len(cqm.variables), len(cqm.constraints)
    if backend == "gurobi":
        from arctic_core.solvers import gurobi

        gurobi.check_licence(n_vars, n_cons, quadratic=True)
        lim = gurobi.licence_variable_limit(quadratic=True, upto=2001)
        cap = "no size limit found up to 2,000" if lim is None else f"size-limited: <= {lim} variables once quadratic"
        return f"gurobi licence accepts {n_vars} variables / {n_cons} constraints ({cap})"
    if backend == "cplex":
        from arctic_core.solvers import cplex

        cplex.check_licence(n_vars, n_cons)
        limits = cplex._limits_text(1001, 1) or "no limit hit"
        return f"cplex accepts {n_vars} variables / {n_cons} constraints ({limits})"
    return f"{backend}: no licence size limit"


def solve_cqm(
    cqm: Any,
    backend: str,
    *,
    time_limit_s: float,
    threads: int = 1,
    seed: int = 0,
    mip_gap: float = 0.0,
) -> GenericResult:
    """Minimise ``cqm`` with ``backend``; see the module docstring.

    Raises
    ------
    SolverUnavailableError
        The back end is missing (message says what to install/configure), or
        :class:`LicenceLimitError` if the licence cannot hold the model.
    InfeasibleModelError
        No feasible solution was found within the budget.
    """
    if not time_limit_s > 0:
        msg = f"`time_limit_s` must be > 0 seconds, got {time_limit_s!r}"
        raise InvalidInputError(msg)
    reason = unavailable_reason(backend)
    if reason:
        msg = f"back end {backend!r} cannot run: {reason}"
        raise SolverUnavailableError(msg)
    licence = check_licence(backend, cqm)  # before the clock: a probe, not the solver's work
    t0 = time.perf_counter()
    run = {"gurobi": _gurobi, "cplex": _cplex, "scip": _scip, "cqm-local": _cqm_local, "dwave-hybrid": _hybrid}
    res = run[backend](cqm, t0=t0, time_limit_s=float(time_limit_s), threads=threads, seed=seed, mip_gap=mip_gap)
    return dataclasses.replace(res, licence=licence)


# ---------------------------------------------------------------------------- helpers
class _Trace:
    """Incumbent/bound rows, kept only when something changed."""

    def __init__(self, t0: float) -> None:
        self.t0 = t0
        self.rows: list[tuple[float, float | None, float | None]] = []

    def add(self, inc: float | None, bnd: float | None, *, t: float | None = None) -> None:
        inc = None if inc is None or not np.isfinite(inc) or abs(inc) >= 1e19 else float(inc)
        bnd = None if bnd is None or not np.isfinite(bnd) or abs(bnd) >= 1e19 else float(bnd)
        if self.rows and self.rows[-1][1:] == (inc, bnd):
            return
        self.rows.append((time.perf_counter() - self.t0 if t is None else t, inc, bnd))

    def time_to(self, objective: float | None) -> float | None:
        if objective is None:
            return None
        tol = BEST_RTOL * max(1.0, abs(objective))
        for t, inc, _ in self.rows:
            if inc is not None and inc <= objective + tol:
                return t
        return None


def _finish(
    backend: str,
    trace: _Trace,
    *,
    status: str,
    optimal: bool,
    obj: float | None,
    bound: float | None,
    sample: dict[Any, float],
    build_s: float,
    licence: str = "",
    notes: tuple[str, ...] = (),
) -> GenericResult:
    total = time.perf_counter() - trace.t0
    if obj is not None:
        trace.add(obj, bound, t=total)
    ttb = trace.time_to(obj)
    return GenericResult(
        backend=backend,
        status=status,
        optimal=optimal,
        objective=obj,
        bound=bound,
        gap=relative_gap(obj, bound),
        sample=sample,
        time_to_best_s=ttb if ttb is not None else total,
        total_s=total,
        build_s=build_s,
        trajectory=trace.rows,
        licence=licence,
        notes=notes,
    )


# ---------------------------------------------------------------------------- gurobi
def _gurobi(cqm: Any, *, t0: float, time_limit_s: float, threads: int, seed: int, mip_gap: float) -> GenericResult:
    import gurobipy as gp

    from arctic_core.solvers.gurobi import SIZE_LIMIT_ERRNO, _limit_error, _to_gurobi

    GRB = gp.GRB
    flat, quad = flatten_with_quadratic(cqm)
    m, xs = _to_gurobi(flat, gp)
    sense = {"<=": GRB.LESS_EQUAL, ">=": GRB.GREATER_EQUAL, "==": GRB.EQUAL}
    for label, lin, q, s, rhs in quad:
        e = gp.QuadExpr()
        if lin:
            e.addTerms([b for _, b in lin], [xs[i] for i, _ in lin])
        e.addTerms([b for *_, b in q], [xs[i] for i, _, _ in q], [xs[j] for _, j, _ in q])
        m.addQConstr(e, sense[s], rhs, name=label)
    m.Params.NonConvex = 2
    m.Params.TimeLimit = max(0.01, time_limit_s - (time.perf_counter() - t0))
    m.Params.MIPGap = mip_gap
    m.Params.Threads = threads
    m.Params.Seed = seed
    trace = _Trace(t0)
    build_s = time.perf_counter() - t0

    def cb(model: Any, where: int) -> None:
        if where == GRB.Callback.MIP:
            trace.add(model.cbGet(GRB.Callback.MIP_OBJBST), model.cbGet(GRB.Callback.MIP_OBJBND))
        elif where == GRB.Callback.MIPSOL:
            trace.add(model.cbGet(GRB.Callback.MIPSOL_OBJ), model.cbGet(GRB.Callback.MIPSOL_OBJBND))

    try:
        m.optimize(cb)
    except gp.GurobiError as exc:
        if exc.errno == SIZE_LIMIT_ERRNO:
            raise _limit_error(len(flat.labels), len(flat.constraints) + len(quad), True) from exc
        raise
    if m.SolCount == 0:
        msg = f"Gurobi found no feasible solution within {time_limit_s:g} s (status {m.Status})"
        raise InfeasibleModelError(msg)
    optimal = m.Status == GRB.OPTIMAL
    status = "optimal" if optimal else ("time_limit" if m.Status == GRB.TIME_LIMIT else f"gurobi_status_{m.Status}")
    sample = dict(zip(flat.labels, (v.X for v in xs), strict=True))
    return _finish(
        "gurobi",
        trace,
        status=status,
        optimal=optimal,
        obj=float(m.ObjVal),
        bound=float(m.ObjBound),
        sample=sample,
        build_s=build_s,
    )


# ---------------------------------------------------------------------------- cplex
def _cplex(cqm: Any, *, t0: float, time_limit_s: float, threads: int, seed: int, mip_gap: float) -> GenericResult:
    from docplex.mp.progress import ProgressClock, ProgressListener
    from docplex.mp.utils import DOcplexLimitsExceeded

    from arctic_core.solvers.cplex import _limit_error, _to_docplex

    flat, quad = flatten_with_quadratic(cqm)
    m, xs = _to_docplex(flat)  # sets optimalitytarget = 3 (global optimum of the nonconvex model)
    for label, lin, q, s, rhs in quad:
        e = m.scal_prod([xs[i] for i, _ in lin], [b for _, b in lin]) + m.sum(b * xs[i] * xs[j] for i, j, b in q)
        ct = e <= rhs if s == "<=" else (e >= rhs if s == ">=" else e == rhs)
        m.add_constraint(ct, ctname=label)
    m.parameters.optimalitytarget = 3
    m.parameters.threads = threads
    m.parameters.randomseed = seed
    m.parameters.mip.tolerances.mipgap = mip_gap
    m.set_time_limit(max(0.01, time_limit_s - (time.perf_counter() - t0)))
    trace = _Trace(t0)
    build_s = time.perf_counter() - t0

    class _Listener(ProgressListener):  # type: ignore[misc]
        def notify_progress(self, pd: Any) -> None:
            trace.add(pd.current_objective if pd.has_incumbent else None, pd.best_bound)

    # docplex progress listeners (MIP info callbacks) fire for MIQPs but not on the nonconvex MIQCP path,
    # so the node log is parsed as well, each line timestamped when CPLEX writes it
    m.add_progress_listener(_Listener(ProgressClock.Gap))
    m.add_progress_listener(_Listener(ProgressClock.BestBound))
    stream = _CplexLog(trace)
    try:
        sol = m.solve(log_output=stream)
    except DOcplexLimitsExceeded as exc:
        raise _limit_error(len(flat.labels), len(flat.constraints) + len(quad), str(exc)) from exc
    trace.rows.sort(key=lambda r: r[0])
    det = m.solve_details
    text = str(det.status)
    if sol is None:
        msg = f"CPLEX found no feasible solution within {time_limit_s:g} s ({text})"
        raise InfeasibleModelError(msg)
    try:
        bound = float(det.best_bound)
    except (TypeError, ValueError):
        bound = None
    low = text.lower()
    optimal = "optimal" in low and "tolerance" not in low
    status = "optimal" if optimal else ("time_limit" if "time limit" in low else "feasible")
    sample = dict(zip(flat.labels, sol.get_values(xs), strict=True))
    return _finish(
        "cplex",
        trace,
        status=status,
        optimal=optimal,
        obj=float(sol.objective_value),
        bound=bound,
        sample=sample,
        build_s=build_s,
        notes=(f"CPLEX: {text}",),
    )


class _CplexLog:
    """A text stream for CPLEX's log that turns node-log lines into trajectory rows.

    Node-log columns are right-aligned under the header ``Node Left Objective IInf
    Best Integer Best Bound ItCnt Gap``; a cell that is not a number (``Cuts: 35``) keeps
    the previous value.
    """

    def __init__(self, trace: _Trace) -> None:
        self.trace = trace
        self.buf = ""
        self.cols: tuple[int, int] | None = None  # (start of Best Integer - 1, end of Best Bound)
        self.inc: float | None = None
        self.bnd: float | None = None

    def write(self, text: str) -> int:
        self.buf += text
        while "\n" in self.buf:
            line, self.buf = self.buf.split("\n", 1)
            self._line(line)
        return len(text)

    def flush(self) -> None:
        return None

    def _line(self, line: str) -> None:
        if "Best Integer" in line and "Best Bound" in line:
            self.cols = (line.index("Best Integer") - 1, line.index("Best Bound") + len("Best Bound"))
            return
        if self.cols is None or not line.strip() or not (line.lstrip()[:1].isdigit() or line.lstrip()[:1] == "*"):
            return
        a, b = self.cols  # Best Integer spans [a, a + 13), Best Bound ends at b
        self.inc = _num(line[a : a + 13], self.inc)
        self.bnd = _num(line[a + 13 : b], self.bnd)
        self.trace.add(self.inc, self.bnd)


def _num(text: str, default: float | None) -> float | None:
    try:
        return float(text.strip())
    except ValueError:
        return default


# ---------------------------------------------------------------------------- scip
def _scip(cqm: Any, *, t0: float, time_limit_s: float, threads: int, seed: int, mip_gap: float) -> GenericResult:
    del threads
    import pyscipopt as ps

    from arctic_core.solvers.scip import _to_scip

    flat, quad = flatten_with_quadratic(cqm)
    m, xs = _to_scip(flat)
    for label, lin, q, s, rhs in quad:
        e = ps.quicksum(b * xs[i] for i, b in lin) + ps.quicksum(b * xs[i] * xs[j] for i, j, b in q)
        m.addCons(e <= rhs if s == "<=" else (e >= rhs if s == ">=" else e == rhs), name=label)
    m.setParam("limits/time", max(0.01, time_limit_s - (time.perf_counter() - t0)))
    m.setParam("limits/gap", mip_gap)
    m.setParam("randomization/randomseedshift", seed)
    trace = _Trace(t0)
    build_s = time.perf_counter() - t0

    class _Events(ps.Eventhdlr):  # type: ignore[misc]
        def eventinit(self) -> None:
            self.model.catchEvent(ps.SCIP_EVENTTYPE.BESTSOLFOUND, self)
            self.model.catchEvent(ps.SCIP_EVENTTYPE.NODESOLVED, self)

        def eventexit(self) -> None:
            self.model.dropEvent(ps.SCIP_EVENTTYPE.BESTSOLFOUND, self)
            self.model.dropEvent(ps.SCIP_EVENTTYPE.NODESOLVED, self)

        def eventexec(self, event: Any) -> None:
            inc = self.model.getPrimalbound() if self.model.getNSols() else None
            trace.add(inc, self.model.getDualbound())

    m.includeEventhdlr(_Events(), "trajectory", "records incumbent and dual bound")
    m.optimize()
    st = m.getStatus()
    if m.getNSols() == 0:
        msg = f"SCIP found no feasible solution within {time_limit_s:g} s (status {st})"
        raise InfeasibleModelError(msg)
    best = m.getBestSol()
    sample = {lab: float(m.getSolVal(best, x)) for lab, x in zip(flat.labels, xs, strict=True)}
    optimal = st == "optimal"
    status = "optimal" if optimal else ("time_limit" if st == "timelimit" else str(st))
    return _finish(
        "scip",
        trace,
        status=status,
        optimal=optimal,
        obj=float(m.getObjVal()),
        bound=float(m.getDualbound()),
        sample=sample,
        build_s=build_s,
    )


# ---------------------------------------------------------------------------- cqm-local (generic)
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
        msg = "generic cqm-local handles binary CQMs (plus slack reals); this one has integer variables"
        raise InvalidInputError(msg)
    idx = {v: k for k, v in enumerate(binaries)}
    nb = len(binaries)

    def arrays(qm: Any) -> tuple[Any, Any]:
        lin, Q = np.zeros(nb), np.zeros((nb, nb))
        for v, b in qm.iter_linear():
            if v in idx:
                lin[idx[v]] += b
        for u, v, b in qm.iter_quadratic():
            if u not in idx or v not in idx:
                msg = f"generic cqm-local: the real variable in the product {u!r}*{v!r} is not a slack"
                raise InvalidInputError(msg)
            Q[idx[u], idx[v]] += b
        return lin, Q

    obj = cqm.objective
    lin, Q = arrays(obj)
    cons: list[Any] = []
    homes: dict[Any, int] = {}
    for lab, c in cqm.constraints.items():
        rs = [r for r in reals if r in c.lhs.variables]
        if len(rs) > 1:
            msg = f"generic cqm-local: constraint {lab!r} holds {len(rs)} real variables (at most one slack)"
            raise InvalidInputError(msg)
        sl = None
        if rs:
            r = rs[0]
            cost, a = float(obj.get_linear(r)), float(c.lhs.get_linear(r))
            if cost <= 0 or a == 0 or (a > 0) == (c.sense.value == "<=") or c.sense.value == "==":
                msg = f"generic cqm-local: real {r!r} is not a slack of {lab!r} with a positive cost"
                raise InvalidInputError(msg)
            sl = (r, a, cost, float(cqm.upper_bound(r)))
            homes[r] = homes.get(r, 0) + 1
        cl, cq = arrays(c.lhs)
        cons.append((lab, cl, cq, float(c.lhs.offset), c.sense.value, float(c.rhs), sl))
    if any(homes.get(r, 0) != 1 for r in reals):
        msg = "generic cqm-local: every real variable must be the slack of exactly one constraint"
        raise InvalidInputError(msg)
    return _Dense(binaries, lin, Q, float(obj.offset), cons)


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


def _cqm_local(cqm: Any, *, t0: float, time_limit_s: float, threads: int, seed: int, mip_gap: float) -> GenericResult:
    """Tabu on Lagrangian BQMs (multipliers of the slack constraints drawn in [0, cost]), each sample polished."""
    del threads, mip_gap
    import dimod
    from dwave.samplers import TabuSampler

    D = _dense(cqm)
    rng = np.random.default_rng(seed)
    deadline = t0 + 0.97 * time_limit_s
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
    trace = _Trace(t0)
    build_s = time.perf_counter() - t0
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
                trace.add(e, None)
            if time.perf_counter() >= deadline:
                break
        rounds += 1
    if best_x is None:
        msg = f"cqm-local found no feasible sample within {time_limit_s:g} s; try increasing time_limit_s"
        raise InfeasibleModelError(msg)
    _, _, slacks = D.score(best_x[None, :])
    sample: dict[Any, float] = {v: float(b) for v, b in zip(D.binaries, best_x, strict=True)}
    sample.update({r: float(s[0]) for r, s in slacks.items()})
    note = (
        f"heuristic (no proof): {rounds} Lagrangian BQMs sampled by TabuSampler, each sample polished by "
        f"steepest descent on the CQM's energy"
    )
    return _finish(
        "cqm-local",
        trace,
        status="feasible",
        optimal=False,
        obj=best_e,
        bound=None,
        sample=sample,
        build_s=build_s,
        notes=(note,),
    )


def complete_slacks(cqm: Any, x: dict[Any, float]) -> dict[Any, float]:
    """``x`` plus each slack real at its optimal (smallest feasible) value."""
    D = _dense(cqm)
    X = np.array([[float(x[v]) for v in D.binaries]])
    _, _, slacks = D.score(X)
    out = dict(x)
    out.update({r: float(s[0]) for r, s in slacks.items()})
    return out


# ---------------------------------------------------------------------------- dwave-hybrid
def _hybrid(cqm: Any, *, t0: float, time_limit_s: float, threads: int, seed: int, mip_gap: float) -> GenericResult:
    del threads, seed, mip_gap
    from dwave.system import LeapHybridCQMSampler

    sampler = LeapHybridCQMSampler()
    limit = max(time_limit_s, float(sampler.min_time_limit(cqm)))
    trace = _Trace(t0)
    build_s = time.perf_counter() - t0
    ss = sampler.sample_cqm(cqm, time_limit=limit, label="arctic-route synthetic")
    feas = ss.filter(lambda d: d.is_feasible)
    if not len(feas):
        msg = f"Leap hybrid returned {len(ss)} samples, none feasible within {limit:g} s"
        raise InfeasibleModelError(msg)
    best = feas.first
    return _finish(
        "dwave-hybrid",
        trace,
        status="feasible",
        optimal=False,
        obj=float(best.energy),
        bound=None,
        sample=dict(best.sample),
        build_s=build_s,
        notes=(f"Leap run_time {ss.info.get('run_time')} us",),
    )


__all__ = [
    "GENERIC_BACKENDS",
    "GenericResult",
    "LicenceLimitError",
    "check_licence",
    "complete_slacks",
    "flatten_with_quadratic",
    "solve_cqm",
    "unavailable_reason",
]
