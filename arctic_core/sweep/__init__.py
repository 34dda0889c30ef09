"""What-if sweeps: the product of weights, days, vessels and voyages on Dask, with Pareto, robust and conventional."""

from __future__ import annotations

from arctic_core.sweep.pareto import DEFAULT_CRITERIA, pareto_mask
from arctic_core.sweep.run import SHARE_MODES, SweepResult, comparable, run_sweep
from arctic_core.sweep.spec import Axis, Level, Run, SweepSpec, build_spec, parse_vary, request_from_mapping

__all__ = [
    "DEFAULT_CRITERIA",
    "SHARE_MODES",
    "Axis",
    "Level",
    "Run",
    "SweepResult",
    "SweepSpec",
    "build_spec",
    "comparable",
    "pareto_mask",
    "parse_vary",
    "request_from_mapping",
    "run_sweep",
]
