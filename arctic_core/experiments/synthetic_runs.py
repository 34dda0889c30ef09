"""Experiments 1 and 2 (paper Table solver_perf, Figs cplex_gap and scalability_trend): the synthetic MIQP."""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from typing import Any

from arctic_core.errors import ArcticCoreError
from arctic_core.experiments import common, paper
from arctic_core.experiments.synthetic import PAPER_SIZES, SyntheticSpec, make_instance
from arctic_core.solvers import SolveResult, solve_cqm, unavailable_reason

log = logging.getLogger("benchmarks.synthetic")

BACKENDS = ("gurobi", "cplex", "scip", "cqm-local", "dwave-hybrid")
CLASSICAL = ("gurobi", "cplex", "scip")
#: quick / full settings (sizes, budgets s, repeats of the heuristic, seeds).
CONVERGENCE = {
    # quick: the paper's first size only; 150 s is about twice what pip Gurobi needs for its proof on 1 thread
    "quick": {"sizes": PAPER_SIZES[:1], "time_limit_s": 150.0, "cqm_time_s": 5.0, "cqm_repeats": 3, "seed": 0},
    "full": {"sizes": PAPER_SIZES, "time_limit_s": 3600.0, "cqm_time_s": 5.0, "cqm_repeats": 5, "seed": 0},
}
SCALABILITY = {
    "quick": {
        "sizes": (200, 500, 800, 1194, 1600, 2000),
        "time_limit_s": 15.0,
        "cqm_time_s": 3.0,
        "cqm_repeats": 1,
        "seed": 0,
    },
    "full": {
        "sizes": (200, 500, 800, 1194, 1316, 1600, 1867, 2200, 2600, 3000, 3500, 4000, 5000),
        "time_limit_s": 1000.0,
        "cqm_time_s": 5.0,
        "cqm_repeats": 3,
        "seed": 0,
    },
}


def run_instance(
    n_quadratic: int,
    *,
    seed: int,
    backends: Sequence[str],
    time_limit_s: float,
    cqm_time_s: float,
    cqm_repeats: int,
    threads: int,
) -> tuple[list[dict[str, Any]], list[dict[str, Any]], dict[str, Any]]:
    """Every back end on one instance: (rows, trajectory rows, instance description).

    Wall-clock includes generating the instance and building each solver's model. The
    heuristic is repeated with seeds 0..cqm_repeats-1 and reported by the median time to
    its best and its best objective over the repeats (each repeat is also a row).
    """
    t0 = time.perf_counter()
    inst = make_instance(SyntheticSpec(n_quadratic=n_quadratic, seed=seed))
    cqm = inst.to_cqm()
    gen_s = time.perf_counter() - t0
    info = inst.to_dict()
    info["generate_s"] = gen_s
    rows: list[dict[str, Any]] = []
    traj: list[dict[str, Any]] = []
    for b in backends:
        reason = unavailable_reason(b)
        base = {"quadratic_terms": inst.n_quadratic, "binaries": inst.n, "seed": seed, "backend": b}
        if reason:
            rows.append({**base, "status": "not run", "error": reason})
            log.info("q=%d %s: not run (%s)", n_quadratic, b, reason)
            continue
        heuristic = b in ("cqm-local", "dwave-hybrid")
        reps = cqm_repeats if b == "cqm-local" else 1
        for rep in range(reps):
            limit = cqm_time_s if heuristic else time_limit_s
            log.info("q=%d (n=%d) %s run %d/%d, budget %g s ...", n_quadratic, inst.n, b, rep + 1, reps, limit)
            try:
                r = solve_cqm(cqm, b, time_limit_s=limit, threads=threads, seed=rep)
            except ArcticCoreError as exc:
                rows.append({**base, "repeat": rep, "status": "error", "error": str(exc)})
                log.info("  %s: %s", b, exc)
                continue
            row = {**base, "repeat": rep, "time_limit_s": limit, **result_row(r), "generate_s": round(gen_s, 4)}
            row["wall_s"] = r.solve_seconds + gen_s
            rows.append(row)
            log.info(
                "  %s: %s objective %.4f, best at %.2f s, total %.2f s, gap %s",
                b,
                r.status,
                r.objective_reported,
                r.time_to_best_s,
                r.solve_seconds,
                common.fmt(row["gap_pct"]),
            )
            traj += [
                {
                    "quadratic_terms": inst.n_quadratic,
                    "backend": b,
                    "repeat": rep,
                    "t_s": t,
                    "incumbent": i,
                    "bound": bd,
                }
                for t, i, bd in r.trajectory
            ]
    _mark_reference(rows)
    return rows, traj, info


def result_row(r: SolveResult) -> dict[str, Any]:
    """Flat dict of a :func:`~arctic_core.solvers.solve_cqm` result for the tables (no sample, no trajectory)."""
    return {
        "backend": r.solver,
        "status": r.status,
        "optimal": r.optimal,
        "objective": r.objective_reported,
        "bound": r.bound,
        "gap_pct": None if r.gap is None else 100.0 * r.gap,
        "time_to_best_s": r.time_to_best_s,
        "time_to_optimal_s": r.solve_seconds if r.optimal else None,
        "total_s": r.solve_seconds,
        "build_s": r.raw.get("sdk_build_s"),
        "licence": r.licence,
        "notes": " | ".join(r.notes),
    }


def _mark_reference(rows: list[dict[str, Any]]) -> None:
    """Gap of every row to the best proven optimum (or best objective found) of the instance."""
    proven = [r["objective"] for r in rows if r.get("optimal")]
    found = [r["objective"] for r in rows if r.get("objective") is not None]
    ref = min(proven) if proven else (min(found) if found else None)
    for r in rows:
        r["reference"] = ref
        r["reference_kind"] = "proven optimum" if proven else "best found (no proof)"
        obj = r.get("objective")
        r["gap_to_reference_pct"] = None if obj is None or ref is None else 100.0 * (obj - ref) / max(abs(ref), 1e-12)


def summarise(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """One line per (size, back end): medians over repeats, as Table solver_perf."""
    out = []
    keys = list(dict.fromkeys((r["quadratic_terms"], r["backend"]) for r in rows))
    for q, b in keys:
        rs = [r for r in rows if r["quadratic_terms"] == q and r["backend"] == b]
        ok = [r for r in rs if r.get("objective") is not None]
        if not ok:
            out.append(
                {
                    "quadratic_terms": q,
                    "backend": b,
                    "status": rs[0].get("status"),
                    "note": (rs[0].get("error") or "")[:90],
                }
            )
            continue
        best = min(r["objective"] for r in ok)
        out.append(
            {
                "quadratic_terms": q,
                "binaries": ok[0]["binaries"],
                "backend": b,
                "status": "/".join(sorted({r["status"] for r in ok})),
                "best_objective": best,
                "gap_to_reference_pct": min(r["gap_to_reference_pct"] for r in ok),
                "reference_kind": ok[0]["reference_kind"],
                "time_to_best_s": common.median([r["time_to_best_s"] for r in ok]),
                "time_to_optimal_s": common.median([r["time_to_optimal_s"] for r in ok]),
                "total_s": common.median([r["total_s"] for r in ok]),
                "solver_gap_pct": common.median([r["gap_pct"] for r in ok]),
                "runs": len(ok),
                "hit_reference_runs": sum(1 for r in ok if (r["gap_to_reference_pct"] or 0) <= 1e-4),
            }
        )
    return out


SUMMARY_COLS = (
    "quadratic_terms",
    "binaries",
    "backend",
    "status",
    "best_objective",
    "gap_to_reference_pct",
    "time_to_best_s",
    "time_to_optimal_s",
    "total_s",
    "solver_gap_pct",
    "runs",
    "hit_reference_runs",
)


def run_sizes(
    experiment: str,
    *,
    quick: bool,
    backends: Sequence[str] = BACKENDS,
    sizes: Sequence[int] | None = None,
    time_limit_s: float | None = None,
    cqm_time_s: float | None = None,
    cqm_repeats: int | None = None,
    threads: int = 1,
    seed: int | None = None,
) -> tuple[dict[str, Any], list[dict[str, Any]], list[dict[str, Any]], list[dict[str, Any]], dict[str, Any]]:
    """:func:`run_instance` over the sizes of ``experiment``'s preset: (settings, rows, trajectory, summary, meta).

    ``experiment`` is ``"convergence"`` or ``"scalability"``; its quick / full preset
    (:data:`CONVERGENCE`, :data:`SCALABILITY`) gives every setting not passed (None).
    """
    machine0 = common.machine()  # load when the run starts (the machine is shared)
    cfg = common.settings(
        {"convergence": CONVERGENCE, "scalability": SCALABILITY}[experiment],
        quick=quick,
        sizes=sizes,
        time_limit_s=time_limit_s,
        cqm_time_s=cqm_time_s,
        cqm_repeats=cqm_repeats,
        seed=seed,
        threads=threads,
        backends=list(backends),
    )
    rows, traj, infos = [], [], []
    for q in cfg["sizes"]:
        r, t, info = run_instance(
            int(q),
            seed=cfg["seed"],
            backends=backends,
            time_limit_s=cfg["time_limit_s"],
            cqm_time_s=cfg["cqm_time_s"],
            cqm_repeats=cfg["cqm_repeats"],
            threads=threads,
        )
        rows += r
        traj += t
        infos.append(info)
    meta = common.metadata(experiment, quick=quick, seeds=[cfg["seed"]], settings=cfg)
    meta["machine"] = machine0
    meta["solvers"] = common.solver_status(backends)
    meta["instances"] = infos
    return cfg, rows, traj, summarise(rows), meta


def convergence(*, quick: bool, out_dir: Any = None, **options: Any) -> dict[str, Any]:
    """Experiment 1: the paper's three sizes to proven optimality (within the budget); Table solver_perf.

    ``options``: back ends, sizes, budgets, repeats, threads and seed, as :func:`run_sizes` takes them.
    """
    cfg, rows, traj, summary, meta = run_sizes("convergence", quick=quick, **options)
    common.write_results("convergence", rows, meta, out_dir=out_dir, extra={"summary": summary})
    common.write_results("convergence_trajectory", traj, meta, out_dir=out_dir)
    try:
        from arctic_core.experiments import figures

        figures.save_html(figures.cplex_gap_figure(traj), "convergence_gap", out_dir)
        for q in cfg["sizes"]:
            figures.save_html(figures.incumbent_figure(traj, int(q)), f"convergence_incumbent_{q}", out_dir)
    except ImportError as exc:  # plotly missing
        log.info("no figure: %s", exc)
    print(
        common.text_table(
            paper.solver_perf_rows(),
            ("quadratic_terms", "solver", "best_objective", "time_to_optimal_s"),
            title="Paper, Table solver_perf (M2 Max, 12 threads, no time limit)",
        )
    )
    print()
    print(
        common.text_table(
            summary,
            SUMMARY_COLS,
            title=f"Ours ({meta['machine']['cpu']}, {cfg['threads']} thread(s), "
            f"limit {cfg['time_limit_s']:g} s; cqm-local {cfg['cqm_time_s']:g} s x {cfg['cqm_repeats']})",
        )
    )
    _print_unavailable(meta["solvers"])
    return {"rows": rows, "summary": summary, "trajectory": traj, "meta": meta}


def scalability(*, quick: bool, out_dir: Any = None, **options: Any) -> dict[str, Any]:
    """Experiment 2: a sweep of quadratic terms under a fixed budget; Fig. scalability_trend.

    ``options``: back ends, sizes, budgets, repeats, threads and seed, as :func:`run_sizes` takes them.
    """
    cfg, rows, _, summary, meta = run_sizes("scalability", quick=quick, **options)
    proved = {
        b: max(
            [s["quadratic_terms"] for s in summary if s["backend"] == b and s.get("time_to_optimal_s")], default=None
        )
        for b in CLASSICAL
    }
    meta["largest_proven"] = proved
    common.write_results("scalability", rows, meta, out_dir=out_dir, extra={"summary": summary})
    try:
        from arctic_core.experiments import figures

        figures.save_html(figures.scalability_figure(summary), "scalability", out_dir)
    except ImportError as exc:  # plotly missing
        log.info("no figure: %s", exc)
    print(
        common.text_table(
            summary,
            SUMMARY_COLS,
            title=f"Scalability (budget {cfg['time_limit_s']:g} s per "
            f"classical solver, cqm-local {cfg['cqm_time_s']:g} s)",
        )
    )
    print(
        "largest size proven optimal within the budget: " + ", ".join(f"{b} {common.fmt(q)}" for b, q in proved.items())
    )
    print(
        "Paper, Fig. scalability_trend: Gurobi capped at 1,000 s, CPLEX at 2,000 s; CPLEX infeasible beyond "
        "1,867 terms; CQM ~5 s at every size."
    )
    _print_unavailable(meta["solvers"])
    return {"rows": rows, "summary": summary, "meta": meta}


def _print_unavailable(status: Sequence[dict[str, Any]]) -> None:
    for s in status:
        if not s["available"]:
            print(f"not run: {s['backend']}: {s['reason']}")
