"""Route simplification into great-circle legs: shortcuts only through open cells no worse than the route."""

from __future__ import annotations

import itertools

import h3
import h3.api.basic_int as h3i
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from arctic_core import geo
from arctic_core.errors import InvalidInputError
from arctic_core.grid.graph import build_graph
from arctic_core.grid.sightlines import segment_cells
from arctic_core.routing.legs import Legs, simplify_legs

RES = 5


def _disk(lat: float, lng: float, k: int) -> tuple[int, np.ndarray]:
    c0 = h3.str_to_int(h3.latlng_to_cell(lat, lng, RES))
    return c0, np.array(sorted(h3i.grid_disk(c0, k)), dtype=np.uint64)


def _member(cells: np.ndarray):
    """Vectorised membership lookup over sorted uint64 cells."""
    pool = np.sort(np.asarray(cells, dtype=np.uint64))

    def is_open(c: np.ndarray) -> np.ndarray:
        pos = np.clip(np.searchsorted(pool, c), 0, len(pool) - 1)
        return pool[pos] == c

    return is_open


def _route(open_cells: np.ndarray, start: int, goal: int) -> np.ndarray | None:
    """Shortest km cell route (1-ring steps) over the open cells; None if disconnected."""
    G = build_graph(open_cells)
    n = G.n_nodes
    m = csr_matrix((G.arc_km, (G.arc_u, G.arc_v)), shape=(n, n))
    s, g = (int(x) for x in G.index_of([start, goal]))
    dist, pred = dijkstra(m, indices=s, return_predecessors=True)
    if not np.isfinite(dist[g]):
        return None
    path = [g]
    while path[-1] != s:
        path.append(int(pred[path[-1]]))
    return G.cells[np.array(path[::-1])]


def _route_km(cells: np.ndarray) -> float:
    ll = np.array([h3i.cell_to_latlng(int(c)) for c in cells])
    return float(geo.haversine_km(ll[:-1, 0], ll[:-1, 1], ll[1:, 0], ll[1:, 1]).sum())


def _check_legs(legs: Legs, route: np.ndarray, is_open) -> None:
    assert legs.idx[0] == 0
    assert legs.idx[-1] == len(route) - 1
    assert np.all(np.diff(legs.idx) > 0)
    assert legs.total_km <= _route_km(route) * (1 + 1e-12)
    assert legs.total_km == pytest.approx(legs.leg_km.sum())
    for w in range(legs.n_legs):
        a, b = route[legs.idx[w]], route[legs.idx[w + 1]]
        pa, pb = h3i.cell_to_latlng(int(a)), h3i.cell_to_latlng(int(b))
        crossed = segment_cells(pa[0], pa[1], pb[0], pb[1], RES)  # independent re-check
        assert set(crossed.tolist()) == set(legs.leg_cells(w).tolist())
        if legs.idx[w + 1] > legs.idx[w] + 1:
            assert is_open(crossed).all()


def _open_water_crossing(k: int, ring_k: int, past_opposite: int) -> tuple[np.ndarray, np.ndarray, Legs]:
    """A disk of ``k`` rings of open water, the cell route between two cells of ring ``ring_k`` (the second
    ``past_opposite`` cells past the first's opposite), and its legs, which must be one great circle."""
    c0, sea = _disk(75.0, 170.0, k)
    ring = h3i.grid_ring(c0, ring_k)
    route = _route(sea, ring[0], ring[len(ring) // 2 + past_opposite])
    legs = simplify_legs(route, is_open=_member(sea), res=RES)
    assert len(legs.idx) == 2
    return sea, route, legs


def test_straight_open_water_collapses_to_one_leg() -> None:
    _, route, legs = _open_water_crossing(30, 20, 7)
    start, goal = int(route[0]), int(route[-1])
    pa, pb = h3i.cell_to_latlng(start), h3i.cell_to_latlng(goal)
    gc = float(geo.haversine_km(pa[0], pa[1], pb[0], pb[1]))
    assert legs.total_km <= _route_km(route)
    assert legs.total_km == pytest.approx(gc, rel=0.005)
    assert _route_km(route) > 1.02 * gc  # the cell route really was a staircase
    assert legs.n_checked < 40


def test_route_around_land_never_crosses_it() -> None:
    c0, disk = _disk(74.0, 165.0, 14)
    land = set(h3i.grid_disk(c0, 5))
    land |= set(h3i.grid_disk(h3i.grid_ring(c0, 6)[0], 3))
    sea = np.array([c for c in disk.tolist() if c not in land], dtype=np.uint64)
    ring = h3i.grid_ring(c0, 12)
    route = _route(sea, ring[2], ring[len(ring) // 2 + 2])
    is_open = _member(sea)
    legs = simplify_legs(route, is_open=is_open, res=RES)
    _check_legs(legs, route, is_open)
    assert 2 < len(legs.idx) < len(route) // 3
    assert not set(legs.crossed.tolist()) & land


def test_severity_refuses_a_shortcut_through_worse_ice() -> None:
    sea, route, plain = _open_water_crossing(12, 9, 4)
    # put thick ice on one cell the straight leg crosses but the cell route does not visit
    off_route = [c for c in plain.crossed.tolist() if c not in set(route.tolist())]
    assert off_route
    bad = off_route[len(off_route) // 2]
    lookup = {bad: 3.0}

    def severity(c: np.ndarray) -> np.ndarray:
        thick = np.array([lookup.get(int(x), 0.5) for x in c])
        return np.stack([thick, np.zeros(len(c))], axis=1)  # (n, 2): thickness, a neutral column

    legs = simplify_legs(route, is_open=_member(sea), severity=severity, res=RES)
    assert len(legs.idx) > 2
    assert bad not in legs.crossed.tolist()
    _check_legs(legs, route, _member(sea))
    # the same ice on a route cell makes the shortcut acceptable again
    lookup[int(route[len(route) // 2])] = 3.0
    again = simplify_legs(route, is_open=_member(sea), severity=severity, res=RES)
    assert len(again.idx) == 2


def test_two_cell_route_and_endpoints() -> None:
    c0, sea = _disk(75.0, 170.0, 2)
    nb = h3i.grid_ring(c0, 1)[0]
    legs = simplify_legs(np.array([c0, nb], dtype=np.uint64), is_open=_member(sea), res=RES)
    assert legs.n_legs == 1
    assert legs.idx.tolist() == [0, 1]
    assert legs.leg_cells(0).tolist() == [c0, nb]
    assert (legs.lat[0], legs.lng[0]) == pytest.approx(h3i.cell_to_latlng(c0))


def test_antimeridian_route() -> None:
    c0, sea = _disk(76.0, 180.0, 12)
    ring = h3i.grid_ring(c0, 10)
    route = _route(sea, ring[1], ring[len(ring) // 2 + 6])
    lng = np.array([h3i.cell_to_latlng(int(c))[1] for c in route])
    assert lng.min() < -170 and lng.max() > 170  # the route crosses 180
    is_open = _member(sea)
    legs = simplify_legs(route, is_open=is_open, res=RES)
    assert len(legs.idx) == 2
    assert legs.total_km < 0.95 * _route_km(route)
    _check_legs(legs, route, is_open)


def test_ring2_steps_are_accepted() -> None:
    c0, sea = _disk(75.0, 170.0, 6)
    path = h3i.grid_path_cells(h3i.grid_ring(c0, 4)[0], h3i.grid_ring(c0, 4)[12])
    hops = np.array(path[::2] + ([path[-1]] if len(path) % 2 == 0 else []), dtype=np.uint64)
    assert {h3i.grid_distance(int(a), int(b)) for a, b in itertools.pairwise(hops)} <= {1, 2}
    is_open = _member(sea)
    legs = simplify_legs(hops, is_open=is_open, res=RES)
    assert legs.idx[0] == 0 and legs.idx[-1] == len(hops) - 1
    _check_legs(legs, hops, is_open)


def test_bad_inputs() -> None:
    c0, sea = _disk(75.0, 170.0, 3)
    with pytest.raises(InvalidInputError, match="at least 2"):
        simplify_legs(np.array([c0], dtype=np.uint64), is_open=_member(sea), res=RES)
    far = h3i.grid_ring(c0, 3)[0]
    with pytest.raises(InvalidInputError, match="rings apart"):
        simplify_legs(np.array([c0, far], dtype=np.uint64), is_open=_member(sea), res=RES)
    with pytest.raises(InvalidInputError, match="resolution"):
        simplify_legs(np.array([c0, h3i.grid_ring(c0, 1)[0]], dtype=np.uint64), is_open=_member(sea), res=6)
    route = _route(sea, h3i.grid_ring(c0, 3)[0], h3i.grid_ring(c0, 3)[9])
    with pytest.raises(InvalidInputError, match="is_open"):
        simplify_legs(route, is_open=lambda c: np.ones(1, dtype=bool), res=RES)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31 - 1), p_land=st.floats(0.0, 0.35))
def test_property_legs_never_cross_closed_cells(seed: int, p_land: float) -> None:
    c0, disk = _disk(74.5, 178.0, 8)
    rng = np.random.default_rng(seed)
    ring = h3i.grid_ring(c0, 7)
    start, goal = ring[int(rng.integers(len(ring)))], ring[int(rng.integers(len(ring)))]
    keep = (rng.random(len(disk)) >= p_land) | np.isin(disk, np.array([start, goal], dtype=np.uint64))
    sea = disk[keep]
    if start == goal:
        return
    route = _route(sea, start, goal)
    if route is None:
        return
    is_open = _member(sea)
    thick = dict(zip(disk.tolist(), rng.random(len(disk)).tolist(), strict=True))
    for sev in (None, lambda c: np.array([thick.get(int(x), 9.0) for x in c])):
        legs = simplify_legs(route, is_open=is_open, severity=sev, res=RES)
        _check_legs(legs, route, is_open)
        if sev is not None:
            for w in range(legs.n_legs):
                i, j = legs.idx[w], legs.idx[w + 1]
                if j > i + 1:
                    assert sev(legs.leg_cells(w)).max() <= sev(route[i : j + 1]).max()
