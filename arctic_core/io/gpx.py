"""GPX route files: GPX 1.1 ``rte``/``rtept`` writer; reader for GPX 1.0/1.1 routes, tracks and waypoint lists."""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET

from arctic_core.io.route_xml import (
    add_leg_data,
    add_properties,
    ext,
    parse_root,
    position,
    read_leg,
    read_position,
    read_properties,
    xml_bytes,
)
from arctic_core.io.waypoints import MANUFACTURER, PlannedRoute, Waypoint, format_utc, parse_utc

__all__ = ["GPX_NAMESPACE", "gpx_bytes", "parse_gpx"]

GPX_NAMESPACE = "http://www.topografix.com/GPX/1/1"
"""Namespace of the GPX 1.1 files this module writes."""

READ_NAMESPACES = (GPX_NAMESPACE, "http://www.topografix.com/GPX/1/0")


def _q(local: str, ns: str = GPX_NAMESPACE) -> str:
    return f"{{{ns}}}{local}"


def gpx_bytes(route: PlannedRoute) -> bytes:
    """GPX 1.1 document with one ``rte`` of ``rtept`` (``time`` = ETA when known, then ``name``).

    Leg speed, length and RIO (of the leg arriving at the point) and extra properties go in each
    point's ``extensions``; the vessel name and route meta in the route's ``extensions``.

    Parameters
    ----------
    route : PlannedRoute
        The route; each waypoint becomes one ``rtept``.

    Returns
    -------
    bytes
        UTF-8 XML with a declaration, GPX 1.1 as the default namespace.
    """
    root = ET.Element(_q("gpx"), {"version": "1.1", "creator": MANUFACTURER})
    ET.SubElement(ET.SubElement(root, _q("metadata")), _q("name")).text = route.name
    rte = ET.SubElement(root, _q("rte"))
    ET.SubElement(rte, _q("name")).text = route.name
    if route.vessel_name or route.meta:
        holder = ET.SubElement(rte, _q("extensions"))
        if route.vessel_name:
            ET.SubElement(holder, ext("route"), {"vesselName": route.vessel_name})
        add_properties(holder, route.meta)
    for wp in route.waypoints:
        pt = ET.SubElement(rte, _q("rtept"), position(wp))
        if wp.eta is not None:
            ET.SubElement(pt, _q("time")).text = format_utc(wp.eta)
        ET.SubElement(pt, _q("name")).text = wp.name
        add_leg_data(functools.partial(ET.SubElement, pt, _q("extensions")), wp, speed=True)
    return xml_bytes(root, GPX_NAMESPACE)


def _text(el: ET.Element, local: str, ns: str) -> str | None:
    child = el.find(_q(local, ns))
    if child is None or child.text is None:
        return None
    return child.text.strip() or None


def _point(el: ET.Element, k: int, ns: str) -> Waypoint:
    name = _text(el, "name", ns) or f"WP{k + 1}"
    label = f"point {k + 1} ({name!r})"
    lat, lng = read_position(el, label)
    when = _text(el, "time", ns)
    eta = parse_utc(when, "time", label) if when else None
    leg = read_leg(el, label, speed=True)
    return Waypoint(name, lat, lng, eta=eta, speed_kn=leg.speed_kn, leg_km=leg.leg_km, rio=leg.rio,
                    extra=read_properties(el))


def parse_gpx(data: bytes, default_name: str) -> PlannedRoute:
    """A PlannedRoute from GPX 1.0/1.1: the first route, else the first track, else the waypoints.

    Parameters
    ----------
    data : bytes
        GPX XML.
    default_name : str
        Route name when the file names none.

    Returns
    -------
    PlannedRoute
        The route (a track's segments are joined in order).

    Raises
    ------
    InvalidInputError
        For malformed XML, a root that is not a GPX ``gpx``, bad or out-of-range coordinates or
        fewer than two points.
    """
    root, ns = parse_root(data, "GPX", "gpx", READ_NAMESPACES, this_is="a GPX file",
                          valid=f'a GPX 1.1 file has xmlns="{GPX_NAMESPACE}"')
    vessel: str | None = None
    meta: dict[str, object] = {}
    rte = next((r for r in root.findall(_q("rte", ns)) if r.find(_q("rtept", ns)) is not None), None)
    trk = root.find(_q("trk", ns))
    if rte is not None:
        name = _text(rte, "name", ns)
        points = rte.findall(_q("rtept", ns))
        holder = rte.find(_q("extensions", ns))
        if holder is not None:
            mine = holder.find(ext("route"))
            vessel = None if mine is None else mine.get("vesselName")
            meta = read_properties(holder)
    elif trk is not None and trk.find(f"{_q('trkseg', ns)}/{_q('trkpt', ns)}") is not None:
        name = _text(trk, "name", ns)
        points = [pt for seg in trk.findall(_q("trkseg", ns)) for pt in seg.findall(_q("trkpt", ns))]
    else:
        name = None
        points = root.findall(_q("wpt", ns))
    if name is None:
        metadata = root.find(_q("metadata", ns))
        name = _text(metadata, "name", ns) if metadata is not None else _text(root, "name", ns)
    wps = tuple(_point(el, k, ns) for k, el in enumerate(points))
    return PlannedRoute(name or default_name, vessel, wps, meta)
