"""SCIP back end: a CQM as a PySCIPOpt MIQP/MIQCP (open source, no size limit), quadratic objective via an epigraph."""

from __future__ import annotations

from typing import Any, ClassVar

from arctic_core.errors import InfeasibleModelError
from arctic_core.solvers.base import SampleRun, Solver, SolveResult
from arctic_core.solvers.miqp import FlatCQM, flatten_cqm, infeasible_text, no_solution_text


def sample_cqm(
    cqm: Any,
    *,
    time_limit_s: float,
    mip_gap: float = 1e-9,
    seed: int | None = None,
    trajectory: bool = False,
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

    Raises
    ------
    InfeasibleModelError
        If the model is infeasible or no feasible solution was found within the budget.
    """
    import pyscipopt as ps

    run = SampleRun("scip", time_limit_s)
    flat = flatten_cqm(cqm)
    m, xs = _to_scip(flat)
    m.setParam("limits/gap", float(mip_gap))
    if seed is not None:
        m.setParam("randomization/randomseedshift", int(seed))
    m.setParam("limits/time", run.built())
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
        raw={"scip_status": st, "nodes": int(m.getNNodes())},
    )


class ScipSolver(Solver):
    """PySCIPOpt MIQP of the same CQM."""

    name: ClassVar[str] = "scip"
    label: ClassVar[str] = "SCIP (MIQP, open source)"
    extra: ClassVar[str] = "pip install pyscipopt"
    modules: ClassVar[tuple[str, ...]] = ("pyscipopt",)
    options: ClassVar[tuple[str, ...]] = ("mip_gap", "seed")  # SCIP runs single-threaded here

    def sample_cqm(self, cqm: Any, *, time_limit_s: float, trajectory: bool = False, **opts: Any) -> SolveResult:
        """See :func:`arctic_core.solvers.scip.sample_cqm`."""
        return sample_cqm(cqm, time_limit_s=time_limit_s, trajectory=trajectory, **opts)


def _to_scip(flat: FlatCQM) -> tuple[Any, list[Any]]:
    """The PySCIPOpt model of a flattened CQM and its variables (in ``flat.labels`` order)."""
    import pyscipopt as ps

    m = ps.Model()
    m.hideOutput()
    vt = {"BINARY": "B", "INTEGER": "I", "REAL": "C"}
    xs = [
        m.addVar(name=str(lab), vtype=vt[t], lb=lo, ub=hi)
        for lab, t, lo, hi in zip(flat.labels, flat.vartypes, flat.lower, flat.upper, strict=True)
    ]

    def expr(lin: list[tuple[int, float]], quad: list[tuple[int, int, float]]) -> Any:
        e = ps.quicksum(b * xs[i] for i, b in lin)
        return e + ps.quicksum(b * xs[i] * xs[j] for i, j, b in quad) if quad else e

    lin = expr(flat.obj_linear, [])
    if flat.obj_quadratic:
        # SCIP wants a linear objective: minimise z with z >= (quadratic part), the usual epigraph
        z = m.addVar(name="__obj_quadratic", vtype="C", lb=None, ub=None)
        m.addCons(z >= expr([], flat.obj_quadratic), name="__obj_epigraph")
        m.setObjective(lin + z + flat.obj_offset, "minimize")
    else:
        m.setObjective(lin + flat.obj_offset, "minimize")
    for label, terms, quad, s, rhs in flat.constraints:
        e = expr(terms, quad)
        m.addCons(e <= rhs if s == "<=" else (e >= rhs if s == ">=" else e == rhs), name=label)
    return m, xs
