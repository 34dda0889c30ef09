"""The evaluator: known-answer metrics and rejection of invalid routes."""

from __future__ import annotations

import numpy as np
import pytest
from pyproj import Geod

from arctic_core.config import Weights
from arctic_core.errors import InvalidInputError
from arctic_core.routing.metrics import evaluate_route
from arctic_core.solvers.exact import solve_exact
from factories import make_problem

SPHERE = Geod(a=6_371_000.0, b=6_371_000.0)


def test_haversine_against_a_hand_computed_case() -> None:
    from arctic_core import geo

    # a quarter of the equator and one degree of a meridian on the R = 6371 km sphere
    assert float(geo.haversine_km(0.0, 0.0, 0.0, 90.0)) == pytest.approx(np.pi / 2 * 6371.0, rel=1e-12)
    assert float(geo.haversine_km(70.0, 10.0, 71.0, 10.0)) == pytest.approx(np.pi / 180 * 6371.0, rel=1e-12)


def test_metrics_known_values() -> None:
    P = make_problem(k=3, seed=2, weights=Weights(L_max=3, W_len=2.0))
    r = solve_exact(P)
    m = evaluate_route(P, r.nodes)
    v = r.nodes
    _, _, dist_m = SPHERE.inv(P.lng[v[:-1]], P.lat[v[:-1]], P.lng[v[1:]], P.lat[v[1:]])
    km = float(np.sum(dist_m)) / 1000.0  # independent: pyproj's geodesic on the R = 6371 km sphere
    assert m.km == pytest.approx(km, rel=1e-9)
    assert m.co2_kg == pytest.approx(km * 50_000 * 10 / 1000)  # 500 kg per km
    assert m.selected_nodes == len(v) and m.n_arcs == len(v) - 1
    assert m.terms["len"] == pytest.approx(2.0 * max(0, m.n_arcs - 3) ** 2)
    parts = sum(val for key, val in m.terms.items())
    assert m.objective == pytest.approx(parts)
    assert m.cells[0] == P.cell_str(P.start)[0] and m.simple


def test_zigzag_straight_and_turning() -> None:
    P = make_problem(k=3, seed=0)
    r = solve_exact(P)
    m = evaluate_route(P, r.nodes)
    v = r.nodes
    # independent: arrival heading at j = pyproj's back azimuth of (i -> j) + 180, departure = azimuth of (j -> k)
    _, back, _ = SPHERE.inv(P.lng[v[:-2]], P.lat[v[:-2]], P.lng[v[1:-1]], P.lat[v[1:-1]])
    dep, _, _ = SPHERE.inv(P.lng[v[1:-1]], P.lat[v[1:-1]], P.lng[v[2:]], P.lat[v[2:]])
    c = np.cos(np.radians(np.asarray(dep) - (np.asarray(back) + 180.0)))
    assert m.zigzag_sum == pytest.approx(float(np.sum(1 - c)), rel=1e-6, abs=1e-9)
    assert m.zigzag_pct == pytest.approx(100 * m.zigzag_sum / (len(r.nodes) - 2))


def test_rejects_invalid_routes() -> None:
    P = make_problem(k=2)
    r = solve_exact(P)
    with pytest.raises(InvalidInputError, match="from the start"):
        evaluate_route(P, r.nodes[1:])
    with pytest.raises(InvalidInputError, match="at least 2"):
        evaluate_route(P, [P.start])
    with pytest.raises(InvalidInputError, match="not an arc"):
        evaluate_route(P, [P.start, P.goal])
    # a U-turn is not a turn of the model
    n = r.nodes.tolist()
    with pytest.raises(InvalidInputError, match="turns back"):
        evaluate_route(P, [n[0], n[1], n[0], *n[1:]])
