"""CSV route files: one row per waypoint, leg columns describing the leg arriving at the row's waypoint."""

from __future__ import annotations

import csv
import io

from arctic_core.errors import InvalidInputError
from arctic_core.io.waypoints import (
    PlannedRoute,
    Waypoint,
    decode_text,
    format_decimal,
    format_utc,
    parse_number,
    parse_utc,
    required_number,
)

__all__ = ["CSV_COLUMNS", "csv_bytes", "parse_csv"]

CSV_COLUMNS: tuple[str, ...] = ("waypoint", "lat", "lon", "eta", "leg_km", "leg_speed_kn", "rio")
"""Header of the CSV files this module writes (leg columns describe the leg arriving at the row's waypoint)."""

_CSV_ALIASES: dict[str, tuple[str, ...]] = {
    "waypoint": ("waypoint", "name", "wp", "waypoint_name"),
    "lat": ("lat", "latitude", "lat_deg"),
    "lon": ("lon", "lng", "long", "longitude", "lon_deg", "lng_deg"),
    "eta": ("eta", "eta_utc", "time"),
    "leg_km": ("leg_km",),
    "leg_speed_kn": ("leg_speed_kn", "speed_kn", "speed"),
    "rio": ("rio",),
}


def _opt(x: float | None, digits: int) -> str:
    return "" if x is None else format_decimal(x, digits)


def csv_bytes(route: PlannedRoute) -> bytes:
    """The CSV file content of ``route`` (UTF-8, header CSV_COLUMNS)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for wp in route.waypoints:
        eta = "" if wp.eta is None else format_utc(wp.eta)
        coords = [format_decimal(wp.lat, 9), format_decimal(wp.lng, 9)]
        w.writerow([wp.name, *coords, eta, _opt(wp.leg_km, 6), _opt(wp.speed_kn, 6), _opt(wp.rio, 6)])
    return buf.getvalue().encode("utf-8")


def parse_csv(data: bytes, default_name: str) -> PlannedRoute:
    """A route named ``default_name`` from CSV content (``,``, ``;`` or tab separated; column aliases accepted)."""
    text = decode_text(data, "CSV")
    if "\x00" in text:
        msg = "contains NUL bytes, so it is not a CSV text file; export the route as CSV again"
        raise InvalidInputError(msg)
    first = text.lstrip().split("\n", 1)[0]
    delimiter = max((",", ";", "\t"), key=first.count)
    reader = csv.reader(io.StringIO(text), delimiter=delimiter)
    expected = ",".join(CSV_COLUMNS)
    header: list[str] | None = None
    col: dict[str, int] = {}
    wps: list[Waypoint] = []
    for row in reader:
        if not any(cell.strip() for cell in row):
            continue
        if header is None:
            header = [h.strip().lower().replace(" ", "_").replace("-", "_") for h in row]
            for key, aliases in _CSV_ALIASES.items():
                hits = [i for i, h in enumerate(header) if h in aliases]
                if len(hits) > 1:
                    msg = f"header has {len(hits)} columns for {key} ({', '.join(row[i] for i in hits)}); keep one"
                    raise InvalidInputError(msg)
                if hits:
                    col[key] = hits[0]
            if "lat" not in col or "lon" not in col:
                msg = f"header {first.strip()[:80]!r} has no lat and lon columns; the first line must be {expected}"
                raise InvalidInputError(msg)
            continue
        line = f"line {reader.line_num}"
        if len(row) != len(header):
            msg = f"{line} has {len(row)} fields but the header has {len(header)}; quote names that contain commas"
            raise InvalidInputError(msg)

        def cell(key: str, r: list[str] = row) -> str | None:
            return r[col[key]].strip() if key in col else None

        name = cell("waypoint") or f"WP{len(wps) + 1}"
        label = f"{line}, waypoint {name!r}"
        eta_text = cell("eta")
        try:
            wps.append(
                Waypoint(
                    name,
                    required_number(cell("lat"), "lat", label),
                    required_number(cell("lon"), "lon", label),
                    eta=parse_utc(eta_text, "eta", label) if eta_text else None,
                    speed_kn=parse_number(cell("leg_speed_kn"), "leg_speed_kn", label),
                    leg_km=parse_number(cell("leg_km"), "leg_km", label),
                    rio=parse_number(cell("rio"), "rio", label),
                )
            )
        except InvalidInputError as exc:
            text_ = str(exc)
            msg = text_ if text_.startswith("line ") else f"{line}: {text_}"
            raise InvalidInputError(msg) from None
    if header is None:
        msg = f"has no header line; the first line must be {expected}"
        raise InvalidInputError(msg)
    return PlannedRoute(default_name, None, tuple(wps))
