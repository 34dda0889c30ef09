"""Shared pieces of the solver adapters: the adapter base class, CQM flattening for MIQP back ends, sample -> result."""

from __future__ import annotations

import dataclasses
import importlib.util
from collections.abc import Mapping
from typing import Any, ClassVar

import dimod
import numpy as np

from arctic_core.errors import InvalidInputError
from arctic_core.routing.model import RoutingModel
from arctic_core.routing.problem import RoutingProblem
from arctic_core.routing.recovery import recover_route
from arctic_core.solvers.base import SolveResult


class Solver:
    """A back end. Subclasses set the ClassVars and implement :meth:`unavailable_reason` and :meth:`solve`."""

    name: ClassVar[str] = ""
    label: ClassVar[str] = ""
    extra: ClassVar[str] = ""  # what to install / configure to enable it
    needs_model: ClassVar[bool] = True  # the shared wrapper builds the CQM first
    modules: ClassVar[tuple[str, ...]] = ()  # Python modules the back end imports

    def unavailable_reason(self) -> str:
        """Empty when the back end can run here, else why not (and what to do).

        The default checks that :attr:`modules` import; back ends with more conditions
        (a licence, a token) extend it.
        """
        missing = module_missing(*self.modules) if self.modules else ""
        return missing + "; " + self.extra if missing else ""

    def is_available(self) -> bool:
        """True when the back end can run here; never raises."""
        try:
            return not self.unavailable_reason()
        except Exception:
            return False

    def solve(
        self, problem: RoutingProblem, *, model: RoutingModel | None, time_limit_s: float, **opts: Any
    ) -> SolveResult:
        """Solve; see :func:`arctic_core.solvers.solve`."""
        raise NotImplementedError


def require_model(name: str, model: RoutingModel | None) -> RoutingModel:
    """The model a CQM back end needs (the shared wrapper always passes one)."""
    if model is None:
        msg = f"back end {name!r} needs the CQM: call arctic_core.solvers.solve(...), which builds it"
        raise InvalidInputError(msg)
    return model


def module_missing(*modules: str) -> str:
    """Reason text if any of ``modules`` cannot be imported, else ''."""
    missing = [m for m in modules if importlib.util.find_spec(m) is None]
    return f"Python package(s) {', '.join(missing)} not installed" if missing else ""


@dataclasses.dataclass(frozen=True)
class FlatCQM:
    """A CQM flattened to index form for MIQP back ends (variables in ``cqm.variables`` order)."""

    labels: list[Any]
    vartypes: list[str]  # "BINARY", "INTEGER", "REAL"
    lower: list[float]
    upper: list[float]
    obj_linear: list[tuple[int, float]]
    obj_quadratic: list[tuple[int, int, float]]
    obj_offset: float
    constraints: list[tuple[str, list[tuple[int, float]], str, float]]  # label, terms, sense, rhs

    @property
    def has_quadratic(self) -> bool:
        """True if the objective has products or squares."""
        return bool(self.obj_quadratic)


def flatten_cqm(cqm: dimod.ConstrainedQuadraticModel) -> FlatCQM:
    """Index form of a CQM with a quadratic objective and linear constraints (ours)."""
    labels = list(cqm.variables)
    idx = {v: k for k, v in enumerate(labels)}
    vt = [cqm.vartype(v).name for v in labels]
    lo = [float(cqm.lower_bound(v)) for v in labels]
    hi = [float(cqm.upper_bound(v)) for v in labels]
    obj = cqm.objective
    lin = [(idx[v], float(b)) for v, b in obj.iter_linear() if b != 0]
    quad = [(idx[u], idx[v], float(b)) for u, v, b in obj.iter_quadratic() if b != 0]
    cons: list[tuple[str, list[tuple[int, float]], str, float]] = []
    for label, c in cqm.constraints.items():
        if not c.lhs.is_linear():
            msg = f"constraint {label!r} is quadratic; the MIQP adapters expect linear constraints"
            raise ValueError(msg)
        terms = [(idx[v], float(b)) for v, b in c.lhs.iter_linear()]
        cons.append((str(label), terms, c.sense.value, float(c.rhs - c.lhs.offset)))
    return FlatCQM(labels, vt, lo, hi, lin, quad, float(obj.offset), cons)


def result_from_sample(
    name: str,
    model: RoutingModel,
    sample: Mapping[Any, float],
    *,
    status: str,
    optimal: bool,
    objective_reported: float | None,
    bound: float | None = None,
    gap: float | None = None,
    solve_seconds: float = 0.0,
    raw: dict[str, Any] | None = None,
    notes: tuple[str, ...] = (),
) -> SolveResult:
    """Recover the route of a model sample and mark the result honestly.

    If recovery had to insert arcs the solver did not select, the status becomes
    ``"repaired"`` and ``optimal`` False: the route shown is not the back end's own.
    """
    rec = recover_route(model, sample)
    raw = dict(raw or {})
    raw.update(
        recovery=rec.method,
        inserted_arcs=rec.inserted_arcs,
        unused_active_arcs=rec.unused_active_arcs,
        model_size=model.size.to_dict(),
        x_active=int(np.sum(model.x_values(dict(sample)) > 0.5)),
    )
    if not rec.is_solver_route:
        status, optimal = "repaired", False
    return SolveResult(
        solver=name,
        nodes=rec.nodes,
        status=status,
        optimal=optimal,
        objective_reported=objective_reported,
        bound=bound,
        gap=gap,
        solve_seconds=solve_seconds,
        repaired_cells=rec.repaired_cells,
        raw=raw,
        notes=tuple(notes) + rec.notes,
    )


def relative_gap(objective: float | None, bound: float | None) -> float | None:
    """(objective - bound) / |objective|, or None."""
    if objective is None or bound is None or not np.isfinite(bound):
        return None
    return max(0.0, (objective - bound) / max(abs(objective), 1e-12))
