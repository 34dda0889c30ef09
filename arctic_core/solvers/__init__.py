"""Solver registry and the one solve() entry point: every back end gets the same model, timing and checks."""

from __future__ import annotations

import dataclasses
import time
from typing import Any

from arctic_core.errors import InvalidInputError, SolverUnavailableError
from arctic_core.routing.metrics import evaluate_route
from arctic_core.routing.model import NO_PRUNING, Pruning, RoutingModel, build_cqm
from arctic_core.routing.problem import RoutingProblem
from arctic_core.solvers._common import Solver
from arctic_core.solvers.base import SolveResult
from arctic_core.solvers.cplex import CplexSolver
from arctic_core.solvers.cqm_local import CQMLocalSolver
from arctic_core.solvers.dwave_hybrid import DWaveHybridSolver
from arctic_core.solvers.exact_adapter import ExactSolver
from arctic_core.solvers.gurobi import GurobiSolver
from arctic_core.solvers.scip import ScipSolver

__all__ = ["SOLVERS", "SolveResult", "Solver", "available_solvers", "get_solver", "solve"]

#: Every back end by name (the CLI's ``--solver`` / ``--solvers`` values).
SOLVERS: dict[str, type[Solver]] = {
    cls.name: cls for cls in (ExactSolver, CQMLocalSolver, DWaveHybridSolver, GurobiSolver, CplexSolver, ScipSolver)
}

#: Relative tolerance when comparing a back end's own objective with the evaluator's.
OBJECTIVE_RTOL = 1e-6


def available_solvers() -> list[tuple[str, str, bool, str]]:
    """(name, label, available, reason) of every registered back end; never raises."""
    out = []
    for name, cls in SOLVERS.items():
        s = cls()
        try:
            reason = s.unavailable_reason()
        except Exception as exc:
            reason = f"check failed: {exc}"
        out.append((name, cls.label, not reason, reason))
    return out


def get_solver(name: str) -> Solver:
    """The back end called ``name``, ready to run.

    Raises
    ------
    SolverUnavailableError
        If ``name`` is unknown (the message lists the registered and usable ones) or the
        back end cannot run here (the message says what to install or configure).
    """
    usable = [n for n, _, ok, _ in available_solvers() if ok]
    if name not in SOLVERS:
        msg = (
            f"unknown solver {name!r}; registered: {', '.join(SOLVERS)}; usable here: {', '.join(usable) or 'none'}"
        )
        raise SolverUnavailableError(msg)
    s = SOLVERS[name]()
    reason = s.unavailable_reason()
    if reason:
        msg = f"solver {name!r} is not available: {reason}. Usable here: {', '.join(usable) or 'none'}"
        raise SolverUnavailableError(msg)
    return s


def solve(
    problem: RoutingProblem,
    backend: str,
    *,
    time_limit_s: float = 60.0,
    model: RoutingModel | None = None,
    pruning: Pruning = NO_PRUNING,
    **opts: Any,
) -> SolveResult:
    """Solve ``problem`` with one back end; the shared wrapper around every adapter.

    Builds the CQM once (unless given, or the back end does not need it), times the
    build and the solve, re-scores the route with the evaluator (kept in
    ``raw["objective_evaluated"]``; a back end's own number that differs is kept too and
    noted), and rejects a route that is not a contiguous s->g path of the problem.

    Parameters
    ----------
    problem
        The instance.
    backend
        A name from :data:`SOLVERS`.
    time_limit_s
        Wall-clock budget of the solve (> 0).
    model
        A prebuilt :func:`arctic_core.routing.model.build_cqm` of ``problem``; built here when None.
    pruning
        Model pruning used when the model is built here.
    **opts
        Back-end options (e.g. ``mip_gap``, ``threads``, ``seed``).
    """
    if not time_limit_s > 0:
        msg = f"`time_limit_s` must be > 0 seconds, got {time_limit_s!r}"
        raise InvalidInputError(msg)
    solver = get_solver(backend)
    build_s = 0.0
    if solver.needs_model and model is None:
        t0 = time.perf_counter()
        model = build_cqm(problem, pruning=pruning)
        build_s = time.perf_counter() - t0
    elif model is not None and model.problem is not problem:
        msg = "`model` was built for a different problem; pass the problem it was built from"
        raise InvalidInputError(msg)
    t0 = time.perf_counter()
    res = solver.solve(problem, model=model if solver.needs_model else None, time_limit_s=time_limit_s, **opts)
    wall = time.perf_counter() - t0
    metrics = evaluate_route(problem, res.nodes)  # raises InvalidInputError if not a contiguous s->g route
    notes = list(res.notes)
    raw = dict(res.raw)
    raw["objective_evaluated"] = metrics.objective
    raw["wall_seconds"] = wall
    if model is not None:
        raw.setdefault("model_size", model.size.to_dict())
    if not metrics.simple:
        notes.append("the route visits a cell twice (not a simple path)")
    rep = res.objective_reported
    if rep is not None and abs(rep - metrics.objective) > OBJECTIVE_RTOL * max(1.0, abs(metrics.objective)):
        notes.append(
            f"the back end's own objective {rep:.6g} differs from the evaluator's {metrics.objective:.6g} "
            f"(the evaluator scores the recovered route; both are kept)"
        )
    return dataclasses.replace(
        res,
        build_seconds=build_s,
        solve_seconds=res.solve_seconds or wall,
        raw=raw,
        notes=tuple(notes),
    )
