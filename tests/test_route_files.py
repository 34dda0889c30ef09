"""Route exchange files: RTZ/GPX/CSV/GeoJSON round trips, the RTZ 1.1 schema, bad files and atomic writes."""

from __future__ import annotations

import importlib.resources
import json
import os
import xml.etree.ElementTree as ET
from collections.abc import Callable
from datetime import UTC, datetime, timedelta, timezone
from pathlib import Path

import pytest

from arctic_core.errors import InvalidInputError
from arctic_core.io import atomic, route_files
from arctic_core.io.route_files import (
    CSV_COLUMNS,
    FORMATS,
    PlannedRoute,
    Waypoint,
    build_planned_route,
    parse_route,
    read_route,
    route_to_bytes,
    validate_rtz,
    write_route,
)

RTZ_NS = "http://www.cirm.org/RTZ/1/1"
T0 = datetime(2025, 7, 1, 6, 0, tzinfo=UTC)


def sample_route(lng: tuple[float, ...] = (33.05, 40.5, 60.25, 100.125)) -> PlannedRoute:
    """Four waypoints with awkward names, ETAs, speeds, leg lengths and RIO on the legs."""
    names = ("Murmansk pilot", 'Kara Gate, "north" & <east>', "WP 3", "Vilkitsky Ø")
    lats = (69.25, 70.5, 73.75, 77.6)
    wps = [Waypoint(names[0], lats[0], lng[0], eta=T0, extra={"note": "departure"})]
    for i in range(1, len(lats)):
        wps.append(
            Waypoint(
                names[i],
                lats[i],
                lng[i],
                eta=T0 + timedelta(hours=20 * i, minutes=7 * i),
                speed_kn=10.0 + i / 4,
                leg_km=300.0 + i / 3,
                rio=-0.5 * i,
            )
        )
    return PlannedRoute("NSR summer", "Ice Bird", tuple(wps), {"solver": "exact", "xtd_nm": 0.5})


def assert_same_waypoints(got: PlannedRoute, want: PlannedRoute) -> None:
    assert [w.name for w in got.waypoints] == [w.name for w in want.waypoints]
    for g, w in zip(got.waypoints, want.waypoints, strict=True):
        assert g.lat == pytest.approx(w.lat, abs=1e-6)
        assert g.lng == pytest.approx(w.lng, abs=1e-6)
        assert -180.0 <= g.lng < 180.0
        assert g.eta == w.eta
        for attr in ("speed_kn", "leg_km", "rio"):
            expected = getattr(w, attr)
            assert getattr(g, attr) == (None if expected is None else pytest.approx(expected, abs=1e-6)), attr


# ---------------------------------------------------------------------------------------------------- round trips


@pytest.mark.parametrize("fmt", FORMATS)
def test_round_trip_each_format(tmp_path: Path, fmt: str) -> None:
    route = sample_route()
    path = write_route(route, tmp_path / f"passage.{fmt}")
    got = read_route(path)
    assert_same_waypoints(got, route)
    assert path.read_bytes() == route_to_bytes(route, fmt)
    if fmt == "csv":
        assert got.name == "passage"  # CSV has no route name: the file stem
    else:
        assert (got.name, got.vessel_name) == (route.name, route.vessel_name)
        assert got.meta == route.meta
        assert got.waypoints[0].extra == {"note": "departure"}


@pytest.mark.parametrize("fmt", FORMATS)
def test_antimeridian_route_round_trips(tmp_path: Path, fmt: str) -> None:
    route = sample_route(lng=(178.0, 179.5, -179.5, -178.25))
    got = read_route(write_route(route, tmp_path / f"bering.{fmt}"))
    assert_same_waypoints(got, route)
    assert [w.lng for w in got.waypoints] == pytest.approx([178.0, 179.5, -179.5, -178.25], abs=1e-9)


def test_geojson_cuts_the_line_at_the_antimeridian_but_keeps_the_waypoints() -> None:
    doc = json.loads(route_to_bytes(sample_route(lng=(178.0, 179.5, -179.5, -178.25)), "geojson"))
    line = doc["features"][0]
    assert line["geometry"]["type"] == "MultiLineString"
    assert [p[-1][0] for p in line["geometry"]["coordinates"][:-1]] == [180.0]
    points = [f for f in doc["features"] if f["geometry"]["type"] == "Point"]
    assert [p["geometry"]["coordinates"][0] for p in points] == [178.0, 179.5, -179.5, -178.25]


def test_route_to_bytes_accepts_a_dot_and_any_case() -> None:
    route = sample_route()
    assert route_to_bytes(route, ".RTZ") == route_to_bytes(route, "rtz")
    assert route_files.MEDIA_TYPES.keys() == set(FORMATS)


def test_csv_header_is_exactly_the_documented_columns() -> None:
    first = route_to_bytes(sample_route(), "csv").decode().splitlines()[0]
    assert tuple(first.split(",")) == CSV_COLUMNS == ("waypoint", "lat", "lon", "eta", "leg_km", "leg_speed_kn", "rio")


def test_build_planned_route_puts_leg_data_on_the_arriving_waypoint() -> None:
    route = build_planned_route([70.0, 70.0, 71.0], [179.5, -179.5, -179.5], name="r", departure=T0, speed_kn=10.0)
    first, second, third = route.waypoints
    assert (first.leg_km, first.speed_kn, first.eta) == (None, None, T0)
    assert second.leg_km == pytest.approx(38.03, abs=0.05)  # 1° of longitude at 70°N, across ±180°
    assert third.leg_km == pytest.approx(111.19, abs=0.05)
    hours = second.leg_km / (10.0 * 1.852)
    assert abs((second.eta - T0).total_seconds() - 3600 * hours) <= 0.5


# ------------------------------------------------------------------------------------------------------------ RTZ


def test_rtz_structure_follows_rtz_1_1(tmp_path: Path) -> None:
    root = ET.fromstring(route_to_bytes(sample_route(), "rtz"))
    assert root.tag == f"{{{RTZ_NS}}}route"
    assert root.get("version") == "1.1"
    info = root.find(f"{{{RTZ_NS}}}routeInfo")
    assert info is not None
    assert (info.get("routeName"), info.get("vesselName")) == ("NSR summer", "Ice Bird")
    wps = root.findall(f"{{{RTZ_NS}}}waypoints/{{{RTZ_NS}}}waypoint")
    assert [w.get("id") for w in wps] == ["1", "2", "3", "4"]
    assert wps[0].find(f"{{{RTZ_NS}}}leg") is None  # no leg arrives at the first waypoint
    leg = wps[1].find(f"{{{RTZ_NS}}}leg")
    assert leg is not None
    assert leg.get("geometryType") == "Orthodrome"
    assert float(leg.get("speedMax", "nan")) == pytest.approx(10.25)
    elements = root.findall(f".//{{{RTZ_NS}}}calculated/{{{RTZ_NS}}}scheduleElement")
    assert [e.get("waypointId") for e in elements] == ["1", "2", "3", "4"]
    assert elements[1].get("eta") == "2025-07-02T02:07:00Z"


def test_rtz_validates_against_the_project_schema(tmp_path: Path) -> None:
    pytest.importorskip("lxml")
    path = write_route(sample_route(), tmp_path / "ok.rtz")
    validate_rtz(path)
    validate_rtz(str(path))
    validate_rtz(path.read_bytes())
    validate_rtz(route_to_bytes(sample_route(lng=(178.0, 179.5, -179.5, -178.25)), "rtz"))


def test_schema_file_is_package_data_and_says_whose_it_is() -> None:
    xsd = importlib.resources.files("arctic_core") / "assets" / "schema" / "rtz_1_1.xsd"
    text = xsd.read_text(encoding="utf-8")
    assert 'targetNamespace="http://www.cirm.org/RTZ/1/1"' in text
    assert "NOT the CIRM schema file" in text


def _rtz_with(old: str, new: str) -> bytes:
    text = route_to_bytes(sample_route(), "rtz").decode()
    assert old in text
    return text.replace(old, new, 1).encode()


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        ('<position lat="70.5" lon="40.5" />', "", r"Element 'leg'.*Expected is \( position \)"),
        ('lat="70.5"', 'lat="95"', r"'lat'.*95.*maximum"),
        ('lon="40.5"', 'lon="-180.5"', r"'lon'.*-180.5.*minimum"),
        ('version="1.1"', 'version="2.0"', r"'version'.*2.0"),
        ('routeName="NSR summer"', "", r"routeName.*required"),
        ('geometryType="Orthodrome"', 'geometryType="GreatCircle"', r"geometryType.*GreatCircle"),
        ('waypointId="2"', 'waypointId="9"', r"key-sequence \['9'\] of keyref"),
    ],
)
def test_broken_rtz_fails_validation(old: str, new: str, match: str) -> None:
    pytest.importorskip("lxml")
    with pytest.raises(InvalidInputError, match=r"^<RTZ data>: not valid RTZ 1\.1 \(line \d+: .*" + match):
        validate_rtz(_rtz_with(old, new))


def test_validate_rtz_reports_missing_empty_and_malformed_files(tmp_path: Path) -> None:
    pytest.importorskip("lxml")
    with pytest.raises(InvalidInputError, match=r"nope\.rtz: file not found"):
        validate_rtz(tmp_path / "nope.rtz")
    with pytest.raises(InvalidInputError, match="empty"):
        validate_rtz(b"  \n")
    with pytest.raises(InvalidInputError, match="malformed XML"):
        validate_rtz(b"<route><waypoints></route>")


def test_rtz_reader_accepts_rtz_1_0_and_schedule_speeds() -> None:
    doc = b"""<?xml version="1.0"?>
    <route xmlns="http://www.cirm.org/RTZ/1/0" version="1.0">
      <routeInfo routeName="From ECDIS"/>
      <waypoints>
        <defaultWaypoint><leg speedMax="11"/></defaultWaypoint>
        <waypoint id="10" name="A"><position lat="60.0" lon="5.0"/></waypoint>
        <waypoint id="11" name="B"><position lat="61.0" lon="6.0"/></waypoint>
        <waypoint id="12"><position lat="62.0" lon="180"/></waypoint>
      </waypoints>
      <schedules><schedule id="1"><manual>
        <scheduleElement waypointId="10" etd="2025-07-01T06:00:00+02:00"/>
        <scheduleElement waypointId="11" eta="2025-07-01T10:00:00" speed="9.5"/>
      </manual></schedule></schedules>
    </route>"""
    route = parse_route(doc, "rtz")
    assert route.name == "From ECDIS"
    a, b, c = route.waypoints
    assert (a.eta, b.eta, c.eta) == (datetime(2025, 7, 1, 4, 0, tzinfo=UTC), datetime(2025, 7, 1, 10, tzinfo=UTC), None)
    assert (a.speed_kn, b.speed_kn, c.speed_kn) == (None, 9.5, 11.0)
    assert (c.name, c.lng) == ("WP12", -180.0)


# ------------------------------------------------------------------------------------------------------------ GPX


def test_gpx_reader_takes_tracks_and_waypoint_lists() -> None:
    track = b"""<gpx xmlns="http://www.topografix.com/GPX/1/1" version="1.1" creator="x">
      <trk><name>Track</name>
        <trkseg><trkpt lat="70" lon="10"><time>2025-07-01T00:00:00Z</time></trkpt></trkseg>
        <trkseg><trkpt lat="71" lon="11"/><trkpt lat="72" lon="12"/></trkseg>
      </trk></gpx>"""
    route = parse_route(track, "gpx")
    assert route.name == "Track"
    assert [(w.name, w.lat) for w in route.waypoints] == [("WP1", 70.0), ("WP2", 71.0), ("WP3", 72.0)]
    assert route.waypoints[0].eta == datetime(2025, 7, 1, tzinfo=UTC)
    wpts = b"""<gpx xmlns="http://www.topografix.com/GPX/1/0" version="1.0">
      <wpt lat="70" lon="-10"><name>S</name></wpt><wpt lat="70.5" lon="-11"><name>G</name></wpt></gpx>"""
    route = parse_route(wpts, "gpx", default_name="fallback")
    assert (route.name, [w.name for w in route.waypoints]) == ("fallback", ["S", "G"])


def test_gpx_writes_time_before_name_as_gpx_1_1_orders_them() -> None:
    ns = "{http://www.topografix.com/GPX/1/1}"
    root = ET.fromstring(route_to_bytes(sample_route(), "gpx"))
    assert (root.tag, root.get("version")) == (f"{ns}gpx", "1.1")
    pt = root.find(f"{ns}rte/{ns}rtept")
    assert pt is not None
    assert [child.tag for child in pt][:2] == [f"{ns}time", f"{ns}name"]


# ----------------------------------------------------------------------------------------------- GeoJSON and CSV


def test_geojson_reader_takes_a_plain_linestring_and_joins_multilinestrings() -> None:
    line = {"type": "Feature", "properties": {"name": "L"}, "geometry": {"type": "LineString",
            "coordinates": [[10, 70], [11, 71], [190 - 360, 72]]}}  # fmt: skip
    route = parse_route(json.dumps(line).encode(), "geojson")
    assert route.name == "L"
    assert [(w.lat, w.lng) for w in route.waypoints] == [(70, 10), (71, 11), (72, -170)]
    cut = {"type": "MultiLineString", "coordinates": [[[179, 70], [180, 70.5]], [[-180, 70.5], [-179, 71], [-178, 72]]]}
    route = parse_route(json.dumps(cut).encode(), "geojson")
    assert [w.lng for w in route.waypoints] == [179, -179, -178]  # the cut points are not waypoints
    joined = {"type": "MultiLineString", "coordinates": [[[1, 70], [2, 70]], [[2, 70], [3, 70]]]}
    assert [w.lng for w in parse_route(json.dumps(joined).encode(), "geojson").waypoints] == [1, 2, 3]


def test_geojson_reader_takes_point_features_in_order() -> None:
    doc = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"name": "start", "eta": "2025-07-01T06:00:00Z"},
         "geometry": {"type": "Point", "coordinates": [20.0, 70.0]}},
        {"type": "Feature", "properties": {"title": "x", "speed_kn": 9},
         "geometry": {"type": "Point", "coordinates": [21.0, 71.0]}},
    ]}  # fmt: skip
    a, b = parse_route(json.dumps(doc).encode(), "geojson").waypoints
    assert (a.name, a.eta, b.name, b.speed_kn, b.extra) == ("start", T0, "WP2", 9.0, {"title": "x"})


def test_csv_reader_accepts_header_variants_and_semicolons() -> None:
    text = "Name;Latitude;LNG;time;speed\nA;70.5;-10.25;2025-07-01T06:00:00Z;\nB;71;-11;;12\n"
    a, b = parse_route(text.encode(), "csv").waypoints
    assert (a.name, a.lat, a.lng, a.eta, b.speed_kn) == ("A", 70.5, -10.25, T0, 12.0)
    bom = "\ufefflat,lon\n70,10\n71,11\n".encode()
    assert [w.name for w in parse_route(bom, "csv").waypoints] == ["WP1", "WP2"]


# ------------------------------------------------------------------------------------------------------ bad files


TWO = "waypoint,lat,lon\nA,70,10\nB,71,11\n"
RTZ_OPEN = b"<route xmlns='http://www.cirm.org/RTZ/1/1' version='1.1'><waypoints>"
GPX_OPEN = b"<gpx xmlns='http://www.topografix.com/GPX/1/1'>"
GOOD_RTZ = route_to_bytes(sample_route(), "rtz")
BAD_FILES = [
    ("rtz", b"this is not xml at all", r"bad\.rtz: not XML \(it starts with b'this is"),
    ("rtz", b"<route xmlns='http://www.cirm.org/RTZ/1/1'><waypoints>", r"bad\.rtz: malformed XML at line 1"),
    ("rtz", b"<gpx/>", r"root element is <gpx>, not <route>"),
    ("rtz", b"<route xmlns='http://example.com/rtz'/>", r"namespace 'http://example\.com/rtz'.*RTZ/1/1"),
    ("rtz", b"<route/>", r"no namespace; an RTZ 1\.1 route has xmlns="),
    ("rtz", GOOD_RTZ.replace(b'lat="73.75"', b'lat="95"'), r"waypoint 'WP 3': lat=95 is outside \[-90, 90\]"),
    ("rtz", GOOD_RTZ.replace(b'lon="40.5"', b'lon="200"'), r"lon=200 is outside \[-180, 180\]"),
    ("rtz", GOOD_RTZ.replace(b'lat="70.5"', b'lat="north"'), r"lat='north' is not a number"),
    ("rtz", RTZ_OPEN + b"<waypoint id='1'/></waypoints></route>", r"waypoint 1 \('WP1'\) has no <position>"),
    ("rtz", RTZ_OPEN + b"<waypoint id='1'><position lat='1' lon='2'/></waypoint></waypoints></route>", r"has 1 waypo"),
    ("rtz", b'<!DOCTYPE r [<!ENTITY a "aaaa">]><route>&a;</route>', r"declares entities"),
    ("gpx", b"\x89PNG\r\n", r"not XML"),
    ("gpx", GPX_OPEN + b"<rte><rtept lat='1' lon='2'/></rte></gpx>", r"bad\.gpx: route 'bad' has 1 waypoint\(s\)"),
    ("gpx", GPX_OPEN + b"<wpt lat='91' lon='2'/><wpt lat='1' lon='2'/></gpx>", r"lat=91 is outside"),
    ("gpx", GPX_OPEN + b"<wpt lon='2'/><wpt lat='1' lon='2'/></gpx>", r"point 1 \('WP1'\): lat is missing"),
    ("gpx", b"<gpx xmlns='http://www.topografix.com/GPX/1/0'></gpx>", r"has 0 waypoint\(s\)"),
    ("gpx", b"<route xmlns='http://www.cirm.org/RTZ/1/1'/>", r"root element is <route>, not <gpx>"),
    ("csv", b"\x00\x01\x02garbage\xff\xfe", r"bad\.csv: not UTF-8 text"),
    ("csv", b"hello world\nfoo bar\n", r"has no lat and lon columns; the first line must be waypoint,lat,lon"),
    ("csv", TWO.replace("70", "ninety").encode(), r"line 2, waypoint 'A': lat='ninety' is not a number"),
    ("csv", TWO.replace("70", "95").encode(), r"line 2: waypoint 'A': lat=95 is outside \[-90, 90\]"),
    ("csv", TWO.replace("A,70,10", "A,70").encode(), r"line 2 has 2 fields but the header has 3"),
    ("csv", b"lat,lon\n70,10\n", r"has 1 waypoint\(s\)"),
    ("csv", b"lat,lon\n70,nan\n71,11\n", r"lon=nan is not finite"),
    ("geojson", b"{not json", r"bad\.geojson: not valid JSON \(line 1"),
    ("geojson", b'{"type": "Polygon", "coordinates": []}', r"top-level type is 'Polygon'"),
    ("geojson", b'{"type": "LineString", "coordinates": [[10, 95], [11, 70]]}', r"lat=95.*\[lon, lat\]"),
    ("geojson", b'{"type": "LineString", "coordinates": [[10, 70]]}', r"has 1 waypoint\(s\)"),
    ("geojson", b'{"type": "LineString", "coordinates": [["a", 70], [1, 2]]}', r"is not \[lon, lat\] numbers"),
    ("geojson", b'{"type": "FeatureCollection", "features": []}', r"no LineString, MultiLineString or Point"),
]


@pytest.mark.parametrize(("ext", "content", "match"), BAD_FILES)
def test_bad_files_raise_one_clear_error(tmp_path: Path, ext: str, content: bytes, match: str) -> None:
    path = tmp_path / f"bad.{ext}"
    path.write_bytes(content)
    with pytest.raises(InvalidInputError, match=match) as info:
        read_route(path)
    assert str(info.value).startswith(str(path))
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("ext", FORMATS)
def test_empty_file(tmp_path: Path, ext: str) -> None:
    path = tmp_path / f"empty.{ext}"
    path.write_bytes(b" \n")
    with pytest.raises(InvalidInputError, match=r"empty\.\w+: the file is empty"):
        read_route(path)


def test_unknown_extension_and_missing_file(tmp_path: Path) -> None:
    supported = r"use one of \.rtz, \.gpx, \.csv, \.geojson"
    with pytest.raises(InvalidInputError, match=r"route\.kml: extension '\.kml' is not a route format; " + supported):
        read_route(tmp_path / "route.kml")
    with pytest.raises(InvalidInputError, match="no extension"):
        write_route(sample_route(), tmp_path / "route")
    with pytest.raises(InvalidInputError, match=r"unknown route format 'kml'; supported formats are \.rtz"):
        route_to_bytes(sample_route(), "kml")
    with pytest.raises(InvalidInputError, match=r"missing\.gpx: file not found"):
        read_route(tmp_path / "missing.gpx")
    (tmp_path / "folder.csv").mkdir()
    with pytest.raises(InvalidInputError, match=r"folder\.csv: is a directory"):
        read_route(tmp_path / "folder.csv")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"lat": 90.5}, r"waypoint 'x': lat=90.5 is outside \[-90, 90\]"),
        ({"lng": -180.01}, r"lon=-180.01 is outside \[-180, 180\]"),
        ({"lat": float("nan")}, "not finite"),
        ({"lat": "70"}, None),
        ({"lat": True}, "is not a number"),
        ({"eta": datetime(2025, 7, 1)}, "has no timezone"),
        ({"speed_kn": -1.0}, "speed_kn=-1 is negative"),
        ({"leg_km": float("inf")}, "not finite"),
    ],
)
def test_waypoint_validation(kwargs: dict[str, object], match: str | None) -> None:
    args: dict[str, object] = {"name": "x", "lat": 70.0, "lng": 10.0} | kwargs
    if match is None:
        assert Waypoint(**args).lat == 70.0  # type: ignore[arg-type]
    else:
        with pytest.raises(InvalidInputError, match=match):
            Waypoint(**args)  # type: ignore[arg-type]


def test_waypoint_normalises_longitude_and_time() -> None:
    wp = Waypoint("x", 70, 180, eta=datetime(2025, 7, 1, 8, tzinfo=timezone(timedelta(hours=2))))
    assert (wp.lng, wp.eta, wp.eta.tzinfo) == (-180.0, T0 + timedelta(hours=0), UTC)  # type: ignore[union-attr]
    assert hash(wp) == hash(Waypoint("x", 70, -180, eta=T0))


def test_route_needs_two_waypoints() -> None:
    with pytest.raises(InvalidInputError, match=r"route 'r' has 1 waypoint\(s\); a route needs at least 2"):
        PlannedRoute("r", None, (Waypoint("a", 1, 2),))
    with pytest.raises(InvalidInputError, match="is not a Waypoint"):
        PlannedRoute("r", None, (Waypoint("a", 1, 2), (3, 4)))  # type: ignore[arg-type]


# ------------------------------------------------------------------------------------------------- atomic writes


def _leftovers(directory: Path, keep: set[str]) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if p.name not in keep)


@pytest.mark.parametrize(
    ("name", "os_call", "error", "write", "match"),
    [
        ("route.rtz", "replace", OSError(28, "No space left on device"), lambda t: write_route(sample_route(), t),
         r"route\.rtz: cannot write the file \(No space left on device\)"),
        ("plan.csv", "fsync", OSError(5, "Input/output error"), lambda t: atomic.atomic_write_text(t, "new"),
         "Input/output error"),
    ],
    ids=["replace-fails", "fsync-fails"],
)
def test_failed_os_call_keeps_the_old_file_and_no_temp_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str, os_call: str, error: OSError,
    write: Callable[[Path], object], match: str,
) -> None:
    target = tmp_path / name
    target.write_bytes(b"previous content")

    def fail(*_args: object) -> None:
        raise error

    monkeypatch.setattr(atomic.os, os_call, fail)
    with pytest.raises(InvalidInputError, match=match):
        write(target)
    assert target.read_bytes() == b"previous content"
    assert _leftovers(tmp_path, {name}) == []


def test_failing_serialisation_never_touches_the_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "route.gpx"
    target.write_bytes(b"keep me")

    def explode(route: PlannedRoute) -> bytes:
        raise RuntimeError("serialiser bug")

    monkeypatch.setattr("arctic_core.io.gpx.gpx_bytes", explode)
    with pytest.raises(RuntimeError, match="serialiser bug"):
        write_route(sample_route(), target)
    assert target.read_bytes() == b"keep me"
    assert _leftovers(tmp_path, {"route.gpx"}) == []


def test_interrupted_write_removes_the_temp_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "r.geojson"
    target.write_bytes(b"{}")

    def interrupt(src: object, dst: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(atomic.os, "replace", interrupt)
    with pytest.raises(KeyboardInterrupt):
        write_route(sample_route(), target)
    assert target.read_bytes() == b"{}"
    assert _leftovers(tmp_path, {"r.geojson"}) == []


def test_atomic_write_replaces_and_keeps_permissions(tmp_path: Path) -> None:
    target = tmp_path / "a.txt"
    atomic.atomic_write_bytes(target, b"one")
    target.chmod(0o640)
    atomic.atomic_write_text(target, "twø")
    assert target.read_text(encoding="utf-8") == "twø"
    assert target.stat().st_mode & 0o777 == 0o640
    assert _leftovers(tmp_path, {"a.txt"}) == []


def test_writing_to_a_directory_or_missing_parent_is_a_clear_error(tmp_path: Path) -> None:
    folder = tmp_path / "out.rtz"
    folder.mkdir()
    with pytest.raises(InvalidInputError, match=r"out\.rtz: is a directory, not a file"):
        write_route(sample_route(), folder)
    with pytest.raises(InvalidInputError, match=r"r\.gpx: the directory .*nowhere does not exist"):
        write_route(sample_route(), tmp_path / "nowhere" / "r.gpx")
    (tmp_path / "plain").write_text("x")
    with pytest.raises(InvalidInputError, match=r"plain is a file, not a directory"):
        write_route(sample_route(), tmp_path / "plain" / "r.csv")


def test_permission_denied_is_a_clear_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def denied(*args: object, **kwargs: object) -> None:
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(atomic.tempfile, "NamedTemporaryFile", denied)
    with pytest.raises(InvalidInputError, match=r"r\.rtz: cannot write the file \(Permission denied\); check that"):
        write_route(sample_route(), tmp_path / "r.rtz")
    assert _leftovers(tmp_path, set()) == []


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root may write anywhere")
def test_unwritable_directory_is_a_clear_error(tmp_path: Path) -> None:
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        with pytest.raises(InvalidInputError, match=r"r\.rtz: cannot write the file \(Permission denied\)"):
            write_route(sample_route(), locked / "r.rtz")
    finally:
        locked.chmod(0o700)
