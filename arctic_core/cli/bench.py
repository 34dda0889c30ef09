"""The `bench` command: the paper's four experiments (the suite is `arctic_core.experiments`).

Before an experiment starts (they run for minutes), the options are checked here: the results
folder must be a writable folder, budgets and counts positive, back ends and presets known.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from arctic_core.cli.common import check_can_create_files
from arctic_core.errors import InvalidInputError
from arctic_core.experiments import cli as suite


def _check_results_dir(value: str | None) -> None:
    """--results: empty, a file, or a folder where files cannot be created is refused."""
    if value is None:
        return
    if not str(value).strip():
        msg = "--results is empty; give a folder, or leave the option out for benchmarks/results/"
        raise InvalidInputError(msg)
    d = Path(value)
    probe_in = d if d.exists() else next((p for p in d.parents if p.exists()), Path.cwd())
    if not probe_in.is_dir():
        msg = f"--results {value!r}: {str(probe_in)!r} is a file, not a folder; give a folder for the results"
        raise InvalidInputError(msg)
    check_can_create_files(probe_in, f"--results {value!r}", prefix=".arctic-route-")


def _check_numbers(args: argparse.Namespace) -> None:
    """Budgets (s) finite and > 0; counts, sizes and threads >= 1 (0 for seeds); no empty lists."""
    for opt in ("time_limit", "cqm_time"):
        v = getattr(args, opt, None)
        if v is not None and not (math.isfinite(v) and v > 0):
            msg = f"--{opt.replace('_', '-')} must be a finite number of seconds above 0, got {v!r}"
            raise InvalidInputError(msg)
    for opt, low in (("repeats", 1), ("threads", 1), ("seed", 0)):
        v = getattr(args, opt, None)
        if v is not None and v < low:
            msg = f"--{opt} must be a whole number >= {low}, got {v!r}"
            raise InvalidInputError(msg)
    for opt, low in (("sizes", 1), ("seeds", 0), ("budgets", 0)):
        vals = getattr(args, opt, None)
        if vals is None:
            continue
        if not vals or any(not (math.isfinite(x) and (x > low if opt == "budgets" else x >= low)) for x in vals):
            what = "seconds above 0" if opt == "budgets" else f"whole numbers >= {low}"
            msg = f"--{opt} must be a comma-separated list of {what}, got {vals!r}"
            raise InvalidInputError(msg)


def _check_names(args: argparse.Namespace) -> None:
    """--solvers and --presets / --preset must name known back ends and AOI presets."""
    from arctic_core.grid.aoi import PRESETS
    from arctic_core.solvers import SOLVERS

    for opt, valid in (("solvers", SOLVERS), ("presets", PRESETS)):
        vals = getattr(args, opt, None)
        if vals is None:
            continue
        bad = [v for v in vals if v not in valid]
        if bad or not vals:
            msg = (f"--{opt} {','.join(vals) or '(empty)'}: unknown {', '.join(map(repr, bad)) or 'empty list'}; "
                   f"choose from {', '.join(valid)}")
            raise InvalidInputError(msg)
    preset = getattr(args, "preset", None)
    if preset is not None and preset not in PRESETS:
        msg = f"--preset {preset!r} is not a preset; choose one of {', '.join(PRESETS)}"
        raise InvalidInputError(msg)


def checked_run(args: argparse.Namespace) -> int:
    """Check the options, then run the experiment(s) with the suite's own runner."""
    _check_results_dir(args.out_dir)
    _check_numbers(args)
    _check_names(args)
    return int(suite.run(args) or 0)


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
    p.set_defaults(func=checked_run)
    return p
