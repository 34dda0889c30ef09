"""What every solver back end returns: the route it produced, its status, timings, bound and gap."""

from __future__ import annotations

import dataclasses
from typing import Any

from arctic_core._types import IntArray


@dataclasses.dataclass(frozen=True, eq=False)
class SolveResult:
    """Outcome of one solve.

    ``nodes`` is the ordered route (node indices, start first) exactly as the back end
    produced it (after path recovery, when the back end returns arc activations);
    ``objective_reported`` is the back end's own number and is never used for scoring,
    the evaluator (:mod:`arctic_core.routing.metrics`) re-scores ``nodes``.
    """

    solver: str
    nodes: IntArray
    status: str  # "optimal", "feasible", "time_limit", "lower_bound", ...
    optimal: bool
    objective_reported: float | None = None
    bound: float | None = None
    gap: float | None = None
    solve_seconds: float = 0.0
    build_seconds: float = 0.0
    repaired_cells: int = 0
    raw: dict[str, Any] = dataclasses.field(default_factory=dict)
    notes: tuple[str, ...] = ()
