"""Land pieces, land-touching cells (known answers, antimeridian) and the map's land layer.

Needs the land cache (built once, ~20 s, on first use; then < 1 s to load).
"""

from __future__ import annotations

import json

import h3.api.numpy_int as h3n
import numpy as np
import pytest
import shapely

from arctic_core._paths import assets_dir, cache_dir
from arctic_core.errors import InvalidInputError
from arctic_core.grid import cells as grid
from arctic_core.grid import land
from arctic_core.grid.aoi import AOI, get_preset

CHUKOTKA_BOX = AOI("chukotka", shapely.box(176.0, 66.0, 184.0, 73.0))  # Wrangel Island, Long Strait, the coast


def cell(lat: float, lng: float, res: int) -> int:
    return int(h3n.latlng_to_cell(lat, lng, res))


def in_cells(c: int, cells: np.ndarray) -> bool:
    return bool(np.isin(np.uint64(c), cells))


@pytest.fixture(scope="module")
def pieces() -> land.LandIndex:
    return land.land_pieces()


def test_pieces_are_small_polygons(pieces):
    n = shapely.get_num_coordinates(pieces.geoms)
    assert len(pieces.geoms) > 50_000
    assert n.max() <= land.MAX_PIECE_VERTICES
    assert shapely.bounds(pieces.geoms)[:, 1].min() >= land.LAND_MIN_LAT - 1e-9


def test_cache_reloads_without_rebuilding(pieces, monkeypatch):
    monkeypatch.setattr(land, "build_land_pieces", lambda: pytest.fail("rebuilt the land pieces"))
    again = land._read_geoms(land._pieces_path())
    assert again is not None and len(again) > 50_000


@pytest.mark.parametrize("res", [5, 6, 7])
def test_known_answers(res):
    lc = land.land_touching_cells(CHUKOTKA_BOX, res)
    assert in_cells(cell(71.24, -179.42, res), lc)  # Wrangel Island
    assert in_cells(cell(68.5, 178.0, res), lc)  # Chukotka mainland west of 180
    assert in_cells(cell(68.95, -179.95, res), lc)  # the Chukotka coast right at the seam
    assert in_cells(cell(68.9, -179.4, res), lc)  # Cape Schmidt, east of 180
    sea = land.land_touching_cells(AOI("e", shapely.box(165.0, 68.0, 175.0, 72.0)), res)
    assert not in_cells(cell(70.0, 170.0, res), sea)  # 19.8 km from shore
    yamal = land.land_touching_cells(AOI("ob", shapely.box(70.0, 70.0, 75.0, 73.0)), res)
    assert in_cells(cell(71.27, 72.07, res), yamal)  # Sabetta, 1.2 km inland


def test_antimeridian_cells_match_an_exact_intersection(pieces):
    res = 6
    cells = grid.aoi_cells(CHUKOTKA_BOX, res)
    got = np.intersect1d(cells, land.land_touching_cells(CHUKOTKA_BOX, res))
    hexes = land._unwrapped_hexagons(cells)
    east = pieces.query(shapely.box(170.0, 60.0, 180.0, 90.0))
    west = pieces.query(shapely.box(-180.0, 60.0, -170.0, 90.0))
    near = np.concatenate([east, shapely.transform(west, lambda xy: xy + np.array([360.0, 0.0]))])
    hit, _ = shapely.STRtree(near).query(hexes, predicate="intersects")
    assert np.array_equal(got, cells[np.unique(hit)])
    straddling = np.intersect1d(cells, land.antimeridian_cells(res))
    assert len(straddling) > 50
    assert len(np.intersect1d(straddling, got)) > 0  # Wrangel and the coast straddle the seam


def test_antimeridian_cells_straddle():
    for c in land.antimeridian_cells(5).tolist():
        lngs = [p[1] for p in h3n.cell_to_boundary(c)]
        assert max(lngs) - min(lngs) > 180


def test_island_under_a_sea_centroid_is_removed(pieces):
    """A cell whose centre is at sea but which holds a small island must count as land."""
    res = 5
    region = shapely.box(55.0, 70.0, 100.0, 80.0)
    small = pieces.geoms[pieces.tree.query(region, predicate="contains")]
    small = small[shapely.area(small) < 1e-3]
    assert len(small) > 10
    found = 0
    for island in small[:400]:
        pt = island.representative_point()
        c = cell(pt.y, pt.x, res)
        lat, lng = h3n.cell_to_latlng(c)
        if pieces.tree.query(shapely.Point(lng, lat), predicate="within").size:
            continue  # centre on land
        lc = land.land_touching_cells(AOI("i", shapely.box(lng - 1, lat - 0.5, lng + 1, lat + 0.5)), res)
        assert in_cells(c, lc)
        found += 1
        if found >= 5:
            break
    assert found >= 5


def test_region_south_of_the_land_data_is_rejected():
    with pytest.raises(InvalidInputError, match="55"):
        land.land_touching_cells(shapely.box(0.0, 50.0, 10.0, 70.0), 5)
    with pytest.raises(InvalidInputError, match="res"):
        land.land_touching_cells(shapely.box(0.0, 60.0, 10.0, 70.0), 16)
    with pytest.raises(InvalidInputError, match="AOI"):
        land.land_touching_cells("kara", 5)  # type: ignore[arg-type]


def test_land_layer_frames():
    nsr = get_preset("nsr")
    fc = land.land_layer_geojson(nsr, 0.05)
    coords = np.concatenate([np.asarray(ring)[:, :2] for f in fc["features"]
                             for ring in _rings(f["geometry"])])
    x0, _, x1, _ = nsr.bounds
    assert coords[:, 0].min() >= x0 - 1e-6 and coords[:, 0].max() <= x1 + 1e-6  # the AOI's unwrapped frame
    assert coords[:, 0].max() > 180.0  # Chukotka east of 180 drawn continuously
    plain = land.land_layer_geojson((160.0, 65.0, 180.0, 72.0), 0.05)
    assert plain["features"]
    wrapped = land.land_layer_geojson((170.0, 65.0, -170.0, 72.0), 0.05)  # a bbox across the seam
    wx = np.concatenate([np.asarray(r)[:, 0] for f in wrapped["features"] for r in _rings(f["geometry"])])
    assert wx.min() >= 170.0 - 1e-6 and wx.max() > 180.0
    with pytest.raises(InvalidInputError, match="tolerance"):
        land.land_layer_geojson(nsr, -1.0)
    with pytest.raises(InvalidInputError, match="bbox"):
        land.land_layer_geojson("nowhere", 0.1)  # type: ignore[arg-type]


def _rings(geom: dict) -> list:
    if geom["type"] == "Polygon":
        return list(geom["coordinates"])
    return [r for p in geom["coordinates"] for r in p]


def test_shipped_land_layer():
    path = assets_dir() / "land_arctic.geojson"
    assert path.stat().st_size < 1_000_000
    fc = json.loads(path.read_text())
    assert fc["type"] == "FeatureCollection"
    assert len(fc["features"]) > 100
    lats = np.concatenate([np.asarray(r)[:, 1] for f in fc["features"] for r in _rings(f["geometry"])])
    lngs = np.concatenate([np.asarray(r)[:, 0] for f in fc["features"] for r in _rings(f["geometry"])])
    assert lats.min() >= land.AOI_MIN_LAT - 1e-6
    assert lngs.min() >= -180.0 and lngs.max() <= 180.0


def test_write_land_asset(tmp_path):
    out = land.write_land_asset(tmp_path / "land.geojson", tolerance_deg=0.2, min_area_deg2=1.0)
    fc = json.loads(out.read_text())
    assert fc["properties"]["land_version"] == land.LAND_VERSION
    assert 0 < len(fc["features"]) < 200


def test_cache_dir_env(monkeypatch, tmp_path):
    monkeypatch.setenv("ARCTIC_ROUTE_CACHE", str(tmp_path / "c"))
    assert cache_dir() == tmp_path / "c"
    assert (tmp_path / "c").is_dir()
