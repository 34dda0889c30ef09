"""The `compare` command: several back ends on one instance, the paper's table plus model size and gap."""

from __future__ import annotations

import argparse
import sys

from arctic_core.cli.common import add_instance_options
from arctic_core.errors import InvalidInputError

DEFAULT_SOLVERS = "exact,cqm-local,gurobi,cplex,scip"


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> argparse.ArgumentParser:
    """Add ``compare`` to the main parser's sub-parsers."""
    p = subparsers.add_parser(
        "compare",
        help="run several back ends on one instance and compare them",
        description="Run back ends on one instance; every route is scored by the same evaluator and shown "
        "with its gap to the certified optimum and the model size.",
    )
    add_instance_options(p)
    p.add_argument("--solvers", default=DEFAULT_SOLVERS, help=f"comma-separated back ends (default {DEFAULT_SOLVERS})")
    p.add_argument("--time-limit", type=float, default=60.0, metavar="S", help="budget per back end (default 60)")
    p.add_argument("--corridor-rings", type=int, default=None, metavar="K",
                   help="first restrict the graph to K H3 rings around the start-goal great circle")  # fmt: skip
    p.add_argument("--out-csv", default=None, metavar="FILE.csv")
    p.add_argument("--out-json", default=None, metavar="FILE.json")
    p.set_defaults(func=cmd_compare)
    return p


def cmd_compare(args: argparse.Namespace) -> int:
    """Build the instance, run the back ends, print and write the table."""
    from arctic_core import pipeline
    from arctic_core.cli.common import request_from_args
    from arctic_core.compare import compare, format_table, rows_to_csv, rows_to_json
    from arctic_core.routing.corridor import corridor_reduce

    names = [s.strip() for s in args.solvers.split(",") if s.strip()]
    if not names:
        msg = "--solvers is empty; give e.g. exact,cqm-local,scip"
        raise InvalidInputError(msg)
    built = pipeline.build_problem(request_from_args(args))
    for w in built.warnings:
        print(f"warning: {w}", file=sys.stderr)
    P = built.problem
    meta = {"nodes": P.n_nodes, "arcs": P.n_arcs, "turns": P.n_turns, "build_s": built.build_seconds}
    if args.corridor_rings is not None:
        cor = corridor_reduce(P, rings=args.corridor_rings)
        print(cor.note)
        meta["corridor"] = cor.note
        P = cor.problem
    rows = compare(P, names, time_limit_s=args.time_limit)
    print(f"{P.n_nodes} cells, {P.n_arcs} arcs, {P.n_turns} turn pairs")
    print(format_table(rows))
    if args.out_csv:
        print(f"wrote {rows_to_csv(rows, args.out_csv)}")
    if args.out_json:
        print(f"wrote {rows_to_json(rows, args.out_json, meta=meta)}")
    return 0
