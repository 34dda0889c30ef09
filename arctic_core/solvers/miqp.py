"""A CQM in index form, the one reading of a dimod CQM that the MIQP back ends (gurobi, cplex, scip) translate."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any

from arctic_core.errors import InfeasibleModelError

if TYPE_CHECKING:
    from arctic_core.solvers.base import SampleRun

#: A model build checks the run's budget every this many rows (gurobi, cplex; scip every 5,000).
BUILD_CHECK_ROWS = 2000
#: A constraint in index form: label, linear terms (i, b), quadratic terms (i, j, b), sense ("<=", ">=", "=="), rhs.
FlatConstraint = tuple[str, list[tuple[int, float]], list[tuple[int, int, float]], str, float]


@dataclasses.dataclass(frozen=True)
class FlatCQM:
    """A CQM flattened to index form (variables in ``cqm.variables`` order, zero coefficients dropped)."""

    labels: list[Any]
    vartypes: list[str]  # "BINARY", "INTEGER", "REAL"
    lower: list[float]
    upper: list[float]
    obj_linear: list[tuple[int, float]]
    obj_quadratic: list[tuple[int, int, float]]
    obj_offset: float
    constraints: list[FlatConstraint]

    @property
    def has_quadratic_constraints(self) -> bool:
        """True if a constraint has products or squares (the MIQP becomes an MIQCP)."""
        return any(q for _, _, q, _, _ in self.constraints)


def cqm_size(cqm: Any) -> tuple[int, int, bool]:
    """(variables, constraints, quadratic anywhere) of a CQM, what the licence checks need."""
    quadratic = not cqm.objective.is_linear() or any(not c.lhs.is_linear() for c in cqm.constraints.values())
    return len(cqm.variables), len(cqm.constraints), quadratic


def flatten_cqm(cqm: Any) -> FlatCQM:
    """Index form of a ``dimod.ConstrainedQuadraticModel`` (quadratic objective and constraints allowed)."""
    labels = list(cqm.variables)
    idx = {v: k for k, v in enumerate(labels)}

    def linear(qm: Any) -> list[tuple[int, float]]:
        return [(idx[v], float(b)) for v, b in qm.iter_linear() if b != 0]

    def quadratic(qm: Any) -> list[tuple[int, int, float]]:
        return [(idx[u], idx[v], float(b)) for u, v, b in qm.iter_quadratic() if b != 0]

    obj = cqm.objective
    cons: list[FlatConstraint] = [
        (str(label), linear(c.lhs), quadratic(c.lhs), c.sense.value, float(c.rhs - c.lhs.offset))
        for label, c in cqm.constraints.items()
    ]
    return FlatCQM(
        labels=labels,
        vartypes=[cqm.vartype(v).name for v in labels],
        lower=[float(cqm.lower_bound(v)) for v in labels],
        upper=[float(cqm.upper_bound(v)) for v in labels],
        obj_linear=linear(obj),
        obj_quadratic=quadratic(obj),
        obj_offset=float(obj.offset),
        constraints=cons,
    )


def no_solution_text(sdk: str, time_limit_s: float, status: Any) -> str:
    """The message of an :class:`~arctic_core.errors.InfeasibleModelError` when a MIQP back end found nothing."""
    return f"{sdk} found no feasible solution within {time_limit_s:g} s (status {status}); try increasing time_limit_s"


def infeasible_text(sdk: str, status: Any) -> str:
    """The message when a MIQP back end proved the model infeasible."""
    return (
        f"{sdk}: the model is infeasible (status {status}): no assignment satisfies its constraints "
        f"(for a routing model: no s->g route does); check the constraints added to the model"
    )


def check_budget(run: SampleRun, sdk: str, row: int, every: int = BUILD_CHECK_ROWS) -> None:
    """Raise :class:`InfeasibleModelError` (nothing was solved) at every ``every``-th row of a model build once the
    run's budget is spent."""
    if row % every == 0 and run.elapsed() > run.time_limit_s:
        raise InfeasibleModelError(no_solution_text(sdk, run.time_limit_s, "building the model"))
