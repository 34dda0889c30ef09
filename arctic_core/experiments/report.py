"""Markdown tables of the latest result files (pasted into docs/benchmarks.md by ``python -m benchmarks report``)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from arctic_core.experiments import common, paper
from arctic_core.experiments.routing_runs import BUDGET_COLS, ROUTE_COLS
from arctic_core.experiments.synthetic_runs import SUMMARY_COLS

SYN_COLS = SUMMARY_COLS


def _meta_line(res: dict[str, Any]) -> str:
    m = res["meta"]
    load = m["machine"]["loadavg_1_5_15"]
    end = m.get("machine_end", {}).get("loadavg_1_5_15")
    return (
        f"_{m['mode']} run {m['date_utc']}, {m['machine']['cpu']}, {m['machine']['cpus']} CPUs, load average "
        f"{load} at start, {end} at end; seeds {m['seeds']}; git {m.get('git', {}).get('commit', '?')}_"
    )


def _paper_and_ours(paper_table: str, ours_label: str, ours_table: str) -> list[str]:
    return ["Paper:", "", paper_table, "", f"{ours_label}:", "", ours_table, ""]


def _convergence(res: dict[str, Any]) -> list[str]:
    paper_cols = ("quadratic_terms", "solver", "best_objective", "time_to_optimal_s")
    return _paper_and_ours(
        common.md_table(paper.solver_perf_rows(), paper_cols), "Ours", common.md_table(res["summary"], SYN_COLS)
    )


def _scalability(res: dict[str, Any]) -> list[str]:
    return [
        common.md_table(res["summary"], SYN_COLS),
        "",
        f"Largest size proven optimal within the budget: {res['meta'].get('largest_proven')}",
        "",
    ]


def _routing(res: dict[str, Any]) -> list[str]:
    parts: list[str] = []
    for g in dict.fromkeys(r["preset"] for r in res["rows"]):
        if g in paper.ARS:
            parts += [f"Paper, {g}:", "", common.md_table(paper.ars_rows(g), paper.ARS_COLS), ""]
        parts += [f"Ours, {g}:", "", common.md_table([r for r in res["rows"] if r["preset"] == g], ROUTE_COLS), ""]
    errs = [f"- {r['preset']} {r['solver']}: {r['status']}: {r['error'][:220]}" for r in res["rows"] if r.get("error")]
    return [*parts, *errs, ""]


def _budget(res: dict[str, Any]) -> list[str]:
    ours = common.md_table([r for r in res["rows"] if r.get("objective") is not None], BUDGET_COLS)
    parts = _paper_and_ours(
        common.md_table(paper.budget_rows(), paper.BUDGET_COLS),
        f"Ours (certified optimum {res['meta']['optimum']:.4f})",
        ours,
    )
    return parts + [f"- {r['solver']}: {r['status']}: {r['error'][:220]}" for r in res["rows"] if r.get("error")]


#: (result file, heading, body) of each experiment, in report order.
SECTIONS: tuple[tuple[str, str, Callable[[dict[str, Any]], list[str]]], ...] = (
    ("convergence", "Experiment 1: convergence (Table solver_perf)", _convergence),
    ("scalability", "Experiment 2: scalability (Fig. scalability_trend)", _scalability),
    ("routing", "Experiment 3: routing (Table ars_quantitative)", _routing),
    ("budget", "Experiment 4: budget (Table cqm_budget)", _budget),
)


def markdown(out_dir: Path | None = None) -> str:
    """All four experiments as Markdown (what exists)."""
    parts: list[str] = []
    for name, heading, body in SECTIONS:
        res = common.load_results(name, out_dir)
        if res:
            parts += [f"### {heading}", _meta_line(res), "", *body(res)]
    return "\n".join(parts)
