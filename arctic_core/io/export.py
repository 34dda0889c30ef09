"""Route and grid exports: GeoJSON split at ±180° so maps draw it right, with metrics as properties."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from arctic_core import geo


def split_antimeridian(lat: npt.ArrayLike, lng: npt.ArrayLike) -> list[list[list[float]]]:
    """Split a polyline into parts that never jump across ±180°.

    Returns parts of ``[lng, lat]`` positions; where a step crosses the antimeridian the
    crossing latitude is interpolated (in unwrapped longitude) and each part ends/starts
    exactly at +180 or -180.
    """
    la = np.asarray(lat, dtype=np.float64)
    lo = geo.wrap_lng(lng)
    parts: list[list[list[float]]] = [[[float(lo[0]), float(la[0])]]] if len(la) else []
    for i in range(1, len(la)):
        d = lo[i] - lo[i - 1]
        if abs(d) > 180.0:
            east_to_west = d < 0  # e.g. 179 -> -179 going east across 180
            lo_next = lo[i] + 360.0 if east_to_west else lo[i] - 360.0
            edge = 180.0 if east_to_west else -180.0
            f = (edge - lo[i - 1]) / (lo_next - lo[i - 1])
            lat_x = float(la[i - 1] + f * (la[i] - la[i - 1]))
            parts[-1].append([edge, lat_x])
            parts.append([[-edge, lat_x]])
        parts[-1].append([float(lo[i]), float(la[i])])
    return parts


def line_geometry(lat: npt.ArrayLike, lng: npt.ArrayLike) -> dict[str, Any]:
    """GeoJSON LineString, or MultiLineString when the line crosses ±180°."""
    parts = split_antimeridian(lat, lng)
    if len(parts) == 1:
        return {"type": "LineString", "coordinates": parts[0]}
    return {"type": "MultiLineString", "coordinates": parts}


def route_feature_collection(
    lat: npt.ArrayLike,
    lng: npt.ArrayLike,
    cells: list[str],
    properties: dict[str, Any],
    *,
    waypoints: bool = True,
) -> dict[str, Any]:
    """FeatureCollection: the route line with ``properties`` plus start/goal points (and cells)."""
    la = np.asarray(lat, dtype=np.float64)
    lo = geo.wrap_lng(lng)
    feats: list[dict[str, Any]] = [
        {"type": "Feature", "geometry": line_geometry(la, lo), "properties": {"kind": "route", **properties}}
    ]
    if waypoints and len(la):
        for kind, i in (("start", 0), ("goal", len(la) - 1)):
            feats.append(
                {
                    "type": "Feature",
                    "geometry": {"type": "Point", "coordinates": [float(lo[i]), float(la[i])]},
                    "properties": {"kind": kind, "h3": cells[i]},
                }
            )
    return {"type": "FeatureCollection", "features": feats}


def write_json(obj: Any, path: str | Path) -> Path:
    """Write JSON (UTF-8) to ``path`` atomically (a failed write leaves an existing file untouched)."""
    from arctic_core.io.atomic import atomic_write_text

    return atomic_write_text(path, json.dumps(obj, indent=1, default=_default))


def _default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    msg = f"cannot serialise {type(o).__name__} to JSON"
    raise TypeError(msg)


def cell_polygon(cell: int | str) -> dict[str, Any]:
    """GeoJSON geometry of one H3 cell; a cell across ±180° becomes a MultiPolygon of its two halves."""
    import h3
    import shapely
    from shapely import affinity
    from shapely.geometry import box, mapping

    cid = h3.int_to_str(int(cell)) if not isinstance(cell, str) else cell
    ring = h3.cell_to_boundary(cid)
    lngs = np.array([p[1] for p in ring])
    lats = np.array([p[0] for p in ring])
    if lngs.max() - lngs.min() <= 180.0:
        coords = [[float(x), float(y)] for x, y in zip(lngs, lats, strict=True)]
        coords.append(coords[0])
        return {"type": "Polygon", "coordinates": [coords]}
    un = np.where(lngs < 0, lngs + 360.0, lngs)
    poly = shapely.Polygon(np.column_stack([un, lats]))
    west = poly.intersection(box(0, -90, 180, 90))
    east = affinity.translate(poly.intersection(box(180, -90, 540, 90)), xoff=-360.0)
    return dict(mapping(shapely.MultiPolygon([g for g in (west, east) if not g.is_empty])))


def cells_to_geojson(cells: npt.ArrayLike, properties: dict[str, npt.ArrayLike] | None = None) -> dict[str, Any]:
    """FeatureCollection of H3 cell polygons with their id (and optional per-cell properties)."""
    import h3

    ids = [h3.int_to_str(int(c)) for c in np.asarray(cells, dtype=np.uint64)]
    props = {k: np.asarray(v) for k, v in (properties or {}).items()}
    feats = []
    for i, cid in enumerate(ids):
        pr: dict[str, Any] = {"h3": cid}
        pr.update({k: v[i].item() for k, v in props.items()})
        feats.append({"type": "Feature", "geometry": cell_polygon(cid), "properties": pr})
    return {"type": "FeatureCollection", "features": feats}


def cells_to_parquet(cells: npt.ArrayLike, path: str | Path, columns: dict[str, npt.ArrayLike] | None = None) -> Path:
    """Parquet table of cells: h3, lat, lng (centroid), res and any per-cell ``columns``; written atomically."""
    import io

    import h3
    import pandas as pd

    from arctic_core.io.atomic import atomic_write_bytes

    c = np.asarray(cells, dtype=np.uint64)
    ll = np.array([h3.cell_to_latlng(h3.int_to_str(int(x))) for x in c]).reshape(-1, 2)
    df = pd.DataFrame({
        "h3": [h3.int_to_str(int(x)) for x in c],
        "lat": ll[:, 0],
        "lng": geo.wrap_lng(ll[:, 1]),
        "res": [h3.get_resolution(h3.int_to_str(int(x))) for x in c],
        **{k: np.asarray(v) for k, v in (columns or {}).items()},
    })
    buf = io.BytesIO()
    df.to_parquet(buf, index=False)
    return atomic_write_bytes(path, buf.getvalue())
