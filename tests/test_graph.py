"""Graph arrays: arcs, turn pairs, angles (known answers on H3 disks)."""

from __future__ import annotations

import h3
import numpy as np
import pytest

from arctic_core.errors import InvalidInputError
from arctic_core.grid.graph import build_graph, components
from factories import disk_cells, make_problem


def test_disk_arc_and_turn_counts() -> None:
    G = build_graph(disk_cells(k=1))  # 7 cells: centre + ring
    assert G.n_nodes == 7
    # centre has 6 neighbours; each ring cell has centre + 2 ring neighbours
    assert len(G.arc_u) == 6 + 6 * 3
    assert np.all(np.diff(G.arc_u * 7 + G.arc_v) > 0)
    # no U-turns, every turn is consecutive
    assert np.all(G.arc_v[G.turn_a] == G.arc_u[G.turn_b])
    assert np.all(G.arc_u[G.turn_a] != G.arc_v[G.turn_b])
    for _a, b in zip(G.turn_a, G.turn_b, strict=True):
        assert h3.are_neighbor_cells(h3.int_to_str(int(G.cells[G.arc_u[b]])), h3.int_to_str(int(G.cells[G.arc_v[b]])))
    # turning angles on a hexagonal grid: 0, 60 or 120 degrees (within distortion)
    theta = np.degrees(np.arccos(np.clip(G.turn_cos, -1, 1)))
    near = np.min(np.abs(theta[:, None] - np.array([0.0, 60.0, 120.0])[None, :]), axis=1)
    assert np.all(near < 6.0)


def test_turn_count_matches_formula() -> None:
    G = build_graph(disk_cells(k=4))
    outdeg = np.bincount(G.arc_u, minlength=G.n_nodes)
    expected = int(np.sum(outdeg[G.arc_v] - 1))  # every onward arc except the U-turn
    assert len(G.turn_a) == expected


def test_index_of_and_components() -> None:
    cells = disk_cells(k=2)
    G = build_graph(cells)
    assert G.index_of(cells[3])[0] == 3
    assert G.index_of(np.uint64(123))[0] == -1
    far = disk_cells(lat=60.0, lng=10.0, k=1)
    G2 = build_graph(np.concatenate([cells, far]))
    assert len(np.unique(components(G2))) == 2


def test_cells_in_any_order_or_repeated_give_the_same_graph() -> None:
    cells = disk_cells(k=3)
    ref = build_graph(cells)
    rng = np.random.default_rng(7)
    for given in (cells[::-1], rng.permutation(cells), np.concatenate([cells, cells[:5]]), cells.tolist()):
        G = build_graph(given)
        np.testing.assert_array_equal(G.cells, ref.cells)
        np.testing.assert_array_equal(G.arc_u, ref.arc_u)
        np.testing.assert_array_equal(G.turn_b, ref.turn_b)


def test_bad_cells() -> None:
    with pytest.raises(InvalidInputError, match="at least 2"):
        build_graph(disk_cells(k=0))
    mixed = np.concatenate([disk_cells(k=1, res=5), disk_cells(k=1, res=6)])
    with pytest.raises(InvalidInputError, match="resolution"):
        build_graph(mixed)


def test_problem_json_roundtrip(tmp_path) -> None:
    P = make_problem(k=2)
    path = P.write_json(tmp_path / "p.json")
    import json

    from arctic_core.routing.problem import RoutingProblem

    d = json.loads(path.read_text())
    assert set(d) >= {"nodes", "arcs", "turns", "start", "goal", "L_min", "L_max", "W_len"}
    assert len(d["turns"]) == P.n_turns and d["arcs"][0].keys() == {"u", "v", "cost"}
    Q = RoutingProblem.from_json_dict(d)
    np.testing.assert_allclose(Q.arc_cost, P.arc_cost)
    np.testing.assert_allclose(Q.turn_w, P.turn_w)
    assert (Q.start, Q.goal) == (P.start, P.goal)
    with pytest.raises(InvalidInputError, match="export-problem"):
        RoutingProblem.from_json_dict({"nodes": []})
