"""Gurobi back end: the CQM as a gurobipy MIQP (time limit, MIP gap, best bound), licence size checked first."""

from __future__ import annotations

import functools
import time
from typing import Any, ClassVar

from arctic_core.errors import InfeasibleModelError, LicenceLimitError
from arctic_core.routing.model import RoutingModel
from arctic_core.routing.problem import RoutingProblem
from arctic_core.solvers._common import (
    FlatCQM,
    Solver,
    flatten_cqm,
    module_missing,
    relative_gap,
    require_model,
    result_from_sample,
)
from arctic_core.solvers.base import SolveResult

#: Gurobi's error number for "Model too large for size-limited license".
SIZE_LIMIT_ERRNO = 10010
#: Probe models never need more than this: the size-limited licences stop at 2,000 (linear) and
#: 200 (quadratic) variables, so a licence that takes 2,001 variables and constraints is a full one.
PROBE_CAP = 2001


class GurobiSolver(Solver):
    """gurobipy MIQP of the same CQM."""

    name: ClassVar[str] = "gurobi"
    label: ClassVar[str] = "Gurobi (MIQP)"
    extra: ClassVar[str] = "pip install gurobipy (a full licence: gurobi.lic via GRB_LICENSE_FILE)"

    def unavailable_reason(self) -> str:
        """'' if gurobipy imports and a licence (even size-limited) starts an environment."""
        missing = module_missing("gurobipy")
        if missing:
            return missing + "; " + self.extra
        try:
            _env()
        except Exception as exc:
            return f"gurobipy cannot start: {exc}"
        return ""

    def solve(
        self,
        problem: RoutingProblem,
        *,
        model: RoutingModel | None,
        time_limit_s: float,
        mip_gap: float = 1e-9,
        threads: int = 0,
        **opts: Any,
    ) -> SolveResult:
        """Solve the model's CQM; raise :class:`LicenceLimitError` before solving if the licence is too small."""
        del opts
        import gurobipy as gp

        model = require_model(self.name, model)
        flat = flatten_cqm(model.cqm)
        check_licence(len(flat.labels), len(flat.constraints), quadratic=flat.has_quadratic)
        t0 = time.perf_counter()
        m, xs = _to_gurobi(flat, gp)
        m.Params.TimeLimit = float(time_limit_s)
        m.Params.MIPGap = float(mip_gap)
        m.Params.Threads = int(threads)
        try:
            m.optimize()
        except gp.GurobiError as exc:
            if exc.errno == SIZE_LIMIT_ERRNO:
                raise _limit_error(len(flat.labels), len(flat.constraints), flat.has_quadratic) from exc
            raise
        secs = time.perf_counter() - t0
        st = m.Status
        GRB = gp.GRB
        if st in (GRB.INFEASIBLE, GRB.INF_OR_UNBD):
            msg = "Gurobi: the model is infeasible (no s->g route satisfies the constraints)"
            raise InfeasibleModelError(msg)
        if m.SolCount == 0:
            msg = f"Gurobi found no feasible solution within {time_limit_s:g} s; try increasing time_limit_s"
            raise InfeasibleModelError(msg)
        sample = dict(zip(flat.labels, (v.X for v in xs), strict=True))
        obj, bound = float(m.ObjVal), float(m.ObjBound)
        optimal = st == GRB.OPTIMAL
        status = "optimal" if optimal else ("time_limit" if st == GRB.TIME_LIMIT else f"gurobi_status_{st}")
        return result_from_sample(
            self.name,
            model,
            sample,
            status=status,
            optimal=optimal,
            objective_reported=obj,
            bound=bound,
            gap=relative_gap(obj, bound),
            solve_seconds=secs,
            raw={"gurobi_status": int(st), "node_count": float(m.NodeCount), "mip_gap_attr": float(m.MIPGap)},
        )


@functools.lru_cache(maxsize=1)
def _env() -> Any:
    import gurobipy as gp

    return gp.Env(params={"OutputFlag": 0})


def _probe(n_vars: int, n_cons: int, *, quadratic: bool) -> bool:
    """True if the installed licence accepts a model of this size (tiny dummy model, solved instantly)."""
    import gurobipy as gp

    with gp.Model(env=_env()) as m:
        x = m.addVars(max(n_vars, 2), vtype=gp.GRB.BINARY)
        if quadratic:
            m.setObjective(x[0] * x[1])
        for _ in range(n_cons):
            m.addConstr(x[0] <= 1)
        m.Params.TimeLimit = 1.0
        try:
            m.optimize()
        except gp.GurobiError as exc:
            if exc.errno == SIZE_LIMIT_ERRNO:
                return False
            raise
    return True


@functools.lru_cache(maxsize=4)
def licence_variable_limit(*, quadratic: bool, upto: int) -> int | None:
    """Largest variable count the licence accepts (bisection by probing, capped at ``upto``); None if >= upto."""
    if _probe(upto, 0, quadratic=quadratic):
        return None
    lo, hi = 1, upto  # lo accepted, hi rejected
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if _probe(mid, 0, quadratic=quadratic):
            lo = mid
        else:
            hi = mid
    return lo


def check_licence(n_vars: int, n_cons: int, *, quadratic: bool) -> None:
    """Raise :class:`LicenceLimitError` if the installed Gurobi licence rejects a model of this size.

    The probe is capped at :data:`PROBE_CAP` variables and constraints (enough to tell a
    size-limited licence from a full one), so checking a large model costs milliseconds.
    """
    if not _probe(min(n_vars, PROBE_CAP), min(n_cons, PROBE_CAP), quadratic=quadratic):
        raise _limit_error(n_vars, n_cons, quadratic)


def _limit_error(n_vars: int, n_cons: int, quadratic: bool) -> LicenceLimitError:
    lim = licence_variable_limit(quadratic=quadratic, upto=max(min(n_vars, PROBE_CAP), 2))
    kind = "quadratic" if quadratic else "linear"
    lic = f"at most {lim} variables for a {kind} model" if lim is not None else "a smaller model"
    msg = (
        f"the model has {n_vars} variables and {n_cons} constraints ({kind}), but the installed Gurobi licence "
        f"is size-limited ({lic}; the pip licence allows 200 variables once quadratic, 2,000 linear). Fixes: "
        f"install a full licence (gurobi.lic, e.g. a free academic one; point GRB_LICENSE_FILE at it), or "
        f"shrink the model with corridor reduction (arctic_core.routing.corridor.corridor_reduce / --corridor-rings) "
        f"or pruning, or use the `scip` back end (open source, no size limit)"
    )
    return LicenceLimitError(msg)


def _to_gurobi(flat: FlatCQM, gp: Any) -> tuple[Any, list[Any]]:
    GRB = gp.GRB
    m = gp.Model(env=_env())
    vt = {"BINARY": GRB.BINARY, "INTEGER": GRB.INTEGER, "REAL": GRB.CONTINUOUS}
    xs = [
        m.addVar(lb=lo, ub=hi, vtype=vt[t], name=str(lab))
        for lab, t, lo, hi in zip(flat.labels, flat.vartypes, flat.lower, flat.upper, strict=True)
    ]
    obj = gp.QuadExpr()
    if flat.obj_linear:
        obj.addTerms([b for _, b in flat.obj_linear], [xs[i] for i, _ in flat.obj_linear])
    if flat.obj_quadratic:
        q = flat.obj_quadratic
        obj.addTerms([b for *_, b in q], [xs[i] for i, _, _ in q], [xs[j] for _, j, _ in q])
    obj.addConstant(flat.obj_offset)
    m.setObjective(obj, GRB.MINIMIZE)
    sense = {"<=": GRB.LESS_EQUAL, ">=": GRB.GREATER_EQUAL, "==": GRB.EQUAL}
    for label, terms, s, rhs in flat.constraints:
        e = gp.LinExpr([b for _, b in terms], [xs[i] for i, _ in terms])
        m.addLConstr(e, sense[s], rhs, name=label)
    return m, xs

