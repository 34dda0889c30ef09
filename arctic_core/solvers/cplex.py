"""CPLEX back end: the CQM as a docplex MIQP (time limit, MIP gap, best bound), Community size limit checked first."""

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
    relative_gap,
    require_model,
    result_from_sample,
)
from arctic_core.solvers.base import SolveResult

#: CPLEX error code of the Community (promotional) edition's size limit.
CPXERR_RESTRICTED_VERSION = 1016
#: Probe models never need more than this: Community Edition stops at 1,000 variables and 1,000
#: constraints, so an engine that takes 1,001 of each is a full one.
PROBE_CAP = 1001


class CplexSolver(Solver):
    """docplex MIQP of the same CQM."""

    name: ClassVar[str] = "cplex"
    label: ClassVar[str] = "CPLEX (MIQP, docplex)"
    extra: ClassVar[str] = (
        "pip install docplex cplex (Community Edition: 1,000 variables/constraints; "
        "a full CPLEX Optimization Studio lifts it)"
    )

    modules: ClassVar[tuple[str, ...]] = ("docplex", "cplex")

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
        """Solve the model's CQM; raise :class:`LicenceLimitError` before solving if the edition is too small."""
        del opts
        from docplex.mp.utils import DOcplexLimitsExceeded

        model = require_model(self.name, model)
        flat = flatten_cqm(model.cqm)
        check_licence(len(flat.labels), len(flat.constraints))
        t0 = time.perf_counter()
        m, xs = _to_docplex(flat)
        m.set_time_limit(float(time_limit_s))
        m.parameters.mip.tolerances.mipgap = float(mip_gap)
        m.parameters.threads = int(threads)
        try:
            sol = m.solve()
        except DOcplexLimitsExceeded as exc:
            raise _limit_error(len(flat.labels), len(flat.constraints), str(exc)) from exc
        secs = time.perf_counter() - t0
        det = m.solve_details
        status_text = str(det.status)
        if sol is None:
            if "infeasible" in status_text.lower():
                msg = f"CPLEX: the model is infeasible ({status_text}): no s->g route satisfies the constraints"
            else:
                msg = (
                    f"CPLEX found no feasible solution within {time_limit_s:g} s ({status_text}); "
                    "try increasing time_limit_s"
                )
            raise InfeasibleModelError(msg)
        values = sol.get_values(xs)
        sample = dict(zip(flat.labels, values, strict=True))
        obj = float(sol.objective_value)
        try:
            bound = float(det.best_bound)
        except (TypeError, ValueError):
            bound = None
        optimal = "optimal" in status_text.lower() and "tolerance" not in status_text.lower()
        status = "optimal" if optimal else ("time_limit" if "time limit" in status_text.lower() else "feasible")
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
            raw={"cplex_status": status_text, "cplex_status_code": int(det.status_code)},
        )


@functools.lru_cache(maxsize=8)
def _limits_text(n_vars: int, n_cons: int) -> str:
    """ "" if the CPLEX engine accepts a dummy model of this size, else its limits as CPLEX states them."""
    from docplex.mp.model import Model
    from docplex.mp.utils import DOcplexLimitsExceeded

    with Model(log_output=False) as m:
        x = m.binary_var_list(max(n_vars, 1))
        m.minimize(m.sum(x))
        for _ in range(n_cons):
            m.add_constraint(x[0] <= 1)
        try:
            m.solve()
        except DOcplexLimitsExceeded as exc:
            txt = str(exc)
            if "(" in txt and ")" in txt:
                return txt[txt.index("(") + 1 : txt.index(")")]
            return txt or "size-limited"
    return ""


def _probe(n_vars: int, n_cons: int) -> bool:
    """True if the CPLEX engine accepts a model of this size (dummy model, solved instantly)."""
    return not _limits_text(n_vars, n_cons)


def check_licence(n_vars: int, n_cons: int) -> None:
    """Raise :class:`LicenceLimitError` if the installed CPLEX edition rejects a model of this size.

    The probe is capped at :data:`PROBE_CAP` variables and constraints, enough to tell the
    Community Edition from a full one, so checking a large model costs milliseconds.
    """
    if not _probe(min(n_vars, PROBE_CAP), min(n_cons, PROBE_CAP)):
        raise _limit_error(n_vars, n_cons, "")


def _limit_error(n_vars: int, n_cons: int, detail: str) -> LicenceLimitError:
    lim = _limits_text(min(n_vars, PROBE_CAP), min(n_cons, PROBE_CAP))
    msg = (
        f"the model has {n_vars} variables and {n_cons} constraints, but the installed CPLEX is the Community "
        f"Edition ({lim}; CPLEX error {CPXERR_RESTRICTED_VERSION}). Fixes: install a full CPLEX Optimization "
        f"Studio (academic licences are free) so `cplex` is not the promotional build, or shrink the model with "
        f"corridor reduction (arctic_core.routing.corridor.corridor_reduce / --corridor-rings) or pruning, or use the "
        f"`scip` back end (open source, no size limit)"
    )
    if detail:
        msg += f". CPLEX said: {detail}"
    return LicenceLimitError(msg)


def _to_docplex(flat: FlatCQM) -> tuple[Any, list[Any]]:
    from docplex.mp.model import Model

    m = Model(log_output=False)
    xs: list[Any] = []
    for lab, t, lo, hi in zip(flat.labels, flat.vartypes, flat.lower, flat.upper, strict=True):
        if t == "BINARY":
            xs.append(m.binary_var(name=str(lab)))
        elif t == "INTEGER":
            xs.append(m.integer_var(lb=lo, ub=hi, name=str(lab)))
        else:
            xs.append(m.continuous_var(lb=lo, ub=hi, name=str(lab)))
    lin = m.scal_prod([xs[i] for i, _ in flat.obj_linear], [b for _, b in flat.obj_linear])
    obj = lin + flat.obj_offset
    if flat.obj_quadratic:
        obj = obj + m.sum(b * xs[i] * xs[j] for i, j, b in flat.obj_quadratic)
    m.minimize(obj)
    for label, terms, s, rhs in flat.constraints:
        e = m.scal_prod([xs[i] for i, _ in terms], [b for _, b in terms])
        if s == "<=":
            m.add_constraint(e <= rhs, ctname=label)
        elif s == ">=":
            m.add_constraint(e >= rhs, ctname=label)
        else:
            m.add_constraint(e == rhs, ctname=label)
    # binary products are nonconvex: let CPLEX solve to global optimality instead of refusing
    m.parameters.optimalitytarget = 3
    return m, xs
