"""XML helpers shared by the RTZ and GPX modules: parsing, writing and this project's extension elements."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from collections.abc import Callable, Collection, Mapping
from typing import Any, NamedTuple

from arctic_core.errors import InvalidInputError
from arctic_core.io.waypoints import EXT_NAMESPACE, EXT_PREFIX, Waypoint, format_decimal, parse_number, required_number

__all__ = [
    "Leg",
    "add_leg_data",
    "add_properties",
    "ext",
    "parse_root",
    "parse_xml",
    "position",
    "read_leg",
    "read_position",
    "read_properties",
    "split_tag",
    "xml_bytes",
]


def split_tag(tag: str) -> tuple[str, str]:
    """(namespace, local name) of an ElementTree tag such as ``{ns}route``."""
    if tag.startswith("{"):
        ns, _, local = tag[1:].partition("}")
        return ns, local
    return "", tag


def parse_xml(data: bytes, kind: str) -> ET.Element:
    """The root element of an XML document, or a one-line InvalidInputError for non-XML or malformed XML."""
    head = data.lstrip(b"\xef\xbb\xbf \t\r\n")
    if not head.startswith(b"<"):
        msg = f"not XML (it starts with {head[:16]!r}); {kind} files are XML text beginning with '<'"
        raise InvalidInputError(msg)
    if b"<!ENTITY" in data:
        msg = f"the XML declares entities (<!ENTITY ...>), which {kind} files never use; remove the DOCTYPE block"
        raise InvalidInputError(msg)
    try:
        return ET.fromstring(data)
    except ET.ParseError as exc:
        line, col = getattr(exc, "position", (0, 0))
        reason = str(exc).split(":")[0]
        msg = f"malformed XML at line {line}, column {col + 1} ({reason}); the file is damaged or not {kind}"
        raise InvalidInputError(msg) from None


def parse_root(
    data: bytes, kind: str, tag: str, namespaces: Collection[str], *, this_is: str, valid: str
) -> tuple[ET.Element, str]:
    """The root element of a ``kind`` document and its namespace, checked to be ``<tag>`` in ``namespaces``.

    ``this_is`` names the file kind in the error for another root element ("this is not
    {this_is}"); ``valid`` says what a valid root carries in the error for another namespace,
    e.g. ``'a GPX 1.1 file has xmlns="..."'``.
    """
    root = parse_xml(data, kind)
    ns, local = split_tag(root.tag)
    if local != tag:
        msg = f"root element is <{local}>, not <{tag}>; this is not {this_is}"
        raise InvalidInputError(msg)
    if ns not in namespaces:
        shown = f"namespace {ns!r}" if ns else "no namespace"
        msg = f"the <{tag}> element has {shown}; {valid}"
        raise InvalidInputError(msg)
    return root, ns


def xml_bytes(root: ET.Element, default_namespace: str) -> bytes:
    """UTF-8 document with an XML declaration, indented, ``default_namespace`` unprefixed."""
    # ElementTree's own default_namespace option rejects unprefixed attributes, so the default
    # namespace is declared by hand and its tags are written unqualified.
    ET.register_namespace(EXT_PREFIX, EXT_NAMESPACE)
    prefix = f"{{{default_namespace}}}"
    for el in root.iter():
        if el.tag.startswith(prefix):
            el.tag = el.tag[len(prefix) :]
    attrs = dict(root.attrib)
    root.attrib.clear()
    root.set("xmlns", default_namespace)
    root.attrib.update(attrs)
    ET.indent(root, space="  ")
    body = ET.tostring(root, encoding="unicode")
    return ('<?xml version="1.0" encoding="UTF-8"?>\n' + body + "\n").encode("utf-8")


def ext(local: str) -> str:
    """Tag of one of this project's extension elements."""
    return f"{{{EXT_NAMESPACE}}}{local}"


def add_properties(parent: ET.Element, items: Mapping[str, Any]) -> None:
    """Append ``<arctic:property key=.. value=..>`` children, values as JSON text."""
    for key, value in items.items():
        ET.SubElement(parent, ext("property"), {"key": key, "value": json.dumps(value, default=str)})


def read_properties(parent: ET.Element | None) -> dict[str, Any]:
    """The ``arctic:property`` children of ``parent`` (values parsed as JSON, else kept as text)."""
    out: dict[str, Any] = {}
    if parent is None:
        return out
    for el in parent.iter(ext("property")):
        key, value = el.get("key"), el.get("value", "")
        if key is None:
            continue
        try:
            out[key] = json.loads(value)
        except ValueError:
            out[key] = value
    return out


def position(wp: Waypoint) -> dict[str, str]:
    """The ``lat``/``lon`` attributes of a waypoint (decimal degrees, 9 decimals), as RTZ and GPX write them."""
    return {"lat": format_decimal(wp.lat, 9), "lon": format_decimal(wp.lng, 9)}


def read_position(el: ET.Element, label: str) -> tuple[float, float]:
    """(lat, lng) from the required ``lat``/``lon`` attributes of ``el``."""
    return required_number(el.get("lat"), "lat", label), required_number(el.get("lon"), "lon", label)


_LEG_ATTRS = (("speed_kn", "speedKn"), ("leg_km", "lengthKm"), ("rio", "rio"))
"""Waypoint field -> attribute of the ``arctic:leg`` element, in the order written (speed first)."""


def _leg_attrs(speed: bool) -> tuple[tuple[str, str], ...]:
    return _LEG_ATTRS if speed else _LEG_ATTRS[1:]


class Leg(NamedTuple):
    """Leg data read from an ``arctic:leg`` element (None where absent)."""

    speed_kn: float | None
    leg_km: float | None
    rio: float | None


def add_leg_data(make_holder: Callable[[], ET.Element], wp: Waypoint, *, speed: bool) -> None:
    """Write ``wp``'s leg data as an ``arctic:leg`` element, then its extra properties.

    They go into the element ``make_holder()`` returns, which is called only when there is
    something to write. ``speed=False`` leaves the speed out, for a format with its own place
    for it (RTZ ``leg``).
    """
    values = ((attr, getattr(wp, field)) for field, attr in _leg_attrs(speed))
    leg = {attr: format_decimal(value, 6) for attr, value in values if value is not None}
    if leg or wp.extra:
        holder = make_holder()
        if leg:
            ET.SubElement(holder, ext("leg"), leg)
        add_properties(holder, wp.extra)


def read_leg(parent: ET.Element | None, label: str, *, speed: bool) -> Leg:
    """The leg data of the first ``arctic:leg`` element below ``parent`` (speed only with ``speed``)."""
    mine = None if parent is None else parent.find(f".//{ext('leg')}")
    attrs = {} if mine is None else mine.attrib
    values = {field: parse_number(attrs.get(attr), attr, label) for field, attr in _leg_attrs(speed)}
    return Leg(values.get("speed_kn"), values["leg_km"], values["rio"])
