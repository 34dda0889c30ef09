"""The CQM builder: sizes per family (no solving), energy of the exact route = evaluator objective, feasibility."""

from __future__ import annotations

import numpy as np
import pytest

from arctic_core.config import Weights
from arctic_core.errors import InvalidInputError
from arctic_core.routing.metrics import evaluate_route
from arctic_core.routing.model import Pruning, build_cqm
from arctic_core.solvers.exact import solve_exact
from factories import make_problem


def test_sizes_per_family_full_disk():
    P = make_problem(3)  # 37 cells: 19 interior with 6 arcs, 18 on the rim
    M = build_cqm(P)
    s = M.size
    assert s.arcs == P.n_arcs == 180
    assert s.binary == 180 and s.real == 180 and s.integer == 0
    assert s.quadratic_terms == P.n_turns == 750
    fam = s.constraints_by_family
    assert fam["flow"] == 37 and fam["link"] == 180
    assert fam["in"] == 37 and fam["out"] == 37  # every cell has >= 2 neighbours
    assert fam["len"] == fam["mtz"] == fam["noturn"] == 0
    assert s.constraints == sum(fam.values()) == len(M.cqm.constraints)
    assert s.variables == len(M.cqm.variables)
    assert M.x_labels[0].startswith("x[") and "flow[0]" in M.cqm.constraints


def test_length_window_adds_slacks_and_cycle_cuts():
    P = make_problem(3, weights=Weights(L_min=20, L_max=30, W_len=5.0))
    M = build_cqm(P)
    assert M.length_slacks == ("len_short", "len_over")
    assert M.size.integer == 2 + P.n_nodes  # two slacks + MTZ orders
    assert M.cycle_cuts and M.size.constraints_by_family["mtz"] == int(np.sum(P.arc_v != P.start))
    assert M.size.constraints_by_family["len"] == 2


@pytest.mark.parametrize(
    "weights",
    [Weights(W_drift=2.0), Weights(L_min=25, W_len=3.0), Weights(L_max=6, W_len=2.0), Weights(W_turn=50.0)],
)
@pytest.mark.parametrize("flow", ["REAL", "BINARY", "NONE"])
def test_exact_route_energy_equals_evaluator_and_is_feasible(weights, flow):
    P = make_problem(4, seed=2, weights=weights)
    r = solve_exact(P)
    M = build_cqm(P, flow_vartype=flow)
    sample = M.route_sample(r.nodes)
    assert M.is_feasible(sample)
    assert M.energy(sample) == pytest.approx(evaluate_route(P, r.nodes).objective, rel=1e-9)


def test_pruning_counts_and_route_check():
    P = make_problem(5, seed=1)
    r = solve_exact(P)
    full = build_cqm(P)
    turns = build_cqm(P, pruning=Pruning(max_turn_deg=90))
    assert turns.size.quadratic_terms < full.size.quadratic_terms
    assert turns.size.constraints_by_family["noturn"] == full.size.quadratic_terms - turns.size.quadratic_terms
    band = build_cqm(P, pruning=Pruning(band_nodes=tuple(r.nodes.tolist()), band_rings=1))
    assert band.size.nodes < full.size.nodes and band.contains_route(r.nodes)
    s = band.route_sample(r.nodes)
    assert band.is_feasible(s)
    assert band.energy(s) == pytest.approx(r.objective_reported, rel=1e-9)
    back = build_cqm(P, pruning=Pruning(max_backtrack_km=0.0))
    assert back.size.arcs < full.size.arcs


def test_bad_options_are_clear():
    P = make_problem(2)
    with pytest.raises(InvalidInputError, match="flow_vartype"):
        build_cqm(P, flow_vartype="FLOAT")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="max_turn_deg"):
        Pruning(max_turn_deg=270)
