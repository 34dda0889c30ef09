"""Planned routes for the ship's bridge: the Waypoint/PlannedRoute types and RTZ, GPX, CSV, GeoJSON files.

The types live in :mod:`arctic_core.io.waypoints` and each format in its own module
(:mod:`~arctic_core.io.rtz`, :mod:`~arctic_core.io.gpx`, :mod:`~arctic_core.io.route_csv`,
:mod:`~arctic_core.io.route_geojson`); this module re-exports the types and dispatches by format.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping, Sequence
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from arctic_core import geo
from arctic_core.errors import InvalidInputError
from arctic_core.io import gpx, route_csv, route_geojson, rtz
from arctic_core.io.atomic import atomic_write_bytes
from arctic_core.io.route_csv import CSV_COLUMNS
from arctic_core.io.rtz import validate_rtz
from arctic_core.io.waypoints import KM_PER_NM, PlannedRoute, Waypoint, read_bytes

__all__ = [
    "CSV_COLUMNS",
    "FORMATS",
    "MEDIA_TYPES",
    "PlannedRoute",
    "Waypoint",
    "build_planned_route",
    "parse_route",
    "read_route",
    "route_to_bytes",
    "validate_rtz",
    "write_route",
]

FORMATS: tuple[str, ...] = ("rtz", "gpx", "csv", "geojson")
"""Route file formats, named by their file extension (without the dot)."""

MEDIA_TYPES: dict[str, str] = {
    "rtz": "application/xml",
    "gpx": "application/gpx+xml",
    "csv": "text/csv",
    "geojson": "application/geo+json",
}
"""MIME type of each format, for download buttons."""

_SUPPORTED = ", ".join(f".{f}" for f in FORMATS)


# ----------------------------------------------------------------------------------------------------------------
# Building a route
# ----------------------------------------------------------------------------------------------------------------


def build_planned_route(
    lat_deg: npt.ArrayLike,
    lng_deg: npt.ArrayLike,
    *,
    name: str,
    vessel_name: str | None = None,
    names: Sequence[str] | None = None,
    departure: datetime | None = None,
    speed_kn: float | Sequence[float] | None = None,
    rio: Sequence[float] | None = None,
    meta: Mapping[str, Any] | None = None,
) -> PlannedRoute:
    """A PlannedRoute from a polyline, with great-circle leg lengths and (optionally) ETAs.

    Parameters
    ----------
    lat_deg, lng_deg : array_like
        Waypoint latitudes and longitudes in decimal degrees, in sailing order.
    name : str
        Route name.
    vessel_name : str, optional
        Vessel name.
    names : sequence of str, optional
        Waypoint names; ``WP1``, ``WP2``... by default.
    departure : datetime, optional
        Timezone-aware departure time from the first waypoint; with ``speed_kn`` it gives every ETA
        (rounded to whole seconds; a leg at speed 0 leaves the later ETAs unknown).
    speed_kn : float or sequence of float, optional
        One speed for all legs, or one per leg (``n - 1`` values), knots.
    rio : sequence of float, optional
        POLARIS RIO per leg (``n - 1`` values).
    meta : Mapping, optional
        Route properties.

    Returns
    -------
    PlannedRoute
        Waypoint ``i > 0`` carries the leg from ``i - 1`` (length, speed, RIO); waypoint 0 carries none.

    Raises
    ------
    InvalidInputError
        When the array lengths disagree or a value is out of range.
    """
    lat = np.atleast_1d(np.asarray(lat_deg, dtype=np.float64))
    lng = np.atleast_1d(np.asarray(lng_deg, dtype=np.float64))
    n = len(lat)
    if lng.shape != lat.shape:
        msg = f"route {name!r}: {n} latitudes but {len(lng)} longitudes; give one of each per waypoint"
        raise InvalidInputError(msg)
    labels = [f"WP{i + 1}" for i in range(n)] if names is None else list(names)
    legs = max(n - 1, 0)
    speeds: list[float | None]
    if speed_kn is None:
        speeds = [None] * legs
    elif np.ndim(speed_kn) == 0:
        speeds = [float(speed_kn)] * legs  # type: ignore[arg-type]
    else:
        speeds = [float(s) for s in speed_kn]  # type: ignore[union-attr]
    rios: list[float | None] = [None] * legs if rio is None else [float(r) for r in rio]
    for what, seq, want in (("names", labels, n), ("speed_kn", speeds, legs), ("rio", rios, legs)):
        if len(seq) != want:
            msg = f"route {name!r}: {what} has {len(seq)} values for {n} waypoints; give {want}"
            raise InvalidInputError(msg)
    leg_km = geo.haversine_km(lat[:-1], lng[:-1], lat[1:], lng[1:]) if n > 1 else np.zeros(0)
    etas: list[datetime | None] = [departure] + [None] * legs
    elapsed_s = 0.0
    for i in range(legs if departure is not None else 0):
        v = speeds[i]
        if v is None or not v > 0 or not math.isfinite(v):
            break
        elapsed_s += 3600.0 * float(leg_km[i]) / (v * KM_PER_NM)
        etas[i + 1] = departure + timedelta(seconds=round(elapsed_s))  # type: ignore[operator]
    wps = [Waypoint(labels[0], float(lat[0]), float(lng[0]), eta=etas[0])] if n else []
    for i in range(1, n):
        wps.append(
            Waypoint(
                labels[i],
                float(lat[i]),
                float(lng[i]),
                eta=etas[i],
                speed_kn=speeds[i - 1],
                leg_km=float(leg_km[i - 1]),
                rio=rios[i - 1],
            )
        )
    return PlannedRoute(name, vessel_name, tuple(wps), dict(meta or {}))


# ----------------------------------------------------------------------------------------------------------------
# Dispatch, files
# ----------------------------------------------------------------------------------------------------------------

Writer = Callable[[PlannedRoute], bytes]
Parser = Callable[[bytes, str], PlannedRoute]


def _codec(fmt: str) -> tuple[Writer, Parser]:
    """Writer and parser of a format name from FORMATS (looked up at call time)."""
    if fmt == "rtz":
        return rtz.rtz_bytes, rtz.parse_rtz
    if fmt == "gpx":
        return gpx.gpx_bytes, gpx.parse_gpx
    if fmt == "csv":
        return route_csv.csv_bytes, route_csv.parse_csv
    return route_geojson.geojson_bytes, route_geojson.parse_geojson


def _normalise_format(fmt: str, source: str) -> str:
    key = str(fmt).lower().lstrip(".")
    if key not in FORMATS:
        msg = f"{source}: unknown route format {fmt!r}; supported formats are {_SUPPORTED}"
        raise InvalidInputError(msg)
    return key


def _format_of_path(path: Path) -> str:
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        shown = f"extension {path.suffix!r}" if path.suffix else "no extension"
        msg = f"{path}: {shown} is not a route format; use one of {_SUPPORTED}"
        raise InvalidInputError(msg)
    return suffix


def route_to_bytes(route: PlannedRoute, fmt: str) -> bytes:
    """The file content of ``route`` in format ``fmt`` (for download buttons).

    Parameters
    ----------
    route : PlannedRoute
        The route to serialise.
    fmt : str
        One of FORMATS (``"rtz"``, ``"gpx"``, ``"csv"``, ``"geojson"``), case-insensitive, a leading dot allowed.

    Returns
    -------
    bytes
        UTF-8 encoded file content.

    Raises
    ------
    InvalidInputError
        When ``fmt`` is unknown or ``route`` is not a PlannedRoute.
    """
    key = _normalise_format(fmt, "route_to_bytes")
    if not isinstance(route, PlannedRoute):
        msg = f"route_to_bytes: got {type(route).__name__}, not a PlannedRoute; build one with PlannedRoute(...)"
        raise InvalidInputError(msg)
    return _codec(key)[0](route)


def write_route(route: PlannedRoute, path: str | os.PathLike[str]) -> Path:
    """Write ``route`` to ``path`` atomically, in the format named by the extension.

    Parameters
    ----------
    route : PlannedRoute
        The route to write.
    path : str or os.PathLike
        Target file ending in ``.rtz`` (RTZ 1.1), ``.gpx`` (GPX 1.1 route), ``.csv`` or ``.geojson``.

    Returns
    -------
    pathlib.Path
        The written path.

    Raises
    ------
    InvalidInputError
        For an unknown extension, a directory or missing parent directory, or an unwritable path; an
        existing file is then left unchanged.
    """
    target = Path(path)
    data = route_to_bytes(route, _format_of_path(target))
    return atomic_write_bytes(target, data)


def parse_route(data: bytes, fmt: str, *, source: str = "<route data>", default_name: str = "route") -> PlannedRoute:
    """A PlannedRoute from file content (e.g. an upload), in format ``fmt``.

    Parameters
    ----------
    data : bytes
        The file content.
    fmt : str
        One of FORMATS, case-insensitive, a leading dot allowed.
    source : str, optional
        Name used in error messages (the file name).
    default_name : str, optional
        Route name when the content has none (CSV files never have one).

    Returns
    -------
    PlannedRoute
        The route; longitudes in [-180, 180), ETAs in UTC (times without offset are taken as UTC).

    Raises
    ------
    InvalidInputError
        With a one-line message naming ``source`` and the problem.
    """
    key = _normalise_format(fmt, source)
    if not bytes(data).strip():
        msg = f"{source}: the file is empty; export the route again or choose another file"
        raise InvalidInputError(msg)
    try:
        return _codec(key)[1](bytes(data), default_name)
    except InvalidInputError as exc:
        msg = f"{source}: {exc}"
        raise InvalidInputError(msg) from None
    except RecursionError:
        msg = f"{source}: the file is nested too deeply to be a route file; check its content"
        raise InvalidInputError(msg) from None


def read_route(path: str | os.PathLike[str]) -> PlannedRoute:
    """Read a route file: ``.rtz`` (RTZ 1.0/1.1/1.2), ``.gpx``, ``.geojson`` or ``.csv``.

    GPX files give their first route (``rte/rtept``), else their first track (all ``trkseg``
    joined), else their ``wpt`` list. GeoJSON files give their waypoint Point features when they
    have them, else their first LineString (or MultiLineString, joined), else all Point features in
    order. CSV files need ``lat`` and ``lon`` columns (``latitude``, ``lng``, ``longitude`` accepted).

    Parameters
    ----------
    path : str or os.PathLike
        The file to read.

    Returns
    -------
    PlannedRoute
        The route, named after the file when the file names none.

    Raises
    ------
    InvalidInputError
        With a one-line message naming the file and the problem: unknown extension, missing or
        empty file, malformed content, fewer than two waypoints, values out of range.
    """
    p = Path(path)
    fmt = _format_of_path(p)
    return parse_route(read_bytes(p), fmt, source=str(p), default_name=p.stem)
