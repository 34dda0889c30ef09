"""Cells crossed by great-circle segments, and ring-2 arcs (known answers on open and holed H3 disks)."""

from __future__ import annotations

import itertools

import h3
import numpy as np
import pytest

from arctic_core import geo
from arctic_core.errors import InvalidInputError
from arctic_core.grid.graph import build_graph
from arctic_core.grid.sightlines import merge_arcs, ring2_arcs, segment_cells

RES = 5
AXIAL = [(1, 0), (1, -1), (0, -1), (-1, 0), (-1, 1), (0, 1)]


def _disk(lat: float, lng: float, k: int, res: int = RES) -> tuple[int, np.ndarray]:
    c0 = h3.str_to_int(h3.latlng_to_cell(lat, lng, res))
    return c0, np.array(sorted(h3.api.basic_int.grid_disk(c0, k)), dtype=np.uint64)


def _axial_counts(radius: int) -> tuple[int, int]:
    """(straight, oblique) ring-2 arc counts of a hex disk, by enumeration in axial coordinates (no h3)."""

    def inside(q: int, r: int) -> bool:
        return max(abs(q), abs(r), abs(q + r)) <= radius

    cells = [(q, r) for q in range(-radius, radius + 1) for r in range(-radius, radius + 1) if inside(q, r)]
    straight = sum(inside(q + 2 * dq, r + 2 * dr) for q, r in cells for dq, dr in AXIAL)
    oblique = 0
    for q, r in cells:
        for i in range(6):
            (a, b), (c, d) = AXIAL[i], AXIAL[(i + 1) % 6]
            oblique += inside(q + a + c, r + b + d) and inside(q + a, r + b) and inside(q + c, r + d)
    return straight, oblique


def _are_neighbours(a: int, b: int) -> bool:
    return bool(h3.api.basic_int.are_neighbor_cells(int(a), int(b)))


@pytest.mark.parametrize("lng", [170.0, 180.0])
def test_open_disk_ring2_known_answers(lng: float) -> None:
    c0, cells = _disk(75.0, lng, 6)
    G = build_graph(cells)
    R = ring2_arcs(G)
    au, av, via_ptr, via = merge_arcs(G, R)
    assert np.all(np.diff(au * G.n_nodes + av) > 0)  # sorted by (u, v), no duplicates
    assert np.all(np.diff(R.arc_u * G.n_nodes + R.arc_v) > 0)
    ring = np.array([h3.api.basic_int.grid_distance(c0, int(c)) for c in G.cells])
    deg = np.bincount(au, minlength=G.n_nodes)
    assert np.all(deg[ring <= 4] == 18)  # interior: 6 neighbours + 12 ring-2 cells
    deg2 = np.bincount(R.arc_u[R.straight], minlength=G.n_nodes)
    assert np.all(deg2[ring <= 4] == 6)
    straight, oblique = _axial_counts(6)
    assert (int(R.straight.sum()), int((~R.straight).sum())) == (straight, oblique)
    # every ring-2 arc is exactly 2 rings apart; straight via 1 cell, oblique via 2
    d = [
        h3.api.basic_int.grid_distance(int(G.cells[u]), int(G.cells[v])) for u, v in zip(R.arc_u, R.arc_v, strict=True)
    ]
    assert set(d) == {2}
    nvia = np.diff(R.via_ptr)
    assert np.all(nvia[R.straight] == 1)
    assert np.all(nvia[~R.straight] == 2)
    # merged 1-ring arcs have empty via; ring-2 arcs keep theirs
    one = np.diff(via_ptr) == 0
    assert int(one.sum()) == len(G.arc_u)
    assert np.array_equal(au[~one], R.arc_u) and np.array_equal(av[~one], R.arc_v)
    assert np.array_equal(via, R.via)
    merged = set(zip(au.tolist(), av.tolist(), strict=True))
    assert merged == set(zip(G.arc_u.tolist(), G.arc_v.tolist(), strict=True)) | set(
        zip(R.arc_u.tolist(), R.arc_v.tolist(), strict=True)
    )
    assert np.allclose(R.arc_km[R.straight] / R.arc_km[~R.straight].mean(), 2 / np.sqrt(3), rtol=0.03)


def test_ring2_via_cells_are_what_the_segment_crosses() -> None:
    _, cells = _disk(75.0, 179.5, 6)
    G = build_graph(cells)
    R = ring2_arcs(G)
    rng = np.random.default_rng(1)
    for a in rng.choice(R.n_arcs, size=120, replace=False):
        u, v = R.arc_u[a], R.arc_v[a]
        got = set(segment_cells(G.lat[u], G.lng[u], G.lat[v], G.lng[v], RES).tolist())
        want = {int(G.cells[u]), int(G.cells[v])} | {int(G.cells[x]) for x in R.via[R.via_ptr[a] : R.via_ptr[a + 1]]}
        assert got == want


def test_removing_a_cell_removes_exactly_the_arcs_via_it() -> None:
    c0, cells = _disk(75.0, 170.0, 6)
    G = build_graph(cells)
    R = ring2_arcs(G)
    land = int(h3.api.basic_int.grid_ring(c0, 2)[3])
    li = int(G.index_of([land])[0])
    G2 = build_graph(cells[cells != np.uint64(land)])
    R2 = ring2_arcs(G2)

    def keyset(g, r, exclude_node: int | None) -> set[tuple[int, int]]:
        out = set()
        for a in range(r.n_arcs):
            via = r.via[r.via_ptr[a] : r.via_ptr[a + 1]]
            if exclude_node is not None and (exclude_node in via or exclude_node in (r.arc_u[a], r.arc_v[a])):
                continue
            out.add((int(g.cells[r.arc_u[a]]), int(g.cells[r.arc_v[a]])))
        return out

    assert keyset(G2, R2, None) == keyset(G, R, li)
    lost_via = sum(li in R.via[R.via_ptr[a] : R.via_ptr[a + 1]] for a in range(R.n_arcs))
    assert lost_via == 6 + 12  # through a cell pass 6 straight arcs and 6 oblique pairs (both directions)


def test_segment_between_neighbours_is_those_two_cells() -> None:
    c0, _ = _disk(75.0, 170.0, 0)
    for nb in h3.api.basic_int.grid_ring(c0, 1):
        a, b = h3.api.basic_int.cell_to_latlng(c0), h3.api.basic_int.cell_to_latlng(nb)
        got = segment_cells(a[0], a[1], b[0], b[1], RES)
        assert got.tolist() == [c0, nb]


def _cross_track_km(lat, lng, lat_a, lng_a, lat_b, lng_b):  # type: ignore[no-untyped-def]
    """Distance (km) of points from the great circle through A and B (independent of the code under test)."""
    n = np.cross(geo.to_xyz(lat_a, lng_a), geo.to_xyz(lat_b, lng_b))
    s = geo.to_xyz(lat, lng) @ (n / np.linalg.norm(n))
    return np.abs(np.arcsin(np.clip(s, -1.0, 1.0))) * 6371.0


def test_long_segment_is_an_ordered_chain() -> None:
    lat1, lng1, lat2, lng2 = 71.0, 150.0, 81.0, -160.0
    exact = segment_cells(lat1, lng1, lat2, lng2, RES, tol_frac=0.0)
    assert exact[0] == h3.str_to_int(h3.latlng_to_cell(lat1, lng1, RES))
    assert exact[-1] == h3.str_to_int(h3.latlng_to_cell(lat2, lng2, RES))
    assert len(np.unique(exact)) == len(exact)
    assert all(_are_neighbours(a, b) for a, b in itertools.pairwise(exact))
    wide = segment_cells(lat1, lng1, lat2, lng2, RES)
    assert set(exact.tolist()) <= set(wide.tolist())
    # widened cells hang off the chain: each is a neighbour of an earlier one
    seen = [int(wide[0])]
    for c in wide[1:].tolist():
        assert any(_are_neighbours(c, s) for s in seen)
        seen.append(c)
    # every returned cell lies near the great circle, and the samples' cells are all there
    ll = np.array([h3.api.basic_int.cell_to_latlng(int(c)) for c in wide])
    edge = h3.average_hexagon_edge_length(RES, "km")
    assert _cross_track_km(ll[:, 0], ll[:, 1], lat1, lng1, lat2, lng2).max() < 1.3 * edge
    s = np.linspace(0, 1, 4000)
    a, b = geo.to_xyz(lat1, lng1), geo.to_xyz(lat2, lng2)
    th = np.arccos(a @ b)
    pts = (np.sin((1 - s) * th)[:, None] * a + np.sin(s * th)[:, None] * b) / np.sin(th)
    plat, plng = geo.from_xyz(pts)
    dense = {h3.str_to_int(h3.latlng_to_cell(float(x), float(y), RES)) for x, y in zip(plat, plng, strict=True)}
    assert dense <= set(exact.tolist())


def test_antimeridian_segment() -> None:
    got = segment_cells(76.0, 179.0, 76.5, -178.5, RES, tol_frac=0.0)
    lngs = np.array([h3.api.basic_int.cell_to_latlng(int(c))[1] for c in got])
    assert np.all(np.abs(lngs) > 177.0)  # stays near 180, never wraps the long way round
    assert all(_are_neighbours(a, b) for a, b in itertools.pairwise(got))
    back = segment_cells(76.5, -178.5, 76.0, 179.0, RES, tol_frac=0.0)
    assert set(back.tolist()) == set(got.tolist())


def test_grazing_a_corner_counts() -> None:
    c0, _ = _disk(75.0, 170.0, 0)
    bnd = np.array(h3.api.basic_int.cell_to_boundary(c0))
    v = geo.to_xyz(bnd[0, 0], bnd[0, 1])
    centre = geo.to_xyz(*h3.api.basic_int.cell_to_latlng(c0))
    # a short segment perpendicular to the centre-vertex line, passing just outside the vertex
    edge_rad = h3.average_hexagon_edge_length(RES, "km") / 6371.0
    out = v + (v - centre) / np.linalg.norm(v - centre) * 0.02 * edge_rad
    side = np.cross(v, v - centre)
    side = side / np.linalg.norm(side) * 0.5 * edge_rad
    p, q = geo.from_xyz(np.stack([out + side, out - side]))
    assert c0 not in segment_cells(p[0], q[0], p[1], q[1], RES, tol_frac=0.0).tolist()
    assert c0 in segment_cells(p[0], q[0], p[1], q[1], RES).tolist()


def test_bad_inputs() -> None:
    with pytest.raises(InvalidInputError, match="resolution"):
        segment_cells(70, 0, 71, 0, 16)
    with pytest.raises(InvalidInputError, match="max_step_km"):
        segment_cells(70, 0, 71, 0, RES, max_step_km=50.0)
    with pytest.raises(InvalidInputError, match="antipodal"):
        segment_cells(10, 0, -10, 180, RES)
    with pytest.raises(InvalidInputError, match="lat"):
        segment_cells(95, 0, 71, 0, RES)
