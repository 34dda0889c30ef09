"""XML helpers shared by the RTZ and GPX modules: parsing, writing and this project's extension elements."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from typing import Any

from arctic_core.errors import InvalidInputError
from arctic_core.io.waypoints import EXT_NAMESPACE, EXT_PREFIX

__all__ = ["add_properties", "ext", "parse_xml", "read_properties", "split_tag", "xml_bytes"]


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
