"""The `bench` command: the paper's four experiments (the suite itself lives in the source tree's ``benchmarks/``)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from arctic_core.errors import SolverUnavailableError

#: The source checkout's root (``benchmarks/`` sits beside ``arctic_core/``; it is not part of the wheel).
SOURCE_ROOT = Path(__file__).resolve().parents[1]


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> argparse.ArgumentParser:
    """Add ``bench`` to the main parser's sub-parsers (its sub-commands come from ``benchmarks.cli``)."""
    p = subparsers.add_parser(
        "bench",
        help="reproduce the paper's experiments (convergence, scalability, routing, budget, all)",
        description="Reproduce the paper's four experiments; each prints the paper's table beside ours and writes "
        "CSV/JSON (machine, versions, seeds, date) to benchmarks/results/. Same as `python -m benchmarks`.",
    )
    try:
        cli = _suite()
    except SolverUnavailableError as exc:
        p.set_defaults(func=lambda args, _exc=exc: _missing(_exc))
        return p
    cli.add_arguments(p)
    return p


def _suite():  # type: ignore[no-untyped-def]
    if (SOURCE_ROOT / "benchmarks" / "cli.py").is_file() and str(SOURCE_ROOT) not in sys.path:
        sys.path.insert(0, str(SOURCE_ROOT))
    try:
        from benchmarks import cli
    except ModuleNotFoundError as exc:
        msg = f"the benchmark suite is not installed here ({exc}); run it from a source checkout of the project"
        raise SolverUnavailableError(msg) from exc
    return cli


def _missing(exc: Exception) -> int:
    raise exc
