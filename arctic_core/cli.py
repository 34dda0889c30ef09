"""The `arctic-route` command line: route, grid, export-problem, data, compare, bench."""

from __future__ import annotations

import argparse
import json
import logging
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from arctic_core import __version__
from arctic_core.config import WEIGHT_SPECS, ConcDirection, Weights
from arctic_core.errors import ArcticCoreError, InvalidInputError

log = logging.getLogger("arctic_core")

EPILOG = """examples:
  arctic-route route --from 65.9,-169.0 --to 71.27,72.07 --res 5 --solver exact --out route.geojson --json
  arctic-route route --preset small --weights W_turn=10,K_safety=20
  arctic-route grid --preset nsr --res 5 --out cells.geojson
  arctic-route export-problem --preset small --out problem.json
  arctic-route data inspect my_cmems.nc --var-map cice=siconc,hice=sithick
"""


# ---------------------------------------------------------------------------- shared options
def add_instance_options(p: argparse.ArgumentParser) -> None:
    """The options that define a routing instance (shared by route, export-problem, compare)."""
    g = p.add_argument_group("instance")
    g.add_argument("--preset", default=None, help="AOI preset: nsr (default), small, medium, large")
    g.add_argument("--aoi", default=None, metavar="FILE.geojson", help="AOI polygon as GeoJSON (overrides --preset)")
    g.add_argument("--from", dest="start", default=None, metavar="LAT,LON", help="start point (default: the AOI's)")
    g.add_argument("--to", dest="goal", default=None, metavar="LAT,LON", help="goal point (default: the AOI's)")
    g.add_argument("--res", type=int, default=5, help="H3 resolution 3..7 (default 5)")
    g.add_argument("--data", default=None, metavar="FILE.nc", help="CMEMS-style NetCDF (default: embedded scenario)")
    g.add_argument("--var-map", default=None, metavar="NAME=CMEMS_NAME,...",
                   help="variable names of other products, e.g. cice=siconc,hice=sithick")
    g.add_argument("--date", default=None, metavar="YYYY-MM-DD", help="day of the data (default: the first)")
    g.add_argument("--snap-km", type=float, default=50.0, help="max distance to snap start/goal to a sea cell (km)")
    names = ", ".join(s.name for s in WEIGHT_SPECS)
    g.add_argument("--weights", default=None, metavar="NAME=VALUE,...",
                   help=f"override cost-model weights ({names}); see `arctic-route weights`")
    g.add_argument("--conc-direction", choices=[d.value for d in ConcDirection], default=None,
                   help="penalise high concentration (default, physical) or low (as printed in the paper)")


def parse_weights(text: str | None, conc_direction: str | None = None) -> Weights:
    """Parse 'NAME=VALUE,...' into Weights (unknown names and bad numbers are errors)."""
    values: dict[str, Any] = {}
    for item in (text or "").split(","):
        if not item.strip():
            continue
        if "=" not in item:
            msg = f"--weights expects NAME=VALUE pairs separated by commas, got {item!r}"
            raise InvalidInputError(msg)
        k, v = (x.strip() for x in item.split("=", 1))
        try:
            values[k] = float(v)
        except ValueError:
            msg = f"weight {k} must be a number, got {v!r}"
            raise InvalidInputError(msg) from None
    if conc_direction:
        values["conc_direction"] = conc_direction
    return Weights.from_mapping(values)


def request_from_args(args: argparse.Namespace) -> Any:
    """RouteRequest from parsed instance options."""
    from arctic_core.pipeline import RouteRequest, parse_latlng

    return RouteRequest(
        preset=args.preset if args.aoi is None else None,
        aoi_path=args.aoi,
        res=args.res,
        start=parse_latlng(args.start, "--from") if args.start else None,
        goal=parse_latlng(args.goal, "--to") if args.goal else None,
        data_path=args.data,
        var_map=args.var_map,
        date=args.date,
        weights=parse_weights(args.weights, args.conc_direction),
        snap_km=args.snap_km,
    )


# ---------------------------------------------------------------------------- commands
def cmd_route(args: argparse.Namespace) -> int:
    """Solve one route and print/write it."""
    from arctic_core import pipeline
    from arctic_core.export import route_feature_collection, write_json

    built = pipeline.build_problem(request_from_args(args))
    for w in built.warnings:
        print(f"warning: {w}", file=sys.stderr)
    outcome = pipeline.solve_problem(built, args.solver, time_limit_s=args.time_limit)
    summary = outcome.summary()
    if args.out:
        P = built.problem
        nodes = outcome.result.nodes
        props = {k: v for k, v in summary.items() if k not in ("cells",)}
        fc = route_feature_collection(P.lat[nodes], P.lng[nodes], summary["cells"], props)
        write_json(fc, args.out)
    if args.json:
        print(json.dumps(summary, default=str))
        return 0
    m = outcome.metrics
    print(built.start.describe("start"))
    print(built.goal.describe("goal"))
    for line in built.thresholds.lines():
        print(f"threshold {line}")
    print(
        f"{summary['solver']}: {summary['status']}, objective {m.objective:.4f}, {m.selected_nodes} cells, "
        f"{m.km:.1f} km, zigzag {m.zigzag_pct:.2f}% (sum {m.zigzag_sum:.3f}), CO2 {m.co2_kg:,.0f} kg"
    )
    print(f"build {summary['build_seconds']:.3f} s, solve {summary['solve_seconds']:.4f} s"
          + (f", gap {100 * summary['gap']:.4g}%" if summary["gap"] is not None else ""))
    for note in summary["notes"]:
        print(f"note: {note}")
    if args.out:
        print(f"wrote {args.out}")
    return 0


def cmd_export_problem(args: argparse.Namespace) -> int:
    """Write the problem JSON (nodes, arcs, turns, start, goal, window)."""
    from arctic_core import pipeline

    built = pipeline.build_problem(request_from_args(args))
    path = built.problem.write_json(args.out)
    P = built.problem
    print(f"wrote {path}: {P.n_nodes} nodes, {P.n_arcs} arcs, {P.n_turns} turns, start {P.start}, goal {P.goal}")
    return 0


def cmd_grid(args: argparse.Namespace) -> int:
    """Write the sea cells of an AOI as GeoJSON or Parquet."""
    from arctic_core import grid as grid_mod
    from arctic_core import pipeline
    from arctic_core.export import cells_to_geojson, cells_to_parquet, write_json

    aoi = pipeline.load_aoi(args.preset if args.aoi is None else None, args.aoi, None)
    if not 3 <= args.res <= 7:
        msg = f"--res must be 3..7, got {args.res}"
        raise InvalidInputError(msg)
    cells = grid_mod.sea_cells(aoi, args.res)
    out = Path(args.out)
    if out.suffix.lower() == ".parquet":
        cells_to_parquet(cells, out)
    elif out.suffix.lower() in (".geojson", ".json"):
        write_json(cells_to_geojson(cells), out)
    else:
        msg = f"--out must end in .geojson, .json or .parquet, got {out.name}"
        raise InvalidInputError(msg)
    print(f"wrote {out}: {len(cells)} sea cells of '{aoi.name}' at res {args.res}")
    return 0


def cmd_weights(args: argparse.Namespace) -> int:
    """List the weights, defaults, ranges and meanings."""
    del args
    for s in WEIGHT_SPECS:
        print(f"{s.name:16} default {s.default:<8g} range {s.low:g}..{s.high:g} [{s.unit}] ({s.group}) {s.help}")
    return 0


# ---------------------------------------------------------------------------- parser
def build_parser() -> argparse.ArgumentParser:
    """The full argument parser."""
    p = argparse.ArgumentParser(
        prog="arctic-route",
        description="Arctic ship routing over H3 hexagons and CMEMS sea ice: certified-optimal routes, "
        "the paper's CQM/MIQP model on D-Wave, Gurobi, CPLEX and SCIP.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    p.add_argument("-v", "--verbose", action="store_true", help="log progress to stderr")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    r = sub.add_parser("route", help="compute a route", description="Compute one route and report its metrics.")
    add_instance_options(r)
    r.add_argument("--solver", default="exact", help="back end: exact (default), cqm-local, dwave-hybrid, gurobi, "
                   "cplex, scip")
    r.add_argument("--time-limit", type=float, default=None, metavar="S",
                   help="budget of back ends that take one (default 30)")
    r.add_argument("--out", default=None, metavar="FILE.geojson", help="write the route as GeoJSON")
    r.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    r.set_defaults(func=cmd_route)

    e = sub.add_parser("export-problem", help="write the instance as JSON for other solvers")
    add_instance_options(e)
    e.add_argument("--out", required=True, metavar="P.json")
    e.set_defaults(func=cmd_export_problem)

    gp = sub.add_parser("grid", help="sea cells of an AOI as GeoJSON or Parquet")
    gp.add_argument("--preset", default=None, help="AOI preset (default nsr)")
    gp.add_argument("--aoi", default=None, metavar="FILE.geojson")
    gp.add_argument("--res", type=int, default=5, help="H3 resolution 3..7")
    gp.add_argument("--out", required=True, metavar="FILE.geojson|FILE.parquet")
    gp.set_defaults(func=cmd_grid)

    wp = sub.add_parser("weights", help="list the cost-model weights, defaults and ranges")
    wp.set_defaults(func=cmd_weights)

    for mod_name in ("arctic_core.cli_data", "arctic_core.cli_solvers", "arctic_core.cli_bench"):
        _register(mod_name, sub)
    return p


def _register(mod_name: str, sub: Any) -> None:
    import importlib

    try:
        mod = importlib.import_module(mod_name)
    except ModuleNotFoundError as exc:
        if exc.name != mod_name:
            raise
        return
    mod.register(sub)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(message)s")
    try:
        return int(args.func(args))
    except ArcticCoreError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # pragma: no cover
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
