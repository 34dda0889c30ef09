"""SCIP back end: the CQM as a PySCIPOpt MIQP (open source, no size limit), quadratic objective via an epigraph."""

from __future__ import annotations

import time
from typing import Any, ClassVar

from arctic_core.errors import InfeasibleModelError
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


class ScipSolver(Solver):
    """PySCIPOpt MIQP of the same CQM."""

    name: ClassVar[str] = "scip"
    label: ClassVar[str] = "SCIP (MIQP, open source)"
    extra: ClassVar[str] = "pip install pyscipopt"

    modules: ClassVar[tuple[str, ...]] = ("pyscipopt",)

    def solve(
        self,
        problem: RoutingProblem,
        *,
        model: RoutingModel | None,
        time_limit_s: float,
        mip_gap: float = 1e-9,
        threads: int = 1,
        **opts: Any,
    ) -> SolveResult:
        """Solve the model's CQM with SCIP."""
        del opts, threads
        model = require_model(self.name, model)
        flat = flatten_cqm(model.cqm)
        t0 = time.perf_counter()
        m, xs = _to_scip(flat)
        m.setParam("limits/time", float(time_limit_s))
        m.setParam("limits/gap", float(mip_gap))
        m.optimize()
        secs = time.perf_counter() - t0
        st = m.getStatus()
        if st == "infeasible":
            msg = "SCIP: the model is infeasible (no s->g route satisfies the constraints)"
            raise InfeasibleModelError(msg)
        if m.getNSols() == 0:
            msg = (
                f"SCIP found no feasible solution within {time_limit_s:g} s (status {st}); try increasing time_limit_s"
            )
            raise InfeasibleModelError(msg)
        best = m.getBestSol()
        sample = {lab: float(m.getSolVal(best, x)) for lab, x in zip(flat.labels, xs, strict=True)}
        obj = float(m.getSolObjVal(best))
        bound = float(m.getDualbound())
        optimal = st == "optimal"
        status = "optimal" if optimal else ("time_limit" if st == "timelimit" else str(st))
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
            raw={"scip_status": st, "nodes": int(m.getNNodes())},
        )


def _to_scip(flat: FlatCQM) -> tuple[Any, list[Any]]:
    import pyscipopt as ps

    m = ps.Model()
    m.hideOutput()
    vt = {"BINARY": "B", "INTEGER": "I", "REAL": "C"}
    xs = [
        m.addVar(name=str(lab), vtype=vt[t], lb=lo, ub=hi)
        for lab, t, lo, hi in zip(flat.labels, flat.vartypes, flat.lower, flat.upper, strict=True)
    ]
    lin = ps.quicksum(b * xs[i] for i, b in flat.obj_linear)
    if flat.obj_quadratic:
        # SCIP wants a linear objective: minimise z with z >= (quadratic part), the usual epigraph
        z = m.addVar(name="__obj_quadratic", vtype="C", lb=None, ub=None)
        m.addCons(z >= ps.quicksum(b * xs[i] * xs[j] for i, j, b in flat.obj_quadratic), name="__obj_epigraph")
        m.setObjective(lin + z + flat.obj_offset, "minimize")
    else:
        m.setObjective(lin + flat.obj_offset, "minimize")
    for label, terms, s, rhs in flat.constraints:
        e = ps.quicksum(b * xs[i] for i, b in terms)
        if s == "<=":
            m.addCons(e <= rhs, name=label)
        elif s == ">=":
            m.addCons(e >= rhs, name=label)
        else:
            m.addCons(e == rhs, name=label)
    return m, xs
