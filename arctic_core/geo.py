"""Spherical geometry on arrays: haversine, bearings, turning angles, cross-track, longitude wrapping."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from arctic_core._types import FloatArray
from arctic_core.config import EARTH_RADIUS_KM
from arctic_core.errors import InvalidInputError


def wrap_lng(lng: npt.ArrayLike) -> FloatArray:
    """Longitudes mapped to [-180, 180) (the inverse S^-1 of the paper's normalisation)."""
    a = np.asarray(lng, dtype=np.float64)
    return (a + 180.0) % 360.0 - 180.0


def shift_lng(lng: npt.ArrayLike) -> FloatArray:
    """The paper's S(x): x + 360 for x < 0, so longitudes lie in [0, 360)."""
    a = np.asarray(lng, dtype=np.float64) % 360.0
    return a


def haversine_km(lat1: npt.ArrayLike, lng1: npt.ArrayLike, lat2: npt.ArrayLike, lng2: npt.ArrayLike) -> FloatArray:
    """Great-circle distance in km (haversine, R = 6371 km), elementwise."""
    p1, p2 = np.radians(lat1), np.radians(lat2)
    dphi = p2 - p1
    dl = np.radians(np.asarray(lng2, dtype=np.float64) - np.asarray(lng1, dtype=np.float64))
    a = np.sin(dphi / 2) ** 2 + np.cos(p1) * np.cos(p2) * np.sin(dl / 2) ** 2
    return 2.0 * EARTH_RADIUS_KM * np.arcsin(np.sqrt(np.clip(a, 0.0, 1.0)))


def initial_bearing_rad(
    lat1: npt.ArrayLike, lng1: npt.ArrayLike, lat2: npt.ArrayLike, lng2: npt.ArrayLike
) -> FloatArray:
    """True initial bearing (radians clockwise from north) of the great circle from 1 to 2."""
    p1, p2 = np.radians(lat1), np.radians(lat2)
    dl = np.radians(np.asarray(lng2, dtype=np.float64) - np.asarray(lng1, dtype=np.float64))
    y = np.sin(dl) * np.cos(p2)
    x = np.cos(p1) * np.sin(p2) - np.sin(p1) * np.cos(p2) * np.cos(dl)
    return np.arctan2(y, x)


def final_bearing_rad(lat1: npt.ArrayLike, lng1: npt.ArrayLike, lat2: npt.ArrayLike, lng2: npt.ArrayLike) -> FloatArray:
    """True bearing on arrival at 2 of the great circle from 1 to 2."""
    return initial_bearing_rad(lat2, lng2, lat1, lng1) + np.pi


def turn_cos(
    lat_i: npt.ArrayLike,
    lng_i: npt.ArrayLike,
    lat_j: npt.ArrayLike,
    lng_j: npt.ArrayLike,
    lat_k: npt.ArrayLike,
    lng_k: npt.ArrayLike,
) -> FloatArray:
    """cos(theta) of the turning angle at j between great-circle legs i->j and j->k.

    theta is the difference between the arrival bearing at j of leg i->j and the departure
    bearing at j of leg j->k (true bearings on the sphere): 0 straight on, pi a U-turn.
    """
    arrive = final_bearing_rad(lat_i, lng_i, lat_j, lng_j)
    depart = initial_bearing_rad(lat_j, lng_j, lat_k, lng_k)
    return np.cos(depart - arrive)


def to_xyz(lat: npt.ArrayLike, lng: npt.ArrayLike) -> FloatArray:
    """Unit vectors (n, 3) of points on the sphere."""
    p, lam = np.radians(lat), np.radians(lng)
    return np.stack([np.cos(p) * np.cos(lam), np.cos(p) * np.sin(lam), np.sin(p)], axis=-1)


def from_xyz(xyz: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """(lat, lng) in degrees of (n, 3) vectors (normalised first)."""
    v = np.asarray(xyz, dtype=np.float64)
    v = v / np.linalg.norm(v, axis=-1, keepdims=True)
    return np.degrees(np.arcsin(np.clip(v[..., 2], -1, 1))), np.degrees(np.arctan2(v[..., 1], v[..., 0]))


# ----------------------------------------------------------------------------- positions a user gives
def check_lat(lat: float, lng: float, what: str, given: object, *, order: str = "LAT,LON") -> None:
    """Reject a non-finite position or a latitude outside -90..90, naming ``what`` and, when the two
    look swapped, the expected ``order``."""
    if not (math.isfinite(lat) and math.isfinite(lng)):
        msg = f"{what} must be finite numbers {order}, got {given!r}"
        raise InvalidInputError(msg)
    if not -90.0 <= lat <= 90.0:
        hint = f" (the order is {order}: were they swapped?)" if -90.0 <= lng <= 90.0 < abs(lat) <= 180.0 else ""
        msg = f"{what} latitude {lat:g} is outside -90..90{hint}"
        raise InvalidInputError(msg)


def parse_latlng(text: str, what: str) -> tuple[float, float]:
    """A position typed as 'LAT,LON' in decimal degrees (CLI options, sweep specs, the dashboard's boxes).

    Latitude -90..90, longitude -180..180: a longitude outside is refused with its -180..180 spelling
    (no silent wrapping of a typo).
    """
    parts = [p.strip() for p in str(text).split(",")]
    try:
        if len(parts) != 2:
            raise ValueError
        lat, lng = (float(p) for p in parts)
    except ValueError:
        msg = f"{what} must look like LAT,LON in decimal degrees (e.g. 65.9,-169.0), got {text!r}"
        raise InvalidInputError(msg) from None
    check_lat(lat, lng, what, text)
    if not -180.0 <= lng <= 180.0:
        east = (lng + 180.0) % 360.0 - 180.0
        msg = f"{what} longitude {lng:g} is outside -180..180; write it as {east:g} (east positive, west negative)"
        raise InvalidInputError(msg)
    return lat, lng
