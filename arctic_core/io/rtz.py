"""RTZ route files (IEC 61174 Annex S route exchange format): RTZ 1.1 writer, RTZ 1.0-1.2 reader, XSD check."""

from __future__ import annotations

import functools
import importlib.resources
import os
import xml.etree.ElementTree as ET
from typing import Any

from arctic_core.errors import InvalidInputError
from arctic_core.io.route_xml import (
    add_leg_data,
    add_properties,
    parse_root,
    position,
    read_leg,
    read_position,
    read_properties,
    xml_bytes,
)
from arctic_core.io.waypoints import (
    EXT_NAMESPACE,
    MANUFACTURER,
    PlannedRoute,
    Waypoint,
    format_decimal,
    format_utc,
    parse_number,
    parse_utc,
    read_bytes,
)

__all__ = ["GEOMETRY_TYPE", "RTZ_NAMESPACE", "parse_rtz", "rtz_bytes", "validate_rtz"]

RTZ_NAMESPACE = "http://www.cirm.org/RTZ/1/1"
"""Namespace of the RTZ 1.1 files this module writes."""

READ_NAMESPACES: dict[str, str] = {
    "http://www.cirm.org/RTZ/1/0": "1.0",
    RTZ_NAMESPACE: "1.1",
    "http://www.cirm.org/RTZ/1/2": "1.2",
}
"""RTZ versions the reader accepts: their route/waypoint/leg/schedule structure is the same."""

GEOMETRY_TYPE = "Orthodrome"
"""Our legs are great circles (RTZ ``Loxodrome`` would be rhumb lines)."""

_SCHEMA_PARTS = ("assets", "schema", "rtz_1_1.xsd")


def _q(local: str, ns: str = RTZ_NAMESPACE) -> str:
    return f"{{{ns}}}{local}"


def _extension(parent: ET.Element, name: str) -> ET.Element:
    """An RTZ ``extensions/extension`` of this project under ``parent`` (created on first use)."""
    holder = parent.find(_q("extensions"))
    if holder is None:
        holder = ET.SubElement(parent, _q("extensions"))
    return ET.SubElement(holder, _q("extension"), {"manufacturer": MANUFACTURER, "name": name, "version": "1"})


def rtz_bytes(route: PlannedRoute) -> bytes:
    """RTZ 1.1 document of ``route``.

    Each waypoint gets ``id`` 1..n, its name and ``position``; waypoints after the first get a
    ``leg`` (the leg arriving at them, as RTZ defines it) with ``geometryType="Orthodrome"`` and,
    when the speed is known, ``speedMin = speedMax`` = the planned speed in knots. Leg length and RIO
    go in a project ``extension``. ETAs go in one ``schedule`` as ``calculated`` schedule elements
    (the first waypoint's time also as ``etd``). ``meta["xtd_nm"]`` sets port/starboard XTD on
    ``defaultWaypoint``.

    Parameters
    ----------
    route : PlannedRoute
        The route; ``vessel_name`` and ``meta`` go in ``routeInfo``.

    Returns
    -------
    bytes
        UTF-8 XML with a declaration, RTZ 1.1 as the default namespace.
    """
    root = ET.Element(_q("route"), {"version": "1.1"})
    info_attrs = {"routeName": route.name}
    if route.vessel_name:
        info_attrs["vesselName"] = route.vessel_name
    info = ET.SubElement(root, _q("routeInfo"), info_attrs)
    if route.meta:
        add_properties(_extension(info, "routeMeta"), route.meta)
    wps_el = ET.SubElement(root, _q("waypoints"))
    default_leg = {"geometryType": GEOMETRY_TYPE}
    xtd = route.meta.get("xtd_nm")
    if isinstance(xtd, int | float) and not isinstance(xtd, bool) and xtd >= 0:
        default_leg["portsideXTD"] = default_leg["starboardXTD"] = format_decimal(float(xtd), 6)
    ET.SubElement(ET.SubElement(wps_el, _q("defaultWaypoint")), _q("leg"), default_leg)
    for i, wp in enumerate(route.waypoints):
        el = ET.SubElement(wps_el, _q("waypoint"), {"id": str(i + 1), "name": wp.name})
        ET.SubElement(el, _q("position"), position(wp))
        if i > 0 or wp.speed_kn is not None:
            leg = {"geometryType": GEOMETRY_TYPE}
            if wp.speed_kn is not None:
                leg["speedMin"] = leg["speedMax"] = format_decimal(wp.speed_kn, 6)
            ET.SubElement(el, _q("leg"), leg)
        add_leg_data(functools.partial(_extension, el, "legData"), wp, speed=False)
    timed = [(i, wp) for i, wp in enumerate(route.waypoints) if wp.eta is not None]
    if timed:
        sched = ET.SubElement(ET.SubElement(root, _q("schedules")), _q("schedule"), {"id": "1", "name": "Planned"})
        calc = ET.SubElement(sched, _q("calculated"))
        for i, wp in timed:
            attrs = {"waypointId": str(i + 1), "eta": format_utc(wp.eta)}  # type: ignore[arg-type]
            if i == 0:
                attrs["etd"] = attrs["eta"]
            ET.SubElement(calc, _q("scheduleElement"), attrs)
    return xml_bytes(root, RTZ_NAMESPACE)


def _schedule(root: ET.Element, ns: str) -> dict[str, tuple[str | None, str | None]]:
    """waypointId -> (time, speed) of the first schedule (its calculated list, else its manual one)."""
    sched = root.find(f"{_q('schedules', ns)}/{_q('schedule', ns)}")
    if sched is None:
        return {}
    part = sched.find(_q("calculated", ns))
    if part is None:
        part = sched.find(_q("manual", ns))
    if part is None:
        return {}
    out: dict[str, tuple[str | None, str | None]] = {}
    for el in part.iter(_q("scheduleElement", ns)):
        wid = (el.get("waypointId") or "").strip()
        out[wid] = (el.get("eta") or el.get("etd"), el.get("speed"))
    return out


def _leg_speed(leg: ET.Element | None, label: str) -> float | None:
    """Planned leg speed from ``speedMin``/``speedMax`` (their mean when both are given), knots."""
    if leg is None:
        return None
    lo = parse_number(leg.get("speedMin"), "speedMin", label)
    hi = parse_number(leg.get("speedMax"), "speedMax", label)
    if lo is not None and hi is not None:
        return (lo + hi) / 2.0
    return hi if hi is not None else lo


def parse_rtz(data: bytes, default_name: str) -> PlannedRoute:
    """A PlannedRoute from RTZ 1.0, 1.1 or 1.2 content.

    Leg speed comes from the waypoint's ``leg`` (``speedMin``/``speedMax``), else from its schedule
    element's ``speed``, else from ``defaultWaypoint``; ETAs from the first schedule (``calculated``,
    else ``manual``; ``eta``, else ``etd``). Messages carry no file name: the caller adds it.

    Parameters
    ----------
    data : bytes
        RTZ XML.
    default_name : str
        Route name when ``routeInfo`` has none.

    Returns
    -------
    PlannedRoute
        The route.

    Raises
    ------
    InvalidInputError
        For malformed XML, a root that is not an RTZ ``route``, missing positions, bad numbers,
        out-of-range coordinates or fewer than two waypoints.
    """
    root, ns = parse_root(data, "RTZ", "route", READ_NAMESPACES, this_is="an RTZ route file",
                          valid=f'an RTZ 1.1 route has xmlns="{RTZ_NAMESPACE}"')
    info = root.find(_q("routeInfo", ns))
    info_attrs: dict[str, str] = {} if info is None else dict(info.attrib)
    wps_el = root.find(_q("waypoints", ns))
    if wps_el is None:
        msg = "has no <waypoints> element; an RTZ route lists its waypoints in <waypoints>"
        raise InvalidInputError(msg)
    default_leg = wps_el.find(f"{_q('defaultWaypoint', ns)}/{_q('leg', ns)}")
    schedule = _schedule(root, ns)
    wps: list[Waypoint] = []
    for k, el in enumerate(wps_el.findall(_q("waypoint", ns))):
        wid = (el.get("id") or "").strip()
        name = el.get("name") or f"WP{wid or k + 1}"
        label = f"waypoint {k + 1} ({name!r})"
        pos = el.find(_q("position", ns))
        if pos is None:
            msg = f"{label} has no <position>; every RTZ waypoint needs <position lat=.. lon=..>"
            raise InvalidInputError(msg)
        lat, lng = read_position(pos, label)
        when, sched_speed = schedule.get(wid, (None, None))
        speed = _leg_speed(el.find(_q("leg", ns)), label)
        if speed is None:
            speed = parse_number(sched_speed, "schedule speed", label)
        if speed is None and k > 0:
            speed = _leg_speed(default_leg, "defaultWaypoint")
        eta = parse_utc(when, "eta", label) if when else None
        extensions = el.find(_q("extensions", ns))
        leg = read_leg(extensions, label, speed=False)
        wps.append(Waypoint(name, lat, lng, eta=eta, speed_kn=speed, leg_km=leg.leg_km, rio=leg.rio,
                            extra=read_properties(extensions)))
    meta = read_properties(info.find(_q("extensions", ns)) if info is not None else None)
    return PlannedRoute(info_attrs.get("routeName") or default_name, info_attrs.get("vesselName"), tuple(wps), meta)


@functools.cache
def _schema() -> Any:
    """The compiled project RTZ 1.1 schema (lxml.etree.XMLSchema), loaded once."""
    etree = _lxml()
    xsd = importlib.resources.files("arctic_core").joinpath(*_SCHEMA_PARTS).read_bytes()
    return etree.XMLSchema(etree.fromstring(xsd, _parser(etree)))


def _lxml() -> Any:
    try:
        from lxml import etree
    except ImportError as exc:
        msg = "validate_rtz needs the lxml package, which is not installed; install it with `pip install lxml`"
        raise ImportError(msg) from exc
    return etree


def _parser(etree: Any) -> Any:
    """An lxml parser that never loads DTDs, resolves entities or touches the network."""
    return etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False)


def validate_rtz(path_or_bytes: str | os.PathLike[str] | bytes) -> None:
    """Validate RTZ content against ``arctic_core/assets/schema/rtz_1_1.xsd``.

    That schema is the project's own description of the RTZ 1.1 subset it writes (stricter than
    the full standard: attributes it does not know are errors), so this checks files we produce or
    files meant to be as plain.

    Parameters
    ----------
    path_or_bytes : str, os.PathLike or bytes
        A file path, or the document itself as bytes.

    Raises
    ------
    InvalidInputError
        When the file is missing, empty, malformed XML or not valid; the message gives the first
        schema error with its line number.
    ImportError
        When lxml is not installed.
    """
    if isinstance(path_or_bytes, bytes | bytearray | memoryview):
        data, source = bytes(path_or_bytes), "<RTZ data>"
    else:
        data, source = read_bytes(path_or_bytes), str(path_or_bytes)
    if not data.strip():
        msg = f"{source}: the file is empty; export the route again"
        raise InvalidInputError(msg)
    etree = _lxml()
    try:
        doc = etree.fromstring(data, _parser(etree))
    except etree.XMLSyntaxError as exc:
        msg = f"{source}: malformed XML ({exc}); the file is damaged or not RTZ"
        raise InvalidInputError(msg) from None
    schema = _schema()
    if schema.validate(doc):
        return
    first = next(iter(schema.error_log))
    text = (
        str(first.message)
        .replace(f"{{{RTZ_NAMESPACE}}}", "")
        .replace(f"{{{EXT_NAMESPACE}}}", "arctic:")
        .strip()
        .rstrip(".")
    )
    msg = f"{source}: not valid RTZ 1.1 (line {first.line}: {text}); fix that element or export the route again"
    raise InvalidInputError(msg)
