"""GeoJSON export: antimeridian split, route collection, cell polygons, parquet."""

from __future__ import annotations

import itertools

import h3
import numpy as np
import pandas as pd
import pytest

from arctic_core.io.export import (
    cell_polygon,
    cells_to_geojson,
    cells_to_parquet,
    route_feature_collection,
    split_antimeridian,
)


def test_split_across_antimeridian_east() -> None:
    parts = split_antimeridian([70.0, 70.0, 71.0, 71.0], [178.0, 179.5, -179.5, -178.0])
    assert len(parts) == 2
    assert parts[0][-1][0] == 180.0 and parts[1][0][0] == -180.0
    assert parts[0][-1][1] == pytest.approx(70.5) and parts[1][0][1] == pytest.approx(70.5)
    assert all(abs(b[0] - a[0]) <= 180 for part in parts for a, b in itertools.pairwise(part))


def test_split_across_antimeridian_west_and_none() -> None:
    parts = split_antimeridian([70.0, 70.0], [-179.0, 179.0])
    assert len(parts) == 2 and parts[0][-1][0] == -180.0
    assert len(split_antimeridian([70, 71, 72], [10, 11, 12])) == 1


def test_route_collection() -> None:
    fc = route_feature_collection([70, 70.2], [179.9, -179.9], ["a", "b"], {"km": 1.0})
    assert fc["features"][0]["geometry"]["type"] == "MultiLineString"
    assert fc["features"][0]["properties"]["km"] == 1.0
    assert [f["properties"]["kind"] for f in fc["features"]] == ["route", "start", "goal"]


def test_cell_polygon_across_180() -> None:
    c = h3.latlng_to_cell(70.0, 179.99, 3)
    g = cell_polygon(c)
    lngs = [p[0] for poly in (g["coordinates"] if g["type"] == "MultiPolygon" else [g["coordinates"]])
            for p in poly[0]]
    assert g["type"] == "MultiPolygon" and max(lngs) <= 180 and min(lngs) >= -180
    g2 = cell_polygon(h3.latlng_to_cell(70.0, 100.0, 5))
    assert g2["type"] == "Polygon" and len(g2["coordinates"][0]) == 7


def test_cells_geojson_and_parquet(tmp_path) -> None:
    cells = np.array([h3.str_to_int(x) for x in h3.grid_disk(h3.latlng_to_cell(72, 150, 5), 1)], dtype=np.uint64)
    fc = cells_to_geojson(cells, {"v": np.arange(7.0)})
    assert len(fc["features"]) == 7 and fc["features"][3]["properties"]["v"] == 3.0
    p = cells_to_parquet(cells, tmp_path / "c.parquet")
    df = pd.read_parquet(p)
    assert list(df.columns) == ["h3", "lat", "lng", "res"] and len(df) == 7 and (df.res == 5).all()
