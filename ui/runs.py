"""Per-session runs: solve a request through the core, keep a light record, table rows and downloads.

A :class:`Run` keeps only what the pages show (route geometry, summary, profile) and
never the problem arrays, so a session can hold a dozen runs cheaply. Runs live in
``st.session_state`` (``ui.state.RUNS``), never in a cache, so sessions never see each
other's runs.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import time
from typing import Any

from arctic_core import pipeline, viz
from arctic_core.io import export
from arctic_core.solvers.exact import solve_exact


@dataclasses.dataclass(frozen=True, eq=False)
class Run:
    """One solved route as the dashboard shows it."""

    run_id: int
    label: str
    color: tuple[int, int, int]
    request: pipeline.RouteRequest
    solver: str
    time_limit_s: float
    summary: dict[str, Any]
    lat: list[float]
    lng: list[float]
    cells: list[str]
    profile: dict[str, list[float]]
    optimum: float | None  # certified exact objective of the same problem (None if only a bound)
    wall_s: float

    @property
    def gap_pct(self) -> float | None:
        """Gap of this route's objective to the certified optimum, percent."""
        if self.optimum is None:
            return None
        return 100.0 * (self.summary["objective"] - self.optimum) / max(abs(self.optimum), 1e-12)

    def row(self) -> dict[str, Any]:
        """The comparison-table row (also the CSV row)."""
        s = self.summary
        return {
            "run": self.label,
            "solver": self.solver,
            "status": s["status"],
            "objective": s["objective"],
            "gap_pct": self.gap_pct,
            "selected_nodes": s["selected_nodes"],
            "km": s["km"],
            "zigzag_pct": s["zigzag_pct"],
            "co2_t": s["co2_kg"] / 1000.0,
            "solve_s": s["solve_seconds"],
            "start": s["start"]["cell"],
            "goal": s["goal"]["cell"],
            "aoi": s["aoi"],
            "res": s["resolution"],
            "date": s["date"],
        }

    def geojson(self) -> dict[str, Any]:
        """The route as a GeoJSON FeatureCollection (split at ±180°) with its metrics."""
        s = self.summary
        props = {
            k: s[k]
            for k in (
                "solver",
                "status",
                "objective",
                "km",
                "zigzag_pct",
                "co2_kg",
                "selected_nodes",
                "solve_seconds",
                "aoi",
                "date",
                "resolution",
            )
        }
        props.update(run=self.label, gap_pct=self.gap_pct, weights=self.request.weights.to_dict())
        return export.route_feature_collection(self.lat, self.lng, self.cells, props)


def execute(
    request: pipeline.RouteRequest,
    solver: str,
    time_limit_s: float,
    *,
    run_id: int,
    color: tuple[int, int, int],
    label: str | None = None,
) -> Run:
    """Build (cached stages) and solve ``request``; score against the certified optimum.

    Raises whatever the core raises (``ArcticCoreError`` subclasses); the page shows it.
    """
    t0 = time.perf_counter()
    built = pipeline.build_problem(request)
    outcome = pipeline.solve_problem(built, solver, time_limit_s=time_limit_s)
    if solver == "exact":
        optimum = outcome.metrics.objective if outcome.result.optimal else None
    else:
        ref = solve_exact(built.problem)
        optimum = float(ref.objective_reported) if ref.optimal and ref.objective_reported is not None else None
    return _record(
        outcome,
        run_id=run_id,
        color=color,
        label=label or f"#{run_id} {solver}",
        solver=solver,
        time_limit_s=time_limit_s,
        optimum=optimum,
        wall_s=time.perf_counter() - t0,
    )


def _record(
    outcome: pipeline.RouteOutcome,
    *,
    run_id: int,
    color: tuple[int, int, int],
    label: str,
    solver: str,
    time_limit_s: float,
    optimum: float | None,
    wall_s: float,
) -> Run:
    built = outcome.built
    nodes = outcome.result.nodes
    P = built.problem
    lat, lng = P.lat[nodes], P.lng[nodes]
    day = built.features.day(built.day)
    prof = viz.route_profile(lat, lng, {k: day[k][nodes] for k in ("thickness_m", "conc_frac") if k in day})
    return Run(
        run_id=run_id,
        label=label,
        color=color,
        request=built.request,
        solver=solver,
        time_limit_s=time_limit_s,
        summary=outcome.summary(),
        lat=lat.tolist(),
        lng=lng.tolist(),
        cells=list(outcome.metrics.cells),
        profile=prof,
        optimum=optimum,
        wall_s=wall_s,
    )


def rows_csv(runs: list[Run]) -> str:
    """The comparison table as CSV text."""
    buf = io.StringIO()
    rows = [r.row() for r in runs]
    if not rows:
        return ""
    w = csv.DictWriter(buf, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue()


def geojson_text(run: Run) -> str:
    """Download body of a run's GeoJSON."""
    return json.dumps(run.geojson(), indent=1, default=float)
