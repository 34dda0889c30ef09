"""The suite's commands: ``convergence``, ``scalability``, ``routing``, ``budget``, ``all`` (each with ``--quick``)."""

from __future__ import annotations

import argparse
import logging
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from arctic_core.experiments import common

log = logging.getLogger("benchmarks")
EXPERIMENTS = ("convergence", "scalability", "routing", "budget")


def _ints(text: str) -> list[int]:
    return [int(x) for x in text.split(",") if x.strip()]


def _floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",") if x.strip()]


def _names(text: str) -> list[str]:
    return [x.strip() for x in text.split(",") if x.strip()]


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The ``bench`` sub-commands and their options (shared by both entry points)."""
    sub = p.add_subparsers(dest="experiment", required=True, metavar="EXPERIMENT")
    helps = {
        "convergence": "exp. 1: synthetic MIQP at the paper's sizes, to proven optimality (Table solver_perf)",
        "scalability": "exp. 2: synthetic MIQP swept in quadratic terms under a budget (Fig. scalability_trend)",
        "routing": "exp. 3: small/medium/large corridors at res 5, every back end (Table ars_quantitative)",
        "budget": "exp. 4: cqm-local (and dwave-hybrid) at increasing budgets on large (Table cqm_budget)",
        "all": "the four experiments in turn",
        "report": "print the latest results as Markdown tables (for docs/benchmarks.md)",
    }
    for name, text in helps.items():
        q = sub.add_parser(name, help=text, description=text)
        if name != "report":
            q.add_argument("--quick", action="store_true", help="small budgets and sizes (minutes on 2 cores)")
        q.add_argument("--results", "--out-dir", dest="out_dir", default=None, metavar="DIR",
                       help="results folder (default: benchmarks/results/ in a source checkout, else the current "
                       "directory)")
        if name in ("convergence", "scalability"):
            q.add_argument("--sizes", type=_ints, default=None, metavar="Q1,Q2", help="quadratic terms per instance")
            q.add_argument("--time-limit", type=float, default=None, metavar="S", help="classical solvers' budget")
            q.add_argument("--cqm-time", type=float, default=None, metavar="S", help="cqm-local / hybrid budget")
            q.add_argument("--repeats", type=int, default=None, metavar="K", help="cqm-local repeats (seeds 0..K-1)")
            q.add_argument("--seed", type=int, default=None, help="instance seed (default 0)")
            q.add_argument("--threads", type=int, default=1, help="threads of the classical solvers (default 1)")
            q.add_argument(
                "--solvers",
                type=_names,
                default=None,
                metavar="A,B",
                help="back ends (default gurobi,cplex,scip,cqm-local,dwave-hybrid)",
            )
        if name == "routing":
            q.add_argument("--presets", type=_names, default=None, metavar="P1,P2", help="default small,medium,large")
            q.add_argument("--time-limit", type=float, default=None, metavar="S", help="one budget for every back end")
            q.add_argument("--solvers", type=_names, default=None, metavar="A,B")
        if name == "budget":
            q.add_argument("--budgets", type=_floats, default=None, metavar="S1,S2", help="default 30,...,150")
            q.add_argument("--seeds", type=_ints, default=None, metavar="0,1")
            q.add_argument("--preset", default=None, help="default large")
            q.add_argument("--solvers", type=_names, default=None, metavar="A,B", help="default cqm-local,dwave-hybrid")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the chosen experiment(s)."""
    from arctic_core.experiments import routing_runs, synthetic_runs

    common.setup_logging()
    out = Path(args.out_dir) if args.out_dir else None
    if args.experiment == "report":
        from arctic_core.experiments import report

        print(report.markdown(out))
        return 0
    todo = EXPERIMENTS if args.experiment == "all" else (args.experiment,)
    for exp in todo:
        t0 = time.perf_counter()
        log.info("=== %s (%s) ===", exp, "quick" if args.quick else "full")
        own = args.experiment == exp
        kw: dict[str, Any] = {"quick": args.quick, "out_dir": out}
        if exp in ("convergence", "scalability"):
            if own:
                kw.update(
                    sizes=args.sizes,
                    time_limit_s=args.time_limit,
                    cqm_time_s=args.cqm_time,
                    cqm_repeats=args.repeats,
                    seed=args.seed,
                    threads=args.threads,
                )
                if args.solvers:
                    kw["backends"] = args.solvers
            getattr(synthetic_runs, exp)(**kw)
        elif exp == "routing":
            if own:
                kw.update(presets=args.presets, time_limit_s=args.time_limit)
                if args.solvers:
                    kw["solvers"] = args.solvers
            routing_runs.routing(**kw)
        else:
            if own:
                kw.update(budgets_s=args.budgets, seeds=args.seeds, preset=args.preset)
                if args.solvers:
                    kw["solvers"] = args.solvers
            routing_runs.budget(**kw)
        log.info("=== %s done in %.1f s ===", exp, time.perf_counter() - t0)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m arctic_core.experiments ...`` (the same as ``arctic-route bench ...``)."""
    p = argparse.ArgumentParser(prog="python -m arctic_core.experiments", description=__doc__)
    add_arguments(p)
    args = p.parse_args(sys.argv[1:] if argv is None else argv)
    return int(args.func(args) or 0)
