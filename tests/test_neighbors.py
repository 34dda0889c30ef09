"""neighbors.py equals h3: arcs = grid_disk, centroids = cell_to_latlng (presets, holes, antimeridian, poles)."""

from __future__ import annotations

import itertools

import h3.api.basic_int as h3i
import numpy as np
import pytest

from arctic_core.errors import InvalidInputError
from arctic_core.grid import neighbors
from arctic_core.grid.neighbors import cell_centroids, cell_centroids_fast, neighbor_arcs


def reference_arcs(cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One grid_disk(u, 1) per cell, kept where the neighbour is in the set: the definition of the arcs."""
    where = {int(h): i for i, h in enumerate(cells)}
    pairs = sorted(
        (i, where[v]) for i, h in enumerate(cells) for v in h3i.grid_disk(int(h), 1) if v in where and v != h
    )
    a = np.array(pairs, dtype=np.int64).reshape(-1, 2)
    return a[:, 0], a[:, 1]


def disk(lat: float, lng: float, res: int, k: int, *, keep: float = 1.0, seed: int = 0) -> np.ndarray:
    """Sorted uint64 cells of a k-disk, with a random share ``1 - keep`` removed (land holes)."""
    c = np.array(h3i.grid_disk(h3i.latlng_to_cell(lat, lng, res), k), dtype=np.uint64)
    rng = np.random.default_rng(seed)
    return np.unique(c[rng.random(len(c)) < keep])


def assert_same_arcs(cells: np.ndarray) -> None:
    u, v = neighbor_arcs(cells)
    ru, rv = reference_arcs(cells)
    assert u.dtype == np.int64 and v.dtype == np.int64
    np.testing.assert_array_equal(u, ru)
    np.testing.assert_array_equal(v, rv)
    key = u * len(cells) + v
    assert np.all(np.diff(key) > 0)  # sorted by (u, v), no duplicates
    assert not np.any(u == v)


def angle_error(cells: np.ndarray, lat: np.ndarray, lng: np.ndarray) -> float:
    """Largest angle (radians) between the given centroids and h3's."""
    ref = np.array([h3i.cell_to_latlng(int(h)) for h in cells])
    a, b = neighbors._unit_xyz(lat, lng), neighbors._unit_xyz(ref[:, 0], ref[:, 1])
    return float(np.linalg.norm(np.cross(a, b), axis=1).max())


@pytest.fixture
def always_fit(monkeypatch: pytest.MonkeyPatch) -> None:
    """Use the fitted face maps even for small sets (normally those go straight to h3)."""
    monkeypatch.setattr(neighbors, "_FIT_GAIN", 0)


def test_sort6_network_sorts_every_01_vector() -> None:
    # 0-1 principle: a comparator network that sorts all 2**6 binary inputs sorts everything
    x = np.array(list(itertools.product((0, 1), repeat=6)), dtype=np.int32).T.copy()
    neighbors._sort_rows(x)
    assert np.all(np.diff(x, axis=0) >= 0)


@pytest.mark.parametrize("res", [5, 6])
def test_small_preset_matches_grid_disk(res: int, always_fit: None) -> None:
    from arctic_core.grid import cells as gc
    from arctic_core.grid.aoi import get_preset

    c = np.unique(np.asarray(gc.sea_cells(get_preset("small"), res), dtype=np.uint64))
    assert_same_arcs(c)
    lat, lng = cell_centroids_fast(c)
    assert angle_error(c, lat, lng) < 1e-13


@pytest.mark.parametrize("res", [3, 4, 5, 6, 7])
@pytest.mark.parametrize(("lat", "lng"), [(75.0, 60.0), (75.0, 180.0), (74.0, -179.9), (80.0, 120.0)])
def test_arcs_with_holes_match_grid_disk(res: int, lat: float, lng: float, always_fit: None) -> None:
    c = disk(lat, lng, res, k=min(3 * res, 14), keep=0.7, seed=res)
    assert_same_arcs(c)
    la, lo = cell_centroids_fast(c)
    assert angle_error(c, la, lo) < 1e-12
    assert np.all(np.abs(lo) <= 180.0)
    if lng == 180.0:  # the set really straddles the antimeridian
        assert lo.min() < -179.0 and lo.max() > 179.0


@pytest.mark.parametrize("res", [1, 2, 3, 5, 7])
def test_pentagon_disks_match_grid_disk(res: int, always_fit: None) -> None:
    for i, p in enumerate(h3i.get_pentagons(res)[:: 3 if res > 3 else 1]):
        c = np.unique(np.array(h3i.grid_disk(p, 6), dtype=np.uint64))
        c = c[(np.random.default_rng(i).random(len(c)) < 0.8) | (c == p)]
        assert_same_arcs(c)
        la, lo = cell_centroids_fast(c)
        assert angle_error(c, la, lo) < 1e-12


@pytest.mark.parametrize("res", [3, 5, 7])
def test_north_pole_disk(res: int, always_fit: None) -> None:
    c = disk(90.0, 0.0, res, k=12, keep=0.85, seed=7)
    assert_same_arcs(c)
    la, lo = cell_centroids_fast(c)
    assert angle_error(c, la, lo) < 1e-12  # h3's own latitude is good to ~3e-14 here


def test_whole_globe_at_res_2() -> None:
    c = np.array(sorted(h3i.uncompact_cells(h3i.get_res0_cells(), 2)), dtype=np.uint64)
    assert_same_arcs(c)
    assert_same_arcs(np.array(sorted(h3i.get_res0_cells()), dtype=np.uint64))


def test_sparse_lookup_and_grid_disk_fallback(monkeypatch: pytest.MonkeyPatch) -> None:
    c = disk(75.0, 100.0, 6, k=12, keep=0.6, seed=3)
    ref = reference_arcs(c)
    monkeypatch.setattr(neighbors, "_DENSE_SLACK", -(10**9))  # search sorted slots instead of the dense boxes
    np.testing.assert_array_equal(np.stack(neighbor_arcs(c)), np.stack(ref))
    monkeypatch.setattr(neighbors, "_lattice", lambda res: None)  # no lattice: one grid_disk per cell
    np.testing.assert_array_equal(np.stack(neighbor_arcs(c)), np.stack(ref))
    la, lo = cell_centroids_fast(c)
    np.testing.assert_array_equal(np.stack([la, lo]), np.stack(cell_centroids(c)))


def test_lattice_positions_are_h3_local_ij() -> None:
    res = 7
    lat = neighbors._lattice(res)
    assert lat is not None
    origin = neighbors._cell_id(neighbors._PROBE_BASE, [0] * res, res)
    cells = np.array(h3i.grid_disk(h3i.cell_to_center_child(h3i.get_res0_cells()[0], res), 20), dtype=np.uint64)
    cells = np.unique(cells[(cells >> np.uint64(45)) & np.uint64(127) == neighbors._PROBE_BASE])
    pi, pj = neighbors._positions(cells.view(np.int64), lat)
    want = np.array([h3i.cell_to_local_ij(origin, int(h)) for h in cells])
    np.testing.assert_array_equal(np.stack([pi, pj], axis=1), want - np.array(h3i.cell_to_local_ij(origin, origin)))


def test_small_inputs_and_bad_input() -> None:
    one = disk(75.0, 60.0, 5, k=0)
    assert [len(a) for a in neighbor_arcs(one)] == [0, 0]
    assert [len(a) for a in neighbor_arcs(np.zeros(0, dtype=np.uint64))] == [0, 0]
    assert [len(a) for a in cell_centroids_fast(np.zeros(0, dtype=np.uint64))] == [0, 0]
    c = disk(75.0, 60.0, 5, k=2)
    with pytest.raises(InvalidInputError, match="sorted"):
        neighbor_arcs(c[::-1])
    mixed = np.unique(np.r_[c, disk(75.0, 60.0, 6, k=1)])
    with pytest.raises(InvalidInputError, match="one resolution"):
        neighbor_arcs(mixed)
