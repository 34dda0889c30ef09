"""The `bench` command: the paper's four experiments (the suite is `arctic_core.experiments`)."""

from __future__ import annotations

import argparse

from arctic_core.experiments import cli as suite


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> argparse.ArgumentParser:
    """Add ``bench`` to the main parser's sub-parsers (its sub-commands come from ``arctic_core.experiments.cli``)."""
    p = subparsers.add_parser(
        "bench",
        help="reproduce the paper's experiments (convergence, scalability, routing, budget, all)",
        description="Reproduce the paper's four experiments; each prints the paper's table beside ours and writes "
        "CSV/JSON (machine, versions, seeds, date) to --results DIR (default: benchmarks/results/ in a source "
        "checkout, else the current directory). Same as `python -m arctic_core.experiments`.",
    )
    suite.add_arguments(p)
    return p
