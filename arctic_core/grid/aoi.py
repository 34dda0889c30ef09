"""Areas of interest: GeoJSON loading and validation, antimeridian normalisation, presets.

An :class:`AOI` holds its polygon with *unwrapped* longitudes: a polygon that crosses
±180° is mapped with the paper's S(x) = x + 360 for x < 0 so it stays one piece (e.g.
the Bering Strait at -169° becomes 191°); a polygon that does not cross keeps [-180, 180].
Everything downstream of :mod:`arctic_core.grid.cells` works in [-180, 180) again.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import shapely
import shapely.geometry

from arctic_core import geo
from arctic_core.errors import InvalidInputError, lookup

Polygonal = shapely.Polygon | shapely.MultiPolygon
LatLng = tuple[float, float]

_POLYGON_TYPES = ("Polygon", "MultiPolygon")
_OTHER_GEOMETRY_TYPES = ("Point", "MultiPoint", "LineString", "MultiLineString")
#: An unwrapped AOI may not be wider than this (a circumpolar ring cannot be filled reliably).
MAX_WIDTH_DEG = 350.0


class AOIWarning(UserWarning):
    """An AOI was accepted after an automatic repair (ring closed, self-intersection fixed)."""


# ---------------------------------------------------------------------------------------------
# longitudes


def normalise_lngs(lng: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The paper's S(x) = x + 360 for x < 0: longitudes in [0, 360)."""
    return geo.shift_lng(lng)


def denormalise_lngs(lng: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """S^-1: longitudes back in [-180, 180)."""
    return geo.wrap_lng(lng)


def to_frame(lng: npt.ArrayLike, west: float) -> npt.NDArray[np.float64]:
    """Longitudes mapped into the frame [west, west + 360) of an (unwrapped) polygon."""
    a = np.asarray(lng, dtype=np.float64)
    return west + np.mod(a - west, 360.0)


def crosses_antimeridian(rings: Sequence[npt.ArrayLike]) -> bool:
    """Whether rings of (lng, lat) in [-180, 180] cross ±180°.

    Decided by the rings' actual longitude steps: True when two consecutive vertices of a
    ring jump by more than 180° in longitude. Rings that each stay narrower than 180° but
    together reach both > 170° and < -170° and are narrower after S(x) than before (a
    polygon split at 180° into two halves, as RFC 7946 recommends) cross too. A ring that
    itself spans 180° or more in small steps (e.g. -180 -> 0 -> 179.9) is a wide polygon,
    never a crossing.
    """
    lngs = [np.asarray(r, dtype=np.float64).reshape(-1, 2)[:, 0] for r in rings]
    if any(len(x) > 1 and np.abs(np.diff(x)).max() > 180.0 for x in lngs):
        return True
    allx = np.concatenate(lngs) if lngs else np.empty(0)
    if not len(allx) or allx.max() > 180.0:  # already unwrapped
        return False
    if any(len(x) and np.ptp(x) >= 180.0 for x in lngs):  # a wide ring drawn in steps: as drawn
        return False
    if allx.min() < -170.0 and allx.max() > 170.0:
        shifted = normalise_lngs(allx)
        return bool(np.ptp(shifted) < np.ptp(allx))
    return False


def split_at_antimeridian(polygon: Polygonal) -> list[Polygonal]:
    """An unwrapped polygon cut at ±180° into pieces with longitudes in [-180, 180]."""
    x0, _, x1, _ = shapely.bounds(polygon)
    if x0 >= -180.0 and x1 <= 180.0:
        return [polygon]
    out: list[Polygonal] = []
    for k in range(math.floor((x0 + 180.0) / 360.0), math.floor((x1 + 180.0) / 360.0) + 1):
        window = shapely.box(-180.0 + 360.0 * k, -90.0, 180.0 + 360.0 * k, 90.0)
        part = polygonal_part(shapely.intersection(polygon, window))
        if part is not None:
            out.append(shapely.transform(part, lambda xy, k=k: xy - np.array([360.0 * k, 0.0])))
    return out


def polygonal_part(geom: shapely.Geometry) -> Polygonal | None:
    """The polygonal part of a geometry (None if there is none)."""
    parts = shapely.get_parts(geom)
    polys = [p for p in parts if isinstance(p, shapely.Polygon) and not p.is_empty and p.area > 0]
    if not polys:
        return None
    return polys[0] if len(polys) == 1 else shapely.MultiPolygon(polys)


#: Mean Earth radius (km) of the area estimate (IUGG R1, as h3 uses).
_EARTH_RADIUS_KM = 6371.0088
#: Edges are cut into pieces of at most this many degrees before the equal-area projection.
_AREA_STEP_DEG = 0.25


def polygon_area_km2(polygon: Polygonal) -> float:
    """Area on the sphere (km²) of a polygon whose edges are straight in (lng, lat), as h3 fills it.

    The polygon (any longitude frame, unwrapped allowed) is densified and mapped with the
    Lambert cylindrical equal-area projection (x = lng in radians, y = sin(lat)), whose
    planar area times R² is the area on the sphere.
    """
    dense = shapely.segmentize(polygon, _AREA_STEP_DEG)
    flat = shapely.transform(dense, lambda xy: np.column_stack([np.radians(xy[:, 0]), np.sin(np.radians(xy[:, 1]))]))
    return float(shapely.area(flat)) * _EARTH_RADIUS_KM**2


# ---------------------------------------------------------------------------------------------
# the AOI


def geometry_key(polygon: Polygonal) -> str:
    """Stable content hash of a geometry (coordinates rounded to 1e-7°, ring order normalised)."""
    rounded = shapely.transform(shapely.normalize(polygon), lambda xy: np.round(xy, 7))
    return hashlib.sha256(b"aoi-v1:" + shapely.to_wkb(rounded, output_dimension=2)).hexdigest()[:16]


def _check_latlng(value: Any, what: str) -> LatLng:
    try:
        lat, lng = (float(v) for v in value)
    except (TypeError, ValueError):
        msg = f"`{what}` must be [lat, lng] (two numbers), got {value!r}"
        raise InvalidInputError(msg) from None
    geo.check_lat(lat, lng, f"`{what}`", value, order="[lat, lng], not GeoJSON's [lng, lat]")
    return lat, float(denormalise_lngs(lng))


@dataclasses.dataclass(frozen=True)
class AOI:
    """An area of interest: a polygon (lng unwrapped, see the module doc) and optional endpoints.

    Attributes
    ----------
    name
        Display name.
    polygon
        Shapely Polygon or MultiPolygon, coordinates (lng, lat); lng continuous across
        ±180° (S(x)) when the area crosses the antimeridian.
    start, goal
        Default endpoints as (lat, lng) with lng in [-180, 180), or None.
    key
        Stable content hash of the geometry (cache key); computed when left empty.
    """

    name: str
    polygon: Polygonal
    start: LatLng | None = None
    goal: LatLng | None = None
    key: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.polygon, shapely.Polygon | shapely.MultiPolygon):
            msg = f"`polygon` must be a shapely Polygon or MultiPolygon, got {type(self.polygon).__name__}"
            raise InvalidInputError(msg)
        if not self.polygon.is_valid:
            msg = f"`polygon` is invalid ({shapely.is_valid_reason(self.polygon)}); repair it with shapely.make_valid"
            raise InvalidInputError(msg)
        if self.polygon.is_empty or self.polygon.area <= 0:
            msg = "`polygon` is empty; an AOI needs an area"
            raise InvalidInputError(msg)
        for what in ("start", "goal"):
            value = getattr(self, what)
            if value is not None:
                object.__setattr__(self, what, _check_latlng(value, what))
        if not self.key:
            object.__setattr__(self, "key", geometry_key(self.polygon))
        shapely.prepare(self.polygon)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(min_lng, min_lat, max_lng, max_lat) in the polygon's (unwrapped) frame."""
        x0, y0, x1, y1 = shapely.bounds(self.polygon)
        return float(x0), float(y0), float(x1), float(y1)

    @property
    def lng_span_deg(self) -> float:
        """Real longitude extent (degrees) of the polygon in its own (unwrapped) frame."""
        x0, _, x1, _ = self.bounds
        return x1 - x0

    @functools.cached_property
    def area_km2(self) -> float:
        """Area on the sphere in km² (see :func:`polygon_area_km2`)."""
        return polygon_area_km2(self.polygon)

    @property
    def crosses_antimeridian(self) -> bool:
        """Whether the polygon extends past 180° (or -180°)."""
        x0, _, x1, _ = self.bounds
        return x1 > 180.0 or x0 < -180.0

    def to_geojson(self) -> dict[str, Any]:
        """A GeoJSON Feature (lng unwrapped as stored; split with :func:`split_at_antimeridian` for maps)."""
        props: dict[str, Any] = {"name": self.name, "key": self.key}
        if self.start is not None:
            props["start"] = list(self.start)
        if self.goal is not None:
            props["goal"] = list(self.goal)
        return {"type": "Feature", "properties": props, "geometry": shapely.geometry.mapping(self.polygon)}


def contains(aoi: AOI, lat: npt.ArrayLike, lng: npt.ArrayLike) -> npt.NDArray[np.bool_]:
    """Whether points (lat, lng; any longitude convention) lie inside the AOI, elementwise."""
    x = to_frame(lng, aoi.bounds[0])
    return np.asarray(shapely.contains_xy(aoi.polygon, x, np.asarray(lat, dtype=np.float64)), dtype=bool)


# ---------------------------------------------------------------------------------------------
# GeoJSON


def _ring(raw: Any, where: str) -> npt.NDArray[np.float64]:
    """One linear ring as an (n, 2) array of (lng, lat), closed, validated."""
    if not isinstance(raw, list | tuple):
        msg = f"{where} must be a list of [lng, lat] positions, got {type(raw).__name__}"
        raise InvalidInputError(msg)
    try:
        xy = np.array([[float(p[0]), float(p[1])] for p in raw], dtype=np.float64).reshape(-1, 2)
    except (TypeError, ValueError, IndexError):
        msg = f"{where} has a position that is not [lng, lat] numbers"
        raise InvalidInputError(msg) from None
    if not np.isfinite(xy).all():
        msg = f"{where} has a non-finite coordinate (NaN or infinity)"
        raise InvalidInputError(msg)
    bad_lat = np.abs(xy[:, 1]) > 90.0
    if bad_lat.any():
        i = int(np.argmax(bad_lat))
        hint = " — GeoJSON positions are [lng, lat]; were they swapped?" if abs(xy[i, 0]) <= 90.0 else ""
        msg = f"{where} position {i} has latitude {xy[i, 1]} outside -90..90{hint}"
        raise InvalidInputError(msg)
    bad_lng = np.abs(xy[:, 0]) > 360.0
    if bad_lng.any():
        i = int(np.argmax(bad_lng))
        msg = f"{where} position {i} has longitude {xy[i, 0]} outside -360..360"
        raise InvalidInputError(msg)
    if len(xy) and not np.array_equal(xy[0], xy[-1]):
        warnings.warn(f"{where} was not closed (first position != last); closed it by repeating the first",
                      AOIWarning, stacklevel=6)
        xy = np.vstack([xy, xy[:1]])
    if len(xy) < 4:
        msg = (f"{where} has {len(xy)} positions; a polygon ring needs at least 4 "
               "(3 distinct corners and the first repeated at the end)")
        raise InvalidInputError(msg)
    return xy


def _polygon_rings(coords: Any, where: str) -> list[npt.NDArray[np.float64]]:
    if not isinstance(coords, list | tuple) or not coords:
        msg = f"{where} has no coordinates (empty polygon); give at least an outer ring"
        raise InvalidInputError(msg)
    return [_ring(r, f"{where} ring {i}") for i, r in enumerate(coords)]


def _geometry_polygons(geom: Any, where: str) -> list[list[npt.NDArray[np.float64]]]:
    """Rings of every polygon in a GeoJSON geometry (Polygon, MultiPolygon, GeometryCollection)."""
    if not isinstance(geom, Mapping):
        msg = f"{where} has no geometry object (got {geom!r}); give a Polygon or MultiPolygon"
        raise InvalidInputError(msg)
    gtype = geom.get("type")
    if gtype == "Polygon":
        return [_polygon_rings(geom.get("coordinates"), where)]
    if gtype == "MultiPolygon":
        coords = geom.get("coordinates")
        if not isinstance(coords, list | tuple) or not coords:
            msg = f"{where} is an empty MultiPolygon; give at least one polygon"
            raise InvalidInputError(msg)
        return [_polygon_rings(c, f"{where} polygon {i}") for i, c in enumerate(coords)]
    if gtype == "GeometryCollection":
        members = geom.get("geometries") or []
        polys = [m for m in members if isinstance(m, Mapping) and m.get("type") in _POLYGON_TYPES]
        if not polys:
            msg = f"{where} is a GeometryCollection without a Polygon or MultiPolygon; an AOI must be an area"
            raise InvalidInputError(msg)
        return [p for i, m in enumerate(polys) for p in _geometry_polygons(m, f"{where} member {i}")]
    if gtype in _OTHER_GEOMETRY_TYPES:
        msg = (f"{where} is a {gtype}, but an AOI must be a Polygon or MultiPolygon (an area); "
               "draw the corridor as a closed polygon (a route line can be buffered into one)")
        raise InvalidInputError(msg)
    msg = f"{where} has unknown geometry type {gtype!r}; expected Polygon or MultiPolygon"
    raise InvalidInputError(msg)


def _collect(obj: Mapping[str, Any]) -> tuple[list[list[npt.NDArray[np.float64]]], dict[str, Any]]:
    """(polygons as ring lists, merged properties) of a GeoJSON object."""
    otype = obj.get("type")
    if otype == "FeatureCollection":
        features = obj.get("features")
        if not isinstance(features, list) or not features:
            msg = "the FeatureCollection has no features; add a Polygon feature that outlines the AOI"
            raise InvalidInputError(msg)
        polys: list[list[npt.NDArray[np.float64]]] = []
        props: dict[str, Any] = {}
        skipped: list[str] = []
        for i, feat in enumerate(features):
            if not isinstance(feat, Mapping) or feat.get("type") != "Feature":
                msg = f"FeatureCollection item {i} is not a GeoJSON Feature"
                raise InvalidInputError(msg)
            geom = feat.get("geometry")
            gtype = geom.get("type") if isinstance(geom, Mapping) else None
            if gtype in (*_POLYGON_TYPES, "GeometryCollection"):
                polys += _geometry_polygons(geom, f"feature {i}")
                for k, v in (feat.get("properties") or {}).items():
                    props.setdefault(k, v)
            else:
                skipped.append(f"{i} ({gtype})")
        if not polys:
            msg = (f"the FeatureCollection has no Polygon or MultiPolygon feature (features: {', '.join(skipped)}); "
                   "an AOI must be an area")
            raise InvalidInputError(msg)
        return polys, props
    if otype == "Feature":
        return _geometry_polygons(obj.get("geometry"), "the feature"), dict(obj.get("properties") or {})
    if otype in (*_POLYGON_TYPES, "GeometryCollection", *_OTHER_GEOMETRY_TYPES):
        return _geometry_polygons(obj, "the geometry"), {}
    msg = (f"not GeoJSON: `type` is {otype!r}; expected a Polygon, MultiPolygon, Feature or FeatureCollection "
           "(RFC 7946)")
    raise InvalidInputError(msg)


def aoi_from_geojson(obj: Any, *, name: str | None = None, fix_invalid: bool = True) -> AOI:
    """Build an :class:`AOI` from a GeoJSON object (validated; antimeridian normalised).

    Parameters
    ----------
    obj
        A parsed GeoJSON Polygon, MultiPolygon, Feature or FeatureCollection (the union
        of its polygon features). Feature properties may hold ``"start"`` and ``"goal"``
        as ``[lat, lng]`` and a ``"name"``.
    name
        Display name; defaults to the ``name`` property, else ``"aoi"``.
    fix_invalid
        Repair self-intersecting polygons with ``shapely.make_valid`` (with an
        :class:`AOIWarning`) instead of raising.

    Raises
    ------
    InvalidInputError
        The object is not GeoJSON, not an area, empty, has a malformed ring or
        out-of-range latitudes, or is invalid with ``fix_invalid=False``.
    """
    return _aoi_from_obj(obj, name, "aoi", fix_invalid)


def _aoi_from_obj(obj: Any, name: str | None, default_name: str, fix_invalid: bool) -> AOI:
    if not isinstance(obj, Mapping) or "type" not in obj:
        got = type(obj).__name__ if not isinstance(obj, Mapping) else "an object without `type`"
        msg = f"not GeoJSON: expected a JSON object with a `type` member (e.g. a Feature), got {got}"
        raise InvalidInputError(msg)
    polys, props = _collect(obj)
    if any(np.ptp(r[:, 0]) >= 360.0 - 1e-6 for p in polys for r in p):
        msg = ("the AOI spans (nearly) all longitudes; circumpolar areas are not supported, "
               "draw a corridor narrower than 350° (e.g. the Northern Sea Route only)")
        raise InvalidInputError(msg)
    all_rings = [r for p in polys for r in p]
    if crosses_antimeridian(all_rings):
        raw_span = float(np.ptp(np.concatenate([r[:, 0] for r in all_rings])))
        polys = [[np.column_stack([normalise_lngs(r[:, 0]), r[:, 1]]) for r in p] for p in polys]
        new_span = float(np.ptp(np.concatenate([r[:, 0] for p in polys for r in p])))
        if raw_span > 270.0 and new_span < 1.0:
            warnings.warn(f"the AOI has an edge jumping {raw_span:.1f}° in longitude, read as crossing ±180°: it is "
                          f"only {new_span:.2g}° wide; to draw a polygon that wide instead, add vertices "
                          "along its long edges (no step longer than 180°)", AOIWarning, stacklevel=3)
    shapes = []
    for i, rings in enumerate(polys):
        poly = shapely.Polygon(rings[0], rings[1:])
        if shapely.MultiPoint(rings[0]).convex_hull.area == 0:
            msg = f"polygon {i} is empty (zero area: its corners are collinear or repeated); draw an area"
            raise InvalidInputError(msg)
        if not poly.is_valid:
            reason = shapely.is_valid_reason(poly)
            kind = "crosses itself" if "Self-intersection" in reason else "is invalid"
            msg = f"polygon {i} {kind} ({reason}); redraw it so no edges cross"
            if not fix_invalid:
                raise InvalidInputError(msg)
            warnings.warn(f"{msg}; repaired it with shapely.make_valid", AOIWarning, stacklevel=3)
            fixed = polygonal_part(shapely.make_valid(poly))
            if fixed is None:
                msg = f"polygon {i} has no area after repair ({reason}); redraw it"
                raise InvalidInputError(msg)
            poly = fixed
        if poly.area > 0:
            shapes.append(poly)
    union = polygonal_part(shapely.union_all(shapes)) if shapes else None
    if union is None:
        msg = "the AOI is empty (zero area: all corners collinear or repeated); draw a polygon with an area"
        raise InvalidInputError(msg)
    x0, _, x1, _ = shapely.bounds(union)
    if x1 - x0 > MAX_WIDTH_DEG:
        msg = (f"the AOI spans {x1 - x0:.0f}° of longitude; circumpolar areas are not supported, "
               "draw a corridor narrower than 350° (e.g. the Northern Sea Route only)")
        raise InvalidInputError(msg)
    label = name if name is not None else str(props.get("name") or default_name)
    start = _check_latlng(props["start"], "start") if props.get("start") is not None else None
    goal = _check_latlng(props["goal"], "goal") if props.get("goal") is not None else None
    return AOI(label, union, start, goal)


def load_aoi(path: str | Path, *, name: str | None = None, fix_invalid: bool = True) -> AOI:
    """Read a GeoJSON file into an :class:`AOI` (see :func:`aoi_from_geojson`)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        msg = f"cannot read AOI file {str(p)!r} ({exc.__class__.__name__}: {exc}); give the path of a GeoJSON file"
        raise InvalidInputError(msg) from None
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        msg = (f"AOI file {str(p)!r} is not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno}); "
               "save it as GeoJSON")
        raise InvalidInputError(msg) from None
    return _aoi_from_obj(obj, name, p.stem, fix_invalid)


# ---------------------------------------------------------------------------------------------
# presets


#: Half-size of the square cut around each puddle (km): under half the res-6 cell spacing.
_PUDDLE_HALF_KM = 2.0

#: Isolated puddles (lagoons, fjords) cut out of the corridors as ±2 km squares, so each corridor's
#: water is one connected component at res 5 and 6 (found by BFS over the sea cells).
_PUDDLES: tuple[LatLng, ...] = (
    (72.99, 71.41), (75.24, 142.60), (75.52, 142.42), (75.58, 142.54),
    (75.63, 142.66), (75.95, 59.71), (80.47, 59.08), (80.51, 58.78),
    (80.53, 59.10), (80.516, 58.168),
)
#: The Bering Strait crossing, Alaska side to Chukotka, shared by every corridor's ring.
_BERING_GATE: tuple[LatLng, ...] = (
    (66.88, 192.10), (65.98, 192.27), (65.31, 192.30), (65.28, 189.80), (65.81, 189.74), (66.35, 190.05),
    (66.87, 188.45),
)
#: The Chukotka coast west to the Kolyma (every ring follows it).
_CHUKOTKA_COAST: tuple[LatLng, ...] = (
    (67.26, 186.17), (67.83, 183.98), (68.49, 181.93), (69.08, 180.06), (69.51, 178.16), (69.84, 175.78),
    (70.08, 172.36), (70.23, 169.98), (70.13, 167.54), (70.13, 163.93),
)
#: The East Siberian and Laptev coast west past the Lena delta (the nsr, medium and large rings).
_SHELF_COAST: tuple[LatLng, ...] = (
    (70.34, 160.76), (70.95, 156.69), (71.45, 152.69), (71.85, 149.72), (72.33, 146.43), (72.63, 143.40),
    (73.05, 139.65), (73.34, 135.78), (73.55, 130.66), (73.95, 126.77), (73.94, 121.86), (74.30, 116.26),
)
#: The rest of the nsr ring: western Laptev Sea, round Taymyr, Gulf of Ob, Novaya Zemlya, east along 83.2° N.
_NSR_REST: tuple[LatLng, ...] = (
    (75.60, 112.80), (76.66, 109.86), (77.30, 106.08), (77.73, 104.12), (77.47, 101.63), (77.22, 97.74),
    (76.52, 93.23), (75.50, 88.77), (74.49, 82.66), (73.88, 78.08), (73.51, 75.06), (72.15, 74.30),
    (71.63, 73.77), (71.19, 73.17), (71.32, 71.99), (71.78, 72.29), (72.28, 72.47), (72.84, 72.11),
    (75.82, 54.10), (80.32, 56.85), (80.56, 58.44), (80.62, 65.40), (80.16, 77.50), (79.54, 88.89),
    (78.62, 99.25), (78.48, 104.75), (79.39, 113.93), (79.54, 125.15), (83.20, 130.28), (83.20, 133.59),
    (83.20, 137.81), (83.20, 140.63), (83.20, 144.84), (83.20, 147.66), (83.20, 151.88), (83.20, 156.09),
    (83.20, 160.31), (83.20, 164.53), (83.20, 167.34), (83.20, 171.56), (83.20, 175.78), (83.20, 178.59),
    (83.20, 182.81), (83.20, 187.03), (83.20, 189.84), (83.20, 195.47), (83.20, 201.09), (83.20, 206.72),
    (83.20, 209.53), (83.20, 213.75), (83.20, 219.38), (83.20, 223.59), (83.20, 226.41), (83.20, 232.03),
    (83.20, 237.73), (83.01, 236.97), (80.72, 235.04), (77.59, 226.91), (75.58, 216.13), (74.46, 206.04),
    (72.55, 196.80), (70.21, 194.56),
)
#: The small ring's offshore side, Kolyma back to the Bering Strait.
_SMALL_OFFSHORE: tuple[LatLng, ...] = (
    (70.36, 160.66), (70.66, 161.05), (74.55, 165.46), (75.64, 165.98), (75.77, 170.61), (75.50, 176.32),
    (74.82, 181.53), (73.83, 186.18), (72.51, 188.74), (71.16, 189.21), (70.08, 189.00), (69.10, 188.94),
    (67.99, 190.24),
)
#: The medium ring's offshore side, western Laptev Sea back to the Bering Strait.
_MEDIUM_OFFSHORE: tuple[LatLng, ...] = (
    (75.42, 113.26), (76.84, 123.21), (79.61, 125.21), (80.14, 133.14), (79.62, 144.15), (78.86, 152.46),
    (78.29, 155.52), (77.87, 159.88), (77.34, 163.62), (76.74, 167.84), (76.80, 170.78), (76.50, 177.41),
    (75.72, 183.03), (74.58, 188.15), (73.09, 190.71), (71.61, 190.75), (69.41, 189.46), (68.16, 190.54),
)
#: The rest of the large ring: western Laptev Sea, Vilkitsky Strait, the Kara Sea, back east offshore.
_LARGE_REST: tuple[LatLng, ...] = (
    (75.60, 112.80), (76.66, 109.86), (77.30, 106.08), (77.73, 104.12), (77.47, 101.63), (77.22, 97.74),
    (76.52, 93.23), (75.50, 88.78), (74.64, 83.59), (77.75, 72.66), (78.41, 79.03), (78.48, 86.48),
    (78.45, 93.63), (78.62, 99.25), (78.48, 104.75), (78.35, 119.60), (78.11, 124.00), (82.20, 128.38),
    (82.91, 139.84), (82.51, 150.76), (82.42, 152.82), (81.23, 164.11), (80.78, 166.07), (80.45, 168.99),
    (79.86, 172.76), (79.45, 181.91), (78.35, 188.93), (76.71, 195.36), (74.68, 197.47), (72.86, 195.85),
    (71.56, 193.30), (70.32, 191.12), (68.68, 191.46),
)
_NSR_RING = _CHUKOTKA_COAST[5:] + _SHELF_COAST + _NSR_REST + _BERING_GATE + _CHUKOTKA_COAST[:6]
_SMALL_RING = _BERING_GATE[-1:] + _CHUKOTKA_COAST + _SMALL_OFFSHORE + _BERING_GATE
_MEDIUM_RING = _BERING_GATE[-1:] + _CHUKOTKA_COAST + _SHELF_COAST + _MEDIUM_OFFSHORE + _BERING_GATE
_LARGE_RING = _CHUKOTKA_COAST + _SHELF_COAST + _LARGE_REST + _BERING_GATE + _CHUKOTKA_COAST[:1]


@dataclasses.dataclass(frozen=True, slots=True)
class Preset:
    """A built-in corridor: ring vertices (lat, lng; lng unwrapped, continuous across 180°) and endpoints."""

    name: str
    label: str
    vertices: tuple[LatLng, ...]
    start: LatLng
    goal: LatLng
    description: str

    def to_aoi(self) -> AOI:
        """The preset as an :class:`AOI` (the ring minus the :data:`_PUDDLES` inside it)."""
        ring = shapely.Polygon([(lng, lat) for lat, lng in self.vertices])
        cuts = []
        for lat, lng in _PUDDLES:
            x = float(to_frame(lng, ring.bounds[0]))
            if ring.contains(shapely.Point(x, lat)):
                dlat = _PUDDLE_HALF_KM / 111.19
                dlng = dlat / math.cos(math.radians(lat))
                cuts.append(shapely.box(x - dlng, lat - dlat, x + dlng, lat + dlat))
        polygon = ring.difference(shapely.union_all(cuts)) if cuts else ring
        return AOI(self.name, polygon, self.start, self.goal)


_BERING = (65.9, -169.0)

#: The built-in corridors. All start in the Bering Strait and run west along the Northern
#: Sea Route over the Siberian shelf. They were drawn as a centreline (Bering Strait,
#: Chukchi Sea, Long Strait, East Siberian Sea, north of the New Siberian Islands' straits,
#: Laptev Sea, Vilkitsky Strait, Kara Sea, Gulf of Ob) offset ~20-60 km towards the coast
#: and a variable width offshore, tuned so the res-5 sea-cell counts match the paper's
#: graphs; lagoons that would be cut off from the corridor are removed (:data:`_PUDDLES`).
#: Sizes (sea cells res 5 / res 6) and shortest sea-cell routes are asserted in tests.
PRESETS: dict[str, Preset] = {
    "nsr": Preset(
        "nsr", "Northern Sea Route: Bering Strait -> Sabetta", _NSR_RING, _BERING, (71.27, 72.07),
        "The paper's corridor, Bering Strait to Sabetta (Ob estuary; Sabetta is ~1 km inland, the router "
        "snaps it to the nearest sea cell). ~13,300 sea cells at res 5, route ~4,700 km."),
    "small": Preset(
        "small", "Small: Bering Strait -> Kolyma (East Siberian Sea)", _SMALL_RING, _BERING, (70.49, 161.12),
        "Sized like the paper's small graph (2,045 nodes): ~2,000 sea cells at res 5, route ~1,450 km."),
    "medium": Preset(
        "medium", "Medium: Bering Strait -> Laptev Sea (Taymyr)", _MEDIUM_RING, _BERING, (75.51, 114.61),
        "Sized like the paper's medium graph (5,130 nodes): ~5,000 sea cells at res 5, route ~3,150 km."),
    "large": Preset(
        "large", "Large: Bering Strait -> Kara Sea (past Vilkitsky Strait)", _LARGE_RING, _BERING, (74.95, 83.19),
        "Sized like the paper's large graph (7,884 nodes): ~8,000 sea cells at res 5, route ~4,050 km."),
}


@functools.cache
def get_preset(name: str) -> AOI:
    """The built-in AOI called ``name`` (see :data:`PRESETS`)."""
    return lookup(PRESETS, name, "AOI preset", "presets").to_aoi()
