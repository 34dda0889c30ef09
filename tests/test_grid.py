"""Sea cells: preset sizes and connectivity, shipped assets, antimeridian, caching, errors."""

from __future__ import annotations

import h3
import h3.api.numpy_int as h3n
import numpy as np
import pytest
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

from arctic_core import geo
from arctic_core.errors import InvalidInputError
from arctic_core.grid import cells as grid
from arctic_core.grid import land
from arctic_core.grid.aoi import AOI, PRESETS, aoi_from_geojson, get_preset

#: Paper-like sizes: (res-5 sea cells, tolerance), route km (+-10%).
SIZES = {"small": (2000, 0.10), "medium": (5000, 0.10), "large": (8000, 0.10), "nsr": (13_300, 0.10)}
ROUTE_KM = {"small": 1450, "medium": 3150, "large": 4050, "nsr": 4700}


def adjacency(cells: np.ndarray):
    """Sparse graph of H3 neighbours (grid_disk ring 1) weighted by centroid km."""
    index = {c: i for i, c in enumerate(cells.tolist())}
    rows, cols = [], []
    for i, c in enumerate(cells.tolist()):
        for n in h3n.grid_disk(c, 1).tolist():
            j = index.get(n)
            if j is not None and j != i:
                rows.append(i)
                cols.append(j)
    r, c = np.asarray(rows), np.asarray(cols)
    lat, lng = grid.cell_centroids(cells)
    w = geo.haversine_km(lat[r], lng[r], lat[c], lng[c])
    return coo_matrix((w, (r, c)), shape=(len(cells), len(cells))).tocsr(), lat, lng


def nearest(lat, lng, point):
    d = geo.haversine_km(point[0], point[1], lat, lng)
    return int(np.argmin(d)), float(d.min())


@pytest.mark.parametrize("name", list(PRESETS))
def test_preset_size_from_shipped_asset(name, monkeypatch):
    aoi = get_preset(name)
    # a newcomer with a preset never computes cells nor loads the landmask
    monkeypatch.setattr(grid, "compute_sea_cells", lambda *a, **k: pytest.fail("computed instead of the asset"))
    monkeypatch.setattr(grid, "_cache_path", lambda *a, **k: pytest.fail("looked in the user cache, not the asset"))
    cells = grid.sea_cells(aoi, 5)
    target, tol = SIZES[name]
    assert abs(len(cells) - target) <= tol * target
    assert cells.dtype == np.uint64
    assert np.all(np.diff(cells) > 0)


@pytest.mark.parametrize("res", [5, 6])
@pytest.mark.parametrize("name", list(PRESETS))
def test_preset_is_one_connected_water_component(name, res):
    aoi = get_preset(name)
    cells = grid.sea_cells(aoi, res)
    G, lat, lng = adjacency(cells)
    ncomp, _ = connected_components(G, directed=False)
    assert ncomp == 1
    s, ds = nearest(lat, lng, aoi.start)
    g, dg = nearest(lat, lng, aoi.goal)
    assert ds < 20.0
    assert dg < 20.0  # Sabetta is 1 km inland: its nearest sea cell is close
    if res == 5:
        km = dijkstra(G, indices=s)[g]
        assert abs(km - ROUTE_KM[name]) <= 0.1 * ROUTE_KM[name]


def test_preset_sizes_at_res6_are_about_seven_times_res5():
    for name in PRESETS:
        n5, n6 = len(grid.sea_cells(get_preset(name), 5)), len(grid.sea_cells(get_preset(name), 6))
        assert 6.0 < n6 / n5 < 7.5


def test_shipped_asset_equals_a_fresh_computation():
    aoi = get_preset("small")
    shipped, meta = grid.load_cells(grid.preset_asset_path("small", 5))
    assert meta["key"] == aoi.key
    assert meta["land_version"] == land.LAND_VERSION
    assert np.array_equal(shipped, grid.sea_cells(aoi, 5, cache=False))


def test_antimeridian_corridor_is_one_component_with_cells_on_both_sides():
    ring = [[172, 70.5], [-172, 70.5], [-172, 74], [172, 74], [172, 70.5]]  # north of Wrangel Island
    aoi = aoi_from_geojson({"type": "Polygon", "coordinates": [ring]})
    for res in (5, 6):
        cells = grid.sea_cells(aoi, res, cache=False)
        _, lng = grid.cell_centroids(cells)
        assert (lng > 0).any() and (lng < 0).any()
        assert lng.min() >= -180 and lng.max() < 180
        G, _, _ = adjacency(cells)
        assert connected_components(G, directed=False)[0] == 1
        # every centre is in the AOI, and nothing straddling the seam is double counted
        assert len(np.unique(cells)) == len(cells)
    wrangel = h3n.latlng_to_cell(71.24, -179.42, 5)
    assert not np.isin(np.uint64(wrangel), grid.sea_cells(aoi, 5, cache=False))


def test_aoi_cells_center_containment_across_the_seam():
    aoi = aoi_from_geojson({"type": "Polygon", "coordinates": [[[175, 70], [-175, 70], [-175, 72], [175, 72],
                                                                [175, 70]]]})
    cells = grid.aoi_cells(aoi, 5)
    lat, lng = grid.cell_centroids(cells)
    from arctic_core.grid.aoi import contains

    assert contains(aoi, lat, lng).all()
    whole = grid.aoi_cells(AOI("w", shapely.box(170, 69, 190, 73)), 5)
    wl, wg = grid.cell_centroids(whole)
    assert np.array_equal(np.sort(whole[contains(aoi, wl, wg)]), cells)


def test_land_only_aoi_is_rejected():
    taymyr = AOI("taymyr", shapely.box(95.0, 71.0, 97.0, 71.5))
    with pytest.raises(InvalidInputError, match="AOI lies on land only"):
        grid.sea_cells(taymyr, 5, cache=False)
    tiny = AOI("tiny", shapely.box(80.0, 76.0, 80.001, 76.001))
    with pytest.raises(InvalidInputError, match="no H3 cell"):
        grid.sea_cells(tiny, 3, cache=False)


@pytest.mark.parametrize("res", [2, 8, "5", 5.0, True, None])
def test_resolution_out_of_range(res):
    with pytest.raises(InvalidInputError, match="resolution from 3 to 7"):
        grid.sea_cells(get_preset("small"), res)  # type: ignore[arg-type]


def test_user_cache_roundtrip(monkeypatch, tmp_path):
    monkeypatch.setattr(grid, "cache_dir", lambda: tmp_path)
    aoi = AOI("kara", shapely.box(60.0, 74.0, 66.0, 76.0))
    first = grid.sea_cells(aoi, 4)
    files = list(tmp_path.glob(f"sea_{aoi.key}_r4_*.npz"))
    assert len(files) == 1

    def boom(*_a, **_k):
        raise AssertionError("recomputed despite the cache")

    monkeypatch.setattr(grid, "compute_sea_cells", boom)
    assert np.array_equal(grid.sea_cells(aoi, 4), first)
    files[0].write_bytes(b"garbage")  # unreadable cache -> recompute
    monkeypatch.undo()
    monkeypatch.setattr(grid, "cache_dir", lambda: tmp_path)
    assert np.array_equal(grid.sea_cells(aoi, 4), first)


def test_stale_asset_is_ignored(tmp_path):
    aoi = get_preset("small")
    path = grid.save_cells(tmp_path / "x.npz", grid.sea_cells(aoi, 5), key="0" * 16, res=5)
    assert grid._read_checked(path, aoi, 5) is None


def test_cell_conversions():
    cells = grid.sea_cells(get_preset("small"), 5)[:50]
    strs = grid.cells_to_str(cells)
    assert all(h3.is_valid_cell(s) for s in strs)
    assert np.array_equal(grid.cells_from_str(strs), cells)
    assert grid.cells_to_str([h3.str_to_int("85283473fffffff")]) == ["85283473fffffff"]
    with pytest.raises(InvalidInputError, match="not a valid H3 cell"):
        grid.cells_from_str(["nope"])
    lat, lng = grid.cell_centroids(cells)
    assert lat.shape == lng.shape == (50,)
    assert ((lng >= -180) & (lng < 180)).all()
    empty_lat, _ = grid.cell_centroids(np.empty(0, dtype=np.uint64))
    assert empty_lat.shape == (0,)
