"""Registry adapter of the exact search (:mod:`arctic_core.solvers.exact`): optimal over simple routes, certified."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

from arctic_core.solvers.base import Solver, SolveResult
from arctic_core.solvers.exact import solve_exact

if TYPE_CHECKING:
    from arctic_core.routing.model import RoutingModel
    from arctic_core.routing.problem import RoutingProblem


class ExactSolver(Solver):
    """Arc-expanded A* with the exact hop-indexed length window; needs no CQM."""

    name: ClassVar[str] = "exact"
    label: ClassVar[str] = "Exact (arc-expanded A*, certified)"
    extra: ClassVar[str] = "built in"
    needs_model: ClassVar[bool] = False

    def solve(
        self, problem: RoutingProblem, *, model: RoutingModel | None, time_limit_s: float, **opts: Any
    ) -> SolveResult:
        """Certified optimum (``model`` unused)."""
        del model, opts
        return solve_exact(problem, time_limit_s=time_limit_s)
