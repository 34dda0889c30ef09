"""Options shared by the commands that define a routing instance, and their parsing into a RouteRequest."""

from __future__ import annotations

import argparse
from typing import Any

from arctic_core.config import WEIGHT_SPECS, ConcDirection, Weights
from arctic_core.errors import InvalidInputError


def add_instance_options(p: argparse.ArgumentParser) -> None:
    """The options that define a routing instance (shared by route, export-problem, compare)."""
    g = p.add_argument_group("instance")
    g.add_argument("--preset", default=None, help="AOI preset: nsr (default), small, medium, large")
    g.add_argument("--aoi", default=None, metavar="FILE.geojson", help="AOI polygon as GeoJSON (overrides --preset)")
    g.add_argument("--from", dest="start", default=None, metavar="LAT,LON", help="start point (default: the AOI's)")
    g.add_argument("--to", dest="goal", default=None, metavar="LAT,LON", help="goal point (default: the AOI's)")
    g.add_argument("--res", type=int, default=5, help="H3 resolution 3..7 (default 5)")
    g.add_argument("--data", default=None, metavar="FILE.nc", help="CMEMS-style NetCDF (default: embedded scenario)")
    g.add_argument(
        "--var-map",
        default=None,
        metavar="NAME=CMEMS_NAME,...",
        help="variable names of other products, e.g. cice=siconc,hice=sithick",
    )
    g.add_argument("--date", default=None, metavar="YYYY-MM-DD", help="day of the data (default: the first)")
    g.add_argument("--snap-km", type=float, default=50.0, help="max distance to snap start/goal to a sea cell (km)")
    names = ", ".join(s.name for s in WEIGHT_SPECS)
    g.add_argument(
        "--weights",
        default=None,
        metavar="NAME=VALUE,...",
        help=f"override cost-model weights ({names}); see `arctic-route weights`",
    )
    g.add_argument(
        "--conc-direction",
        choices=[d.value for d in ConcDirection],
        default=None,
        help="penalise high concentration (default, physical) or low (as printed in the paper)",
    )
    v = p.add_argument_group("vessel and voyage")
    v.add_argument("--vessel", default=None, metavar="NAME|FILE.toml",
                   help="vessel profile: arc7-lng, ia-super-bulk, pc5-research, open-water, or a TOML file "
                   "(default: arc7-lng, for timing only; see `arctic-route vessels`)")
    v.add_argument("--ice-class", default=None, metavar="CLASS",
                   help="POLARIS ice class (PC1..PC7, IA Super, IA, IB, IC, none): cells needing special "
                   "consideration are closed, elevated risk costs W_polaris (default: the named vessel's class, "
                   "else none = the paper's model)")
    v.add_argument("--buffer-rings", type=int, default=0, metavar="K",
                   help="also close the K rings of cells around closed cells (default 0)")
    v.add_argument("--objective", choices=["paper", "time", "fuel"], default="paper",
                   help="minimise the paper's cost (default), sailing hours or fuel of the vessel")
    v.add_argument("--neighbours", type=int, choices=[6, 18], default=6,
                   help="arcs to the 6 H3 neighbours (default) or to every cell up to two rings away (18)")
    v.add_argument("--depart", default=None, metavar="YYYY-MM-DDTHH:MM",
                   help="departure time (UTC; default: 00:00 of the data day); with a multi-day field each "
                   "cell is costed with the ice of the time the ship reaches it")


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
        vessel=args.vessel,
        ice_class=args.ice_class,
        buffer_rings=args.buffer_rings,
        objective=args.objective,
        neighbours=args.neighbours,
        depart=args.depart,
    )
