"""How the voyage benchmark measures a route, shared by ``benchmarks/bench_voyage.py`` and ``polarroute_run.py``.

km by haversine (R = 6371 km), points every <= 1 km along the great-circle legs between waypoints
(with the arc length each one stands for) and bilinear sampling of a latitude x longitude grid in
any longitude convention. numpy only: the PolarRoute driver runs in PolarRoute's own virtualenv,
which has no arctic_core. The driver imports it as ``route_measures`` (its own folder is on
``sys.path``), ``bench_voyage.py`` as ``peers.route_measures``.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np

R_KM = 6371.0
STEP_KM = 1.0


def haversine_km(lat1: Any, lng1: Any, lat2: Any, lng2: Any) -> Any:
    p1, p2 = np.radians(lat1), np.radians(lat2)
    dp, dl = p2 - p1, np.radians(np.asarray(lng2) - np.asarray(lng1))
    a = np.sin(dp / 2) ** 2 + np.cos(p1) * np.cos(p2) * np.sin(dl / 2) ** 2
    return 2 * R_KM * np.arcsin(np.sqrt(np.clip(a, 0.0, 1.0)))


def polyline_km(pts: list[tuple[float, float]]) -> float:
    a = np.asarray(pts, dtype=np.float64)
    return float(haversine_km(a[:-1, 0], a[:-1, 1], a[1:, 0], a[1:, 1]).sum()) if len(a) > 1 else 0.0


def _xyz(lat: Any, lng: Any) -> np.ndarray:
    p, lam = np.radians(lat), np.radians(lng)
    return np.stack([np.cos(p) * np.cos(lam), np.cos(p) * np.sin(lam), np.sin(p)], axis=-1)


def densify(pts: list[tuple[float, float]], step_km: float = STEP_KM) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points every <= step_km along the great-circle legs, with the arc length each one stands for."""
    lat_out, lng_out, w_out = [], [], []
    for (la1, lo1), (la2, lo2) in itertools.pairwise(pts):
        d = float(haversine_km(la1, lo1, la2, lo2))
        n = max(1, math.ceil(d / step_km))
        t = (np.arange(n) + 0.5) / n  # midpoints of n equal pieces
        a, b = _xyz(la1, lo1), _xyz(la2, lo2)
        om = math.acos(float(np.clip(a @ b, -1.0, 1.0)))
        if om < 1e-12:
            p = np.repeat(a[None, :], n, axis=0)
        else:
            p = (np.sin((1 - t) * om)[:, None] * a + np.sin(t * om)[:, None] * b) / math.sin(om)
        lat_out.append(np.degrees(np.arcsin(np.clip(p[:, 2], -1, 1))))
        lng_out.append(np.degrees(np.arctan2(p[:, 1], p[:, 0])))
        w_out.append(np.full(n, d / n))
    if not lat_out:
        return np.empty(0), np.empty(0), np.empty(0)
    return np.concatenate(lat_out), np.concatenate(lng_out), np.concatenate(w_out)


def bilinear(grid_lat: np.ndarray, grid_lng: np.ndarray, values: np.ndarray, lat: Any, lng: Any) -> np.ndarray:
    """``values`` (lat x lng, both axes increasing) at the points, bilinear; longitudes in any convention."""
    x = grid_lng[0] + np.mod(np.asarray(lng) - grid_lng[0], 360.0)
    fy = np.clip(np.interp(lat, grid_lat, np.arange(grid_lat.size)), 0, grid_lat.size - 1.000001)
    fx = np.clip(np.interp(x, grid_lng, np.arange(grid_lng.size)), 0, grid_lng.size - 1.000001)
    iy, ix = fy.astype(int), fx.astype(int)
    wy, wx = fy - iy, fx - ix
    s = values
    return ((1 - wy) * ((1 - wx) * s[iy, ix] + wx * s[iy, ix + 1])
            + wy * ((1 - wx) * s[iy + 1, ix] + wx * s[iy + 1, ix + 1]))
