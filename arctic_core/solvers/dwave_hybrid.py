"""D-Wave Leap hybrid back end: LeapHybridCQMSampler on the model's CQM (needs a Leap API token and the internet)."""

from __future__ import annotations

import time
from typing import Any, ClassVar

from arctic_core.errors import InfeasibleModelError, SolverUnavailableError
from arctic_core.routing.model import RoutingModel
from arctic_core.routing.problem import RoutingProblem
from arctic_core.solvers._common import Solver, module_missing, require_model, result_from_sample
from arctic_core.solvers.base import SolveResult

TOKEN_HELP = (
    "set a D-Wave Leap API token: export DWAVE_API_TOKEN=<token> (from your Leap dashboard), or run "
    "`dwave config create` to write it to the dwave config file (dwave-cloud-client reads both); "
    "the offline back end `cqm-local` needs neither"
)


def leap_token() -> str | None:
    """The Leap token dwave-cloud-client would use (environment or dwave config file), without contacting Leap."""
    try:
        from dwave.cloud.config import load_config

        cfg = load_config()
    except Exception:
        return None
    tok = cfg.get("token")
    return str(tok) if tok else None


class DWaveHybridSolver(Solver):
    """LeapHybridCQMSampler with ``time_limit``; never substitutes another solver."""

    name: ClassVar[str] = "dwave-hybrid"
    label: ClassVar[str] = "D-Wave Leap hybrid CQM"
    extra: ClassVar[str] = "pip install dwave-system; " + TOKEN_HELP

    def unavailable_reason(self) -> str:
        """'' when dwave-system is installed and a Leap token is configured."""
        missing = module_missing("dwave.system", "dwave.cloud")
        if missing:
            return missing + "; pip install dwave-ocean-sdk"
        if not leap_token():
            return "no D-Wave Leap API token configured; " + TOKEN_HELP
        return ""

    def solve(
        self, problem: RoutingProblem, *, model: RoutingModel | None, time_limit_s: float, **opts: Any
    ) -> SolveResult:
        """Submit the CQM to Leap; raise :class:`SolverUnavailableError` without a token."""
        model = require_model(self.name, model)
        reason = self.unavailable_reason()
        if reason:
            raise SolverUnavailableError(f"dwave-hybrid: {reason}")
        from dwave.system import LeapHybridCQMSampler

        t0 = time.perf_counter()
        sampler = LeapHybridCQMSampler(**opts)
        limit = max(float(time_limit_s), float(sampler.min_time_limit(model.cqm)))
        sampleset = sampler.sample_cqm(model.cqm, time_limit=limit, label="arctic-route")
        feasible = sampleset.filter(lambda d: d.is_feasible)
        secs = time.perf_counter() - t0
        if not len(feasible):
            msg = (
                f"Leap hybrid returned {len(sampleset)} samples, none feasible within {limit:g} s; "
                f"try increasing time_limit_s"
            )
            raise InfeasibleModelError(msg)
        best = feasible.first
        info = dict(sampleset.info)
        notes: tuple[str, ...] = ()
        if limit > time_limit_s:
            notes = (f"Leap's minimum time limit for this model is {limit:g} s (asked {time_limit_s:g} s)",)
        return result_from_sample(
            self.name,
            model,
            dict(best.sample),
            status="feasible",
            optimal=False,
            objective_reported=float(best.energy),
            solve_seconds=secs,
            raw={
                "time_limit_s": limit,
                "run_time_us": info.get("run_time"),
                "qpu_access_time_us": info.get("qpu_access_time"),
                "problem_id": info.get("problem_id"),
                "feasible_samples": len(feasible),
                "samples": len(sampleset),
            },
            notes=notes,
        )
