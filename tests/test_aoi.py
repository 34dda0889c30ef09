"""AOI loading, validation, antimeridian normalisation and presets (no land data needed)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st

from arctic_core.errors import InvalidInputError
from arctic_core.grid import aoi as A


def square(lng0: float, lat0: float, lng1: float, lat1: float) -> list[list[float]]:
    return [[lng0, lat0], [lng1, lat0], [lng1, lat1], [lng0, lat1], [lng0, lat0]]


def poly(coords: list[list[float]]) -> dict:
    return {"type": "Polygon", "coordinates": [coords]}


def test_polygon_feature_and_properties():
    feat = {"type": "Feature", "properties": {"name": "kara", "start": [73.0, 60.0], "goal": [75.0, 80.0]},
            "geometry": poly(square(55, 70, 85, 78))}
    a = A.aoi_from_geojson(feat)
    assert a.name == "kara"
    assert a.start == (73.0, 60.0)
    assert a.goal == (75.0, 80.0)
    assert a.bounds == (55.0, 70.0, 85.0, 78.0)
    assert not a.crosses_antimeridian
    assert A.aoi_from_geojson(feat, name="x").name == "x"


def test_multipolygon_and_feature_collection_union():
    mp = {"type": "MultiPolygon", "coordinates": [[square(0, 70, 10, 75)], [square(20, 70, 30, 75)]]}
    assert isinstance(A.aoi_from_geojson(mp).polygon, shapely.MultiPolygon)
    fc = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": poly(square(0, 70, 10, 75))},
        {"type": "Feature", "properties": {}, "geometry": poly(square(5, 70, 15, 75))},
        {"type": "Feature", "properties": {"note": "a route point"},
         "geometry": {"type": "Point", "coordinates": [1, 71]}},
    ]}
    a = A.aoi_from_geojson(fc)
    assert isinstance(a.polygon, shapely.Polygon)
    assert a.polygon.area == pytest.approx(75.0)


def test_antimeridian_ring_is_unwrapped():
    ring = [[170, 68], [-170, 68], [-170, 74], [170, 74], [170, 68]]
    a = A.aoi_from_geojson(poly(ring))
    assert a.bounds == (170.0, 68.0, 190.0, 74.0)
    assert a.crosses_antimeridian
    assert isinstance(a.polygon, shapely.Polygon)
    # queries in either convention agree
    got = A.contains(a, [70.0, 70.0, 70.0, 70.0], [175.0, -175.0, 185.0, 160.0])
    assert got.tolist() == [True, True, True, False]


def test_rfc7946_split_halves_are_merged():
    fc = {"type": "MultiPolygon", "coordinates": [[square(170, 68, 180, 74)], [square(-180, 68, -170, 74)]]}
    a = A.aoi_from_geojson(fc)
    assert isinstance(a.polygon, shapely.Polygon)  # one piece across the seam
    assert a.bounds == (170.0, 68.0, 190.0, 74.0)
    parts = A.split_at_antimeridian(a.polygon)
    assert len(parts) == 2
    assert all(shapely.bounds(p)[0] >= -180 and shapely.bounds(p)[2] <= 180 for p in parts)
    assert sum(p.area for p in parts) == pytest.approx(a.polygon.area)


def test_non_crossing_polygons_stay_in_range():
    a = A.aoi_from_geojson(poly(square(-175, 65, -160, 72)))
    assert a.bounds == (-175.0, 65.0, -160.0, 72.0)
    assert A.split_at_antimeridian(a.polygon) == [a.polygon]


def test_key_is_a_stable_content_hash():
    a = A.aoi_from_geojson(poly(square(0, 70, 10, 75)))
    b = A.aoi_from_geojson(poly(list(reversed(square(0, 70, 10, 75)))), name="other")
    c = A.aoi_from_geojson(poly(square(0, 70, 10, 76)))
    assert a.key == b.key
    assert a.key != c.key
    assert len(a.key) == 16


@pytest.mark.parametrize(("obj", "needle"), [
    ([1, 2], "not GeoJSON"),
    ({"coordinates": []}, "not GeoJSON"),
    ({"type": "Topology"}, "not GeoJSON"),
    ({"type": "LineString", "coordinates": [[0, 70], [10, 71]]}, "LineString"),
    ({"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [0, 70]}}, "Point"),
    ({"type": "Feature", "properties": {}, "geometry": None}, "no geometry"),
    ({"type": "Polygon", "coordinates": []}, "empty polygon"),
    ({"type": "MultiPolygon", "coordinates": []}, "empty MultiPolygon"),
    ({"type": "FeatureCollection", "features": []}, "no features"),
    ({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {},
      "geometry": {"type": "LineString", "coordinates": [[0, 70], [1, 71]]}}]}, "no Polygon"),
    (poly([[0, 70], [10, 70], [0, 70]]), "at least 4"),
    (poly([[0, 70], [10, 95], [10, 75], [0, 70]]), "outside -90..90"),
    (poly([[70, 100], [72, 100], [72, 110], [70, 100]]), "swapped"),
    (poly([[0, 70], ["a", 70], [10, 75], [0, 70]]), r"not \[lng, lat\]"),
    (poly([[0, 70], [float("nan"), 70], [10, 75], [0, 70]]), "non-finite"),
    (poly([[0, 70], [10, 70], [20, 70], [0, 70]]), "empty"),
    (poly([[0, 70], [500, 70], [10, 75], [0, 70]]), "longitude"),
    ({"type": "Feature", "properties": {"start": [200, 10]}, "geometry": poly(square(0, 70, 10, 75))}, "start"),
    ({"type": "Feature", "properties": {"goal": "north"}, "geometry": poly(square(0, 70, 10, 75))}, "goal"),
    (poly([[-180, 70], [180, 70], [180, 80], [-180, 80], [-180, 70]]), "circumpolar"),
])
def test_bad_geojson_is_rejected_with_a_helpful_message(obj, needle):
    with pytest.raises(InvalidInputError, match=needle):
        A.aoi_from_geojson(obj)


def test_self_intersection_is_repaired_with_a_warning_or_rejected():
    bowtie = poly([[0, 70], [10, 75], [10, 70], [0, 75], [0, 70]])
    with pytest.raises(InvalidInputError, match="crosses itself"):
        A.aoi_from_geojson(bowtie, fix_invalid=False)
    with pytest.warns(A.AOIWarning, match="make_valid"):
        a = A.aoi_from_geojson(bowtie)
    assert a.polygon.is_valid
    assert a.polygon.area > 0


def test_unclosed_ring_is_closed_with_a_warning():
    with pytest.warns(A.AOIWarning, match="not closed"):
        a = A.aoi_from_geojson(poly([[0, 70], [10, 70], [10, 75], [0, 75]]))
    assert a.polygon.area == pytest.approx(50.0)


def test_load_aoi(tmp_path):
    path = tmp_path / "corridor.geojson"
    path.write_text(json.dumps(poly(square(55, 70, 85, 78))))
    assert A.load_aoi(path).name == "corridor"
    bad = tmp_path / "bad.geojson"
    bad.write_text("{not json")
    with pytest.raises(InvalidInputError, match="not valid JSON"):
        A.load_aoi(bad)
    with pytest.raises(InvalidInputError, match="cannot read"):
        A.load_aoi(tmp_path / "missing.geojson")
    with pytest.raises(InvalidInputError, match="cannot read"):
        A.load_aoi(tmp_path)
    binary = tmp_path / "binary.geojson"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(InvalidInputError, match="cannot read"):
        A.load_aoi(binary)


def test_presets():
    assert set(A.PRESETS) == {"nsr", "small", "medium", "large"}
    for name in A.PRESETS:
        a = A.get_preset(name)
        assert a.name == name
        assert a.polygon.is_valid
        assert a.crosses_antimeridian  # Bering Strait is at -169°, unwrapped to 191°
        assert a.start == (65.9, -169.0)
        assert A.contains(a, [a.start[0]], [a.start[1]]).all()
        assert a.bounds[1] >= 55.0
    nsr = A.get_preset("nsr")
    assert nsr.goal == (71.27, 72.07)
    assert A.get_preset("nsr") is nsr  # cached


def test_unknown_preset_lists_valid_names():
    with pytest.raises(InvalidInputError, match="nsr, small, medium, large"):
        A.get_preset("huge")


def test_aoi_constructor_validates():
    with pytest.raises(InvalidInputError, match="Polygon"):
        A.AOI("x", shapely.Point(0, 0))  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="invalid"):
        A.AOI("x", shapely.Polygon([(0, 70), (10, 75), (10, 70), (0, 75)]))
    with pytest.raises(InvalidInputError, match="latitude"):
        A.AOI("x", shapely.box(0, 70, 10, 75), start=(95.0, 0.0))
    a = A.AOI("x", shapely.box(0, 70, 10, 75), start=(71, 365.0))
    assert a.start == (71.0, 5.0)
    assert a.to_geojson()["properties"]["start"] == [71.0, 5.0]


@given(st.floats(-180, 180, allow_nan=False), st.floats(60, 80, allow_nan=False))
def test_contains_is_invariant_to_the_longitude_convention(lng, lat):
    a = A.get_preset("small")
    base = A.contains(a, [lat], [lng])
    assert (A.contains(a, [lat], [lng + 360.0]) == base).all()
    assert (A.contains(a, [lat], [float(A.normalise_lngs(lng))]) == base).all()
    assert float(A.denormalise_lngs(A.normalise_lngs(lng))) == pytest.approx(float(A.denormalise_lngs(lng)))


def test_crosses_antimeridian_helper():
    assert A.crosses_antimeridian([np.array(square(170, 60, -170, 70), dtype=float)])
    assert not A.crosses_antimeridian([np.array(square(-175, 60, -160, 70), dtype=float)])
    assert not A.crosses_antimeridian([np.array(square(170, 60, 190, 70), dtype=float)])  # already unwrapped



def test_a_ring_drawn_in_steps_across_0_is_wide_not_crossing():
    xs = np.linspace(-180.0, 100.0, 29)
    ring = np.array([[x, 74.0] for x in xs] + [[x, 78.0] for x in xs[::-1]] + [[-180.0, 74.0]])
    assert not A.crosses_antimeridian([ring])  # no step > 180°: a 280° wide polygon
    a = A.aoi_from_geojson(poly(ring.tolist()))
    assert a.bounds[0] == -180.0 and a.lng_span_deg == pytest.approx(280.0)
    halves = [np.array(square(170, 60, 180, 70), dtype=float), np.array(square(-180, 60, -170, 70), dtype=float)]
    assert A.crosses_antimeridian(halves)  # RFC 7946 halves still join


def test_polygon_area_matches_the_sphere():
    a = A.AOI("band", shapely.box(0.0, 70.0, 90.0, 80.0))
    exact = 6371.0088**2 * np.radians(90.0) * (np.sin(np.radians(80.0)) - np.sin(np.radians(70.0)))
    assert a.area_km2 == pytest.approx(exact, rel=1e-9)
    unwrapped = A.aoi_from_geojson(poly(square(170, 68, -170, 74)))
    assert unwrapped.area_km2 == pytest.approx(A.polygon_area_km2(shapely.box(170, 68, 190, 74)))
