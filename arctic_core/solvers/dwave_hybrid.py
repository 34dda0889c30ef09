"""D-Wave Leap hybrid back end: LeapHybridCQMSampler on a CQM (needs a Leap API token and the internet)."""

from __future__ import annotations

from typing import Any, ClassVar

from arctic_core.errors import InfeasibleModelError, SolverUnavailableError
from arctic_core.solvers.base import SampleRun, Solver, SolveResult, module_missing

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


def unavailable_reason() -> str:
    """'' when dwave-system is installed and a Leap token is configured, else why not and what to do."""
    missing = module_missing("dwave.system", "dwave.cloud")
    if missing:
        return missing + "; pip install dwave-ocean-sdk"
    if not leap_token():
        return "no D-Wave Leap API token configured; " + TOKEN_HELP
    return ""


def sample_cqm(cqm: Any, *, time_limit_s: float, trajectory: bool = False, label: str = "arctic-route") -> SolveResult:
    """Submit a ``dimod.ConstrainedQuadraticModel`` to Leap's hybrid CQM solver; the best feasible sample.

    Parameters
    ----------
    cqm
        The model.
    time_limit_s
        Leap's ``time_limit``, raised to the solver's minimum for this model (noted).
    trajectory
        Unused: Leap returns only its final samples (the trajectory is the final row).
    label
        The problem label shown on the Leap dashboard.

    Raises
    ------
    SolverUnavailableError
        Without dwave-system or a Leap token (the message says what to set); never substitutes another solver.
    InfeasibleModelError
        If none of Leap's samples is feasible.
    """
    del trajectory
    reason = unavailable_reason()
    if reason:
        raise SolverUnavailableError(f"dwave-hybrid: {reason}")
    from dwave.system import LeapHybridCQMSampler

    run = SampleRun("dwave-hybrid", time_limit_s)
    sampler = LeapHybridCQMSampler()
    limit = max(float(time_limit_s), float(sampler.min_time_limit(cqm)))
    run.built()
    sampleset = sampler.sample_cqm(cqm, time_limit=limit, label=label)
    feasible = sampleset.filter(lambda d: d.is_feasible)
    if not len(feasible):
        msg = (
            f"Leap hybrid returned {len(sampleset)} samples, none feasible within {limit:g} s; "
            f"try increasing time_limit_s"
        )
        raise InfeasibleModelError(msg)
    best = feasible.first
    info = dict(sampleset.info)
    notes = [f"Leap run_time {info.get('run_time')} us"]
    if limit > time_limit_s:
        notes.append(f"Leap's minimum time limit for this model is {limit:g} s (asked {time_limit_s:g} s)")
    return run.finish(
        dict(best.sample),
        status="feasible",
        optimal=False,
        objective=float(best.energy),
        raw={
            "time_limit_s": limit,
            "run_time_us": info.get("run_time"),
            "qpu_access_time_us": info.get("qpu_access_time"),
            "problem_id": info.get("problem_id"),
            "feasible_samples": len(feasible),
            "samples": len(sampleset),
        },
        notes=tuple(notes),
    )


class DWaveHybridSolver(Solver):
    """LeapHybridCQMSampler with ``time_limit``; never substitutes another solver."""

    name: ClassVar[str] = "dwave-hybrid"
    label: ClassVar[str] = "D-Wave Leap hybrid CQM"
    extra: ClassVar[str] = "pip install dwave-system; " + TOKEN_HELP

    def unavailable_reason(self) -> str:
        """'' when dwave-system is installed and a Leap token is configured."""
        return unavailable_reason()

    def sample_cqm(self, cqm: Any, *, time_limit_s: float, trajectory: bool = False, **opts: Any) -> SolveResult:
        """See :func:`arctic_core.solvers.dwave_hybrid.sample_cqm`."""
        return sample_cqm(cqm, time_limit_s=time_limit_s, trajectory=trajectory, **opts)
