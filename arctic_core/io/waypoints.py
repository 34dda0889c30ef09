"""Route data types (Waypoint, PlannedRoute) and the helpers shared by the route file formats.

The format modules (:mod:`arctic_core.io.rtz`, :mod:`arctic_core.io.gpx`, :mod:`arctic_core.io.route_csv`,
:mod:`arctic_core.io.route_geojson`) import from here; :mod:`arctic_core.io.route_files` re-exports the types
and dispatches between the formats. This module imports none of them.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from arctic_core.errors import InvalidInputError

__all__ = ["PlannedRoute", "Waypoint"]

KM_PER_NM = 1.852
EXT_NAMESPACE = "urn:arctic-route-planner:route-extension:1"
"""XML namespace of this project's elements inside RTZ/GPX ``extensions`` (leg length, RIO, properties)."""
EXT_PREFIX = "arctic"
MANUFACTURER = "arctic-route-planner"


# ----------------------------------------------------------------------------------------------------------------
# Data types
# ----------------------------------------------------------------------------------------------------------------


def finite_number(value: Any, what: str, label: str) -> float:
    """``value`` as a finite float, or InvalidInputError naming ``label`` and ``what``."""
    if isinstance(value, bool):
        msg = f"{label}: {what}={value!r} is not a number; give a decimal number"
        raise InvalidInputError(msg)
    try:
        x = float(value)
    except (TypeError, ValueError):
        msg = f"{label}: {what}={value!r} is not a number; give a decimal number"
        raise InvalidInputError(msg) from None
    if not math.isfinite(x):
        msg = f"{label}: {what}={value!r} is not finite; give a real number (no NaN or infinity)"
        raise InvalidInputError(msg)
    return x


def _optional_non_negative(value: Any, what: str, label: str) -> float | None:
    """None, or ``value`` as a finite float >= 0."""
    if value is None:
        return None
    x = finite_number(value, what, label)
    if x < 0:
        msg = f"{label}: {what}={x:g} is negative; give a value >= 0 or leave it empty"
        raise InvalidInputError(msg)
    return x


@dataclass(frozen=True)
class Waypoint:
    """One waypoint of a planned route, with the data of the leg that *arrives* at it.

    The leg convention follows RTZ (IEC 61174 Annex S): the leg data stored on waypoint ``i``
    describe the leg from waypoint ``i - 1`` to waypoint ``i``, so the first waypoint normally
    has no leg data (``speed_kn``, ``leg_km`` and ``rio`` are None). The same convention is used
    in every format this module writes.

    Parameters
    ----------
    name : str
        Waypoint name as shown on the ECDIS (may be empty).
    lat : float
        Latitude in decimal degrees, in [-90, 90].
    lng : float
        Longitude in decimal degrees, in [-180, 180]; stored normalised to [-180, 180) (180 -> -180).
    eta : datetime or None
        Estimated time of arrival at this waypoint (departure time for the first one). Must be
        timezone-aware; stored converted to UTC.
    speed_kn : float or None
        Planned speed over ground on the leg arriving at this waypoint, knots (>= 0).
    leg_km : float or None
        Great-circle length of the leg arriving at this waypoint, km (>= 0).
    rio : float or None
        POLARIS Risk Index Outcome of the leg arriving at this waypoint.
    extra : Mapping[str, Any]
        Further JSON-compatible properties carried through the formats that have room for them
        (RTZ/GPX extensions, GeoJSON properties; not CSV). Copied on construction; treat as read-only.

    Raises
    ------
    InvalidInputError
        When a value is not a finite number, out of range, or ``eta`` has no timezone.
    """

    name: str
    lat: float
    lng: float
    eta: datetime | None = None
    speed_kn: float | None = None
    leg_km: float | None = None
    rio: float | None = None
    extra: Mapping[str, Any] = field(default_factory=dict, hash=False)

    def __post_init__(self) -> None:
        """Check ranges, convert numbers to float, longitude to [-180, 180) and the ETA to UTC."""
        if not isinstance(self.name, str):
            msg = f"waypoint name {self.name!r} is not text; give the name as a string"
            raise InvalidInputError(msg)
        label = f"waypoint {self.name!r}"
        lat = finite_number(self.lat, "lat", label)
        if not -90.0 <= lat <= 90.0:
            msg = f"{label}: lat={lat:g} is outside [-90, 90]; give the latitude in decimal degrees (north positive)"
            raise InvalidInputError(msg)
        lng = finite_number(self.lng, "lon", label)
        if not -180.0 <= lng <= 180.0:
            msg = f"{label}: lon={lng:g} is outside [-180, 180]; give the longitude in decimal degrees (east positive)"
            raise InvalidInputError(msg)
        if lng == 180.0:
            lng = -180.0
        eta = self.eta
        if eta is not None:
            if not isinstance(eta, datetime):
                msg = f"{label}: eta={eta!r} is not a datetime; give a timezone-aware datetime (UTC)"
                raise InvalidInputError(msg)
            if eta.tzinfo is None or eta.utcoffset() is None:
                msg = f"{label}: eta={eta.isoformat()} has no timezone; give it in UTC, e.g. datetime(..., tzinfo=UTC)"
                raise InvalidInputError(msg)
            eta = eta.astimezone(UTC)
        rio = None if self.rio is None else finite_number(self.rio, "rio", label)
        if not isinstance(self.extra, Mapping):
            msg = f"{label}: extra={self.extra!r} is not a mapping; give a dict of properties"
            raise InvalidInputError(msg)
        object.__setattr__(self, "lat", lat)
        object.__setattr__(self, "lng", lng)
        object.__setattr__(self, "eta", eta)
        object.__setattr__(self, "speed_kn", _optional_non_negative(self.speed_kn, "speed_kn", label))
        object.__setattr__(self, "leg_km", _optional_non_negative(self.leg_km, "leg_km", label))
        object.__setattr__(self, "rio", rio)
        object.__setattr__(self, "extra", {str(k): v for k, v in self.extra.items()})


@dataclass(frozen=True)
class PlannedRoute:
    """A route as exchanged with the bridge: a name, the vessel and at least two waypoints.

    Parameters
    ----------
    name : str
        Route name (RTZ ``routeName``).
    vessel_name : str or None
        Vessel name (RTZ ``vesselName``), None when unknown.
    waypoints : tuple[Waypoint, ...]
        The waypoints in sailing order, at least two; a list is converted to a tuple.
    meta : dict[str, Any]
        JSON-compatible route properties (kept in RTZ/GPX extensions and GeoJSON properties; not in
        CSV). The RTZ writer also reads ``meta["xtd_nm"]``, a cross-track limit in nautical miles.
        Copied on construction; treat as read-only.

    Raises
    ------
    InvalidInputError
        When there are fewer than two waypoints or an item is not a Waypoint.
    """

    name: str
    vessel_name: str | None
    waypoints: tuple[Waypoint, ...]
    meta: Mapping[str, Any] = field(default_factory=dict, hash=False)

    def __post_init__(self) -> None:
        """Check the waypoints and copy the containers."""
        if not isinstance(self.name, str):
            msg = f"route name {self.name!r} is not text; give the name as a string"
            raise InvalidInputError(msg)
        if self.vessel_name is not None and not isinstance(self.vessel_name, str):
            msg = f"route {self.name!r}: vessel_name {self.vessel_name!r} is not text; give a string or None"
            raise InvalidInputError(msg)
        wps = tuple(self.waypoints)
        bad = [i for i, w in enumerate(wps) if not isinstance(w, Waypoint)]
        if bad:
            msg = f"route {self.name!r}: item {bad[0]} of waypoints is not a Waypoint; build each with Waypoint(...)"
            raise InvalidInputError(msg)
        if len(wps) < 2:
            msg = (
                f"route {self.name!r} has {len(wps)} waypoint(s); a route needs at least 2 (departure and "
                "destination); add the missing waypoints"
            )
            raise InvalidInputError(msg)
        if not isinstance(self.meta, Mapping):
            msg = f"route {self.name!r}: meta={self.meta!r} is not a mapping; give a dict of properties"
            raise InvalidInputError(msg)
        object.__setattr__(self, "waypoints", wps)
        object.__setattr__(self, "meta", {str(k): v for k, v in self.meta.items()})


# ----------------------------------------------------------------------------------------------------------------
# Helpers shared by the format modules (not public API)
# ----------------------------------------------------------------------------------------------------------------


def format_decimal(value: float, digits: int) -> str:
    """Fixed-point text with at most ``digits`` decimals and no exponent (valid xs:decimal)."""
    text = f"{value:.{digits}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in {"-0", ""} else text


def format_utc(t: datetime) -> str:
    """ISO 8601 UTC time with a ``Z`` (fractional seconds only when present)."""
    u = t.astimezone(UTC)
    frac = f".{u.microsecond:06d}".rstrip("0") if u.microsecond else ""
    return u.strftime("%Y-%m-%dT%H:%M:%S") + frac + "Z"


def parse_utc(text: str, what: str, label: str) -> datetime:
    """An ISO 8601 time as an aware UTC datetime; a time without offset is taken as UTC."""
    try:
        t = datetime.fromisoformat(text.strip())
    except ValueError:
        msg = f"{label}: {what}={text!r} is not an ISO 8601 time; write it like 2025-07-01T06:00:00Z"
        raise InvalidInputError(msg) from None
    return t.replace(tzinfo=UTC) if t.tzinfo is None else t.astimezone(UTC)


def parse_number(text: str | None, what: str, label: str) -> float | None:
    """A number from text (None when absent or blank), or InvalidInputError naming the field."""
    if text is None or not text.strip():
        return None
    try:
        return float(text.strip())
    except ValueError:
        msg = f"{label}: {what}={text.strip()!r} is not a number; use a decimal point, e.g. 71.25"
        raise InvalidInputError(msg) from None


def required_number(text: str | None, what: str, label: str) -> float:
    """A number that must be present (a waypoint's latitude or longitude)."""
    x = parse_number(text, what, label)
    if x is None:
        msg = f"{label}: {what} is missing; every waypoint needs lat and lon in decimal degrees"
        raise InvalidInputError(msg)
    return x


def decode_text(data: bytes, kind: str) -> str:
    """File content as text (UTF-8, an optional BOM dropped), or InvalidInputError for other encodings."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        msg = f"not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start}); save the {kind} file as UTF-8"
        raise InvalidInputError(msg) from None


def read_bytes(path: str | os.PathLike[str]) -> bytes:
    """The content of a file, or InvalidInputError for a missing, unreadable or directory path."""
    p = Path(path)
    try:
        return p.read_bytes()
    except FileNotFoundError:
        msg = f"{p}: file not found; check the path and the file name"
        raise InvalidInputError(msg) from None
    except IsADirectoryError:
        msg = f"{p}: is a directory, not a route file; give the path of a file"
        raise InvalidInputError(msg) from None
    except OSError as exc:
        msg = f"{p}: cannot read the file ({exc.strerror or exc}); check its permissions"
        raise InvalidInputError(msg) from None
