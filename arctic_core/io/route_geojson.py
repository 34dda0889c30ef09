"""GeoJSON route files (RFC 7946): a route LineString (cut at ±180°) plus one Point feature per waypoint."""

from __future__ import annotations

import itertools
import json
from collections.abc import Mapping
from typing import Any

from arctic_core.errors import InvalidInputError
from arctic_core.io.waypoints import PlannedRoute, Waypoint, decode_text, finite_number, format_utc, parse_utc

__all__ = ["geojson_bytes", "parse_geojson"]

_POINT_KEYS = frozenset({"kind", "index", "name", "eta", "leg_km", "leg_speed_kn", "speed_kn", "rio", "extra"})
_ROUTE_KEYS = frozenset({"kind", "name", "vessel_name", "meta"})


def _line_parts(route: PlannedRoute) -> list[list[list[float]]]:
    """[lng, lat] parts of the route line, cut where a leg crosses ±180° (RFC 7946 §3.1.9)."""
    wps = route.waypoints
    parts: list[list[list[float]]] = [[[wps[0].lng, wps[0].lat]]]
    for a, b in itertools.pairwise(wps):
        d = b.lng - a.lng
        if abs(d) > 180.0:
            edge = 180.0 if d < 0 else -180.0
            b_unwrapped = b.lng + (360.0 if d < 0 else -360.0)
            f = (edge - a.lng) / (b_unwrapped - a.lng)
            lat_x = a.lat + f * (b.lat - a.lat)
            parts[-1].append([edge, lat_x])
            parts.append([[-edge, lat_x]])
        parts[-1].append([b.lng, b.lat])
    return parts


def geojson_bytes(route: PlannedRoute) -> bytes:
    """The GeoJSON FeatureCollection of ``route`` as UTF-8 bytes."""
    parts = _line_parts(route)
    line = (
        {"type": "LineString", "coordinates": parts[0]}
        if len(parts) == 1
        else {"type": "MultiLineString", "coordinates": parts}
    )
    route_props: dict[str, Any] = {"kind": "route", "name": route.name, "vessel_name": route.vessel_name}
    if route.meta:
        route_props["meta"] = route.meta
    features: list[dict[str, Any]] = [{"type": "Feature", "geometry": line, "properties": route_props}]
    for i, wp in enumerate(route.waypoints):
        props: dict[str, Any] = {
            "kind": "waypoint",
            "index": i,
            "name": wp.name,
            "eta": None if wp.eta is None else format_utc(wp.eta),
            "leg_km": wp.leg_km,
            "leg_speed_kn": wp.speed_kn,
            "rio": wp.rio,
        }
        if wp.extra:
            props["extra"] = wp.extra
        features.append(
            {"type": "Feature", "geometry": {"type": "Point", "coordinates": [wp.lng, wp.lat]}, "properties": props}
        )
    doc = {"type": "FeatureCollection", "name": route.name, "features": features}
    return (json.dumps(doc, allow_nan=False, default=str, ensure_ascii=False) + "\n").encode("utf-8")


def _position(pos: Any, where: str) -> tuple[float, float]:
    """(lat, lng) of a GeoJSON position ``[lng, lat, ...]``."""
    ok = isinstance(pos, list) and len(pos) >= 2 and all(isinstance(v, int | float) for v in pos[:2])
    if not ok or isinstance(pos[0], bool) or isinstance(pos[1], bool):
        msg = f"{where}: position {json.dumps(pos)[:60]} is not [lon, lat] numbers; write positions as [lon, lat]"
        raise InvalidInputError(msg)
    lng, lat = float(pos[0]), float(pos[1])
    if abs(lat) > 90.0:
        msg = f"{where}: lat={lat:g} is outside [-90, 90]; GeoJSON positions are [lon, lat], check the order"
        raise InvalidInputError(msg)
    return lat, lng


def _join_parts(parts: list[Any], where: str) -> list[tuple[float, float]]:
    """Vertices of MultiLineString parts joined, dropping shared ends and ±180° cut points."""
    out: list[tuple[float, float]] = []
    for part in parts:
        if not isinstance(part, list):
            msg = f"{where}: a MultiLineString part is not a list of positions; fix the coordinates array"
            raise InvalidInputError(msg)
        pts = [_position(p, where) for p in part]
        if out and pts:
            (la0, lo0), (la1, lo1) = out[-1], pts[0]
            if abs(lo0) == 180.0 and abs(lo1) == 180.0 and la0 == la1:
                out.pop()  # both ends of an antimeridian cut: not waypoints
                pts = pts[1:]
            elif la0 == la1 and (lo0 - lo1) % 360.0 == 0.0:
                pts = pts[1:]
        out.extend(pts)
    return out


def _props_waypoint(lat: float, lng: float, props: Mapping[str, Any], k: int, label: str) -> Waypoint:
    name = props.get("name")
    name = f"WP{k + 1}" if name is None else str(name)
    where = f"{label}, waypoint {name!r}"

    def num(key: str) -> float | None:
        v = props.get(key)
        if v is None or v == "":
            return None
        return finite_number(v, key, where)

    eta = props.get("eta")
    extra = {key: v for key, v in props.items() if key not in _POINT_KEYS}
    if isinstance(props.get("extra"), Mapping):
        extra.update(props["extra"])
    speed = num("leg_speed_kn")
    return Waypoint(
        name,
        lat,
        lng,
        eta=parse_utc(str(eta), "eta", where) if eta not in (None, "") else None,
        speed_kn=speed if speed is not None else num("speed_kn"),
        leg_km=num("leg_km"),
        rio=num("rio"),
        extra=extra,
    )


def parse_geojson(data: bytes, default_name: str) -> PlannedRoute:
    """A route from GeoJSON content: waypoint Points, else the first line, else all Points in order."""
    text = decode_text(data, "GeoJSON")
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        msg = f"not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg}); the file is damaged or not GeoJSON"
        raise InvalidInputError(msg) from None
    kind = doc.get("type") if isinstance(doc, dict) else None
    if kind == "FeatureCollection":
        features = doc.get("features")
    elif kind == "Feature":
        features = [doc]
    elif kind in {"LineString", "MultiLineString", "Point"}:
        features = [{"type": "Feature", "geometry": doc, "properties": {}}]
    else:
        msg = f"top-level type is {kind!r}; a GeoJSON route is a FeatureCollection, a Feature or a LineString"
        raise InvalidInputError(msg)
    if not isinstance(features, list) or not all(isinstance(f, dict) for f in features):
        msg = "'features' is not a list of Feature objects; fix the FeatureCollection"
        raise InvalidInputError(msg)

    def geom(f: dict[str, Any]) -> dict[str, Any]:
        g = f.get("geometry")
        return g if isinstance(g, dict) else {}

    def props(f: dict[str, Any]) -> dict[str, Any]:
        p = f.get("properties")
        return p if isinstance(p, dict) else {}

    points = [(i, f) for i, f in enumerate(features) if geom(f).get("type") == "Point"]
    lines = [(i, f) for i, f in enumerate(features) if geom(f).get("type") in {"LineString", "MultiLineString"}]
    marked = [(i, f) for i, f in points if props(f).get("kind") == "waypoint"]
    if marked and all(isinstance(props(f).get("index"), int) for _, f in marked):
        marked.sort(key=lambda item: props(item[1])["index"])
    route_props = props(lines[0][1]) if lines else {}
    wps: list[Waypoint] = []
    if marked or (points and not lines):
        for k, (i, f) in enumerate(marked or points):
            lat, lng = _position(geom(f).get("coordinates"), f"feature {i}")
            wps.append(_props_waypoint(lat, lng, props(f), k, f"feature {i}"))
    elif lines:
        i, f = lines[0]
        g = geom(f)
        coords = g.get("coordinates")
        if not isinstance(coords, list):
            msg = f"feature {i}: {g.get('type')} has no coordinates array; fix the geometry"
            raise InvalidInputError(msg)
        where = f"feature {i}"
        verts = [_position(p, where) for p in coords] if g["type"] == "LineString" else _join_parts(coords, where)
        wps = [_props_waypoint(lat, lng, {}, k, where) for k, (lat, lng) in enumerate(verts)]
    else:
        msg = "has no LineString, MultiLineString or Point features; a route needs a line or waypoint points"
        raise InvalidInputError(msg)
    name = route_props.get("name") or (doc.get("name") if kind == "FeatureCollection" else None) or default_name
    vessel = route_props.get("vessel_name")
    meta = {k: v for k, v in route_props.items() if k not in _ROUTE_KEYS}
    if isinstance(route_props.get("meta"), Mapping):
        meta.update(route_props["meta"])
    return PlannedRoute(str(name), None if vessel is None else str(vessel), tuple(wps), meta)
