"""Spherical geometry on arrays: haversine, bearings, turning angles, cross-track, longitude wrapping."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from arctic_core._types import FloatArray
from arctic_core.config import EARTH_RADIUS_KM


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


def midpoint(
    lat1: npt.ArrayLike, lng1: npt.ArrayLike, lat2: npt.ArrayLike, lng2: npt.ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Great-circle midpoints (lat, lng) in degrees."""
    return from_xyz(to_xyz(lat1, lng1) + to_xyz(lat2, lng2))
