"""Cost model: thresholds, penalties, arc terms, turn weights (known answers)."""

from __future__ import annotations

import numpy as np
import pytest

from arctic_core.config import ConcDirection, Weights
from arctic_core.routing import costs


def test_thresholds_percentile_of_ice_covered() -> None:
    thick = np.array([0.0, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    conc = np.array([0.0, 0.0, 0.5, 0.6, 0.7, 0.8, 0.9])
    th = costs.derive_thresholds({"thickness_m": thick, "conc_frac": conc}, percentile=50, missing=frozenset())
    t = th.by_var["thickness_m"]
    assert t.warn == pytest.approx(0.3) and t.bound == pytest.approx(0.5) and t.n_values == 5 and t.active
    c = th.by_var["conc_frac"]
    assert c.warn == pytest.approx(0.7) and c.bound == pytest.approx(0.9) and c.direction == "above"
    assert not th.by_var["age_yr"].active and not th.by_var["snow_m"].active
    assert any("term off" in line for line in th.lines())


def test_paper_conc_direction_penalises_low() -> None:
    conc = np.array([0.2, 0.4, 0.6, 0.8, 1.0])
    th = costs.derive_thresholds({"conc_frac": conc, "thickness_m": np.ones(5)}, percentile=75,
                                 conc_direction=ConcDirection.PAPER)
    c = th.by_var["conc_frac"]
    assert c.direction == "below" and c.bound == pytest.approx(0.2) and c.warn == pytest.approx(0.4)
    p = costs.penalty(np.array([0.2, 0.3, 0.4, 0.9]), c)
    np.testing.assert_allclose(p, [1.0, 0.5, 0.0, 0.0])


def test_penalty_known_values_and_guards() -> None:
    th = costs.Threshold("thickness_m", warn=0.5, bound=1.0, percentile=75, direction="above", n_values=10, active=True)
    np.testing.assert_allclose(costs.penalty([0.0, 0.5, 0.75, 1.0, 2.0, np.nan], th), [0, 0, 0.5, 1, 1, 0])
    flat = costs.derive_thresholds({"thickness_m": np.full(4, 0.3), "conc_frac": np.full(4, 0.9)})
    assert not flat.by_var["thickness_m"].active  # max == warn: division guarded, term off
    np.testing.assert_array_equal(costs.penalty([0.3, 0.3], flat.by_var["thickness_m"]), [0, 0])


def test_missing_variable_switches_term_off() -> None:
    th = costs.derive_thresholds({"thickness_m": np.linspace(0, 1, 9), "conc_frac": np.linspace(0, 1, 9),
                                  "age_yr": np.linspace(0, 3, 9)}, missing=frozenset({"age_yr"}))
    assert not th.by_var["age_yr"].active


def _line(n: int = 3) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    lat = np.array([70.0, 70.0, 70.0])[:n]
    lng = np.array([150.0, 151.0, 152.0])[:n]
    u = np.array([0, 1, 1, 2])
    v = np.array([1, 0, 2, 1])
    return lat, lng, u, v


def test_arc_cost_terms_sum_and_geometry() -> None:
    lat, lng, u, v = _line()
    vals = {"thickness_m": np.array([0.0, 1.0, 0.0]), "conc_frac": np.array([0.0, 0.0, 0.0])}
    th = costs.derive_thresholds({"thickness_m": np.array([0.0, 0.5, 1.0]), "conc_frac": np.zeros(3)}, percentile=50)
    w = Weights(K_safety=10, W_thick=1, W_side=3, W_lat=2, W_dist=1, H=0.5)
    ac = costs.arc_costs(lat, lng, u, v, vals, start=0, goal=2, weights=w, thresholds=th)
    total = sum(ac.terms.values())
    np.testing.assert_allclose(total, ac.total)
    # every arc touches cell 1 (thickness 1.0 = max): p_thick = 1 -> ice term 10
    np.testing.assert_allclose(ac.terms["ice"], 10.0)
    # along the parallel from start to goal: lambda ~ 0 forward, ~2 backward
    assert ac.penalties["lambda"][0] < 0.01 and ac.penalties["lambda"][1] > 1.99
    assert np.all(ac.penalties["sigma"] < 0.02)
    assert ac.terms["dist"][0] == pytest.approx(38.1, rel=0.01)  # 1 deg of longitude at 70N
    assert np.all(ac.total > 0)


def test_drift_against_travel() -> None:
    lat, lng, u, v = _line()
    east = {"thickness_m": np.zeros(3), "conc_frac": np.zeros(3), "drift_u_ms": np.full(3, 0.2),
            "drift_v_ms": np.zeros(3)}
    th = costs.derive_thresholds(east)
    ac = costs.arc_costs(lat, lng, u, v, east, start=0, goal=2, weights=Weights(W_drift=10), thresholds=th)
    d = ac.penalties["drift_against_ms"]
    assert d[0] == pytest.approx(0.0, abs=0.01)  # going east with an eastward drift
    assert d[1] == pytest.approx(0.2, rel=0.02)  # going west against it
    assert ac.terms["drift"][1] == pytest.approx(2.0, rel=0.02)
    off = costs.arc_costs(lat, lng, u, v, east, start=0, goal=2, weights=Weights(), thresholds=th)
    np.testing.assert_array_equal(off.terms["drift"], 0.0)  # W_drift = 0 is the paper's equation


def test_turn_weights() -> None:
    np.testing.assert_allclose(costs.turn_weights(np.array([1.0, 0.5, -0.5, -1.0]), Weights(W_turn=4)),
                               [0.0, 2.0, 6.0, 8.0])
