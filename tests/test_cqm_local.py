"""cqm-local: feasible contiguous water routes from the decomposition, gap reported, never the exact solver's."""

from __future__ import annotations

import itertools

import h3
import numpy as np
import pytest
from factories import make_problem

from arctic_core import solvers as reg
from arctic_core.metrics import evaluate_route
from arctic_core.solvers import cqm_local
from arctic_core.solvers.exact import solve_exact


def test_hierarchy_levels_and_coarsening():
    P = make_problem(10, seed=1)
    levels = cqm_local._hierarchy(P, 40)
    assert levels[-1] is P and len(levels) >= 2
    assert levels[0].n_nodes <= 40
    C = levels[-2]
    assert C.n_nodes < P.n_nodes and C.n_arcs > 0 and np.all(C.arc_cost > 0)


def test_route_is_contiguous_water_and_close(monkeypatch):
    called = []
    monkeypatch.setattr("arctic_core.solvers.exact.solve_exact", lambda *a, **k: called.append(1))
    P = make_problem(8, seed=3, drop=0.1)
    res = reg.solve(P, "cqm-local", time_limit_s=8)
    assert not called  # the exact solver is never used to make the route
    m = evaluate_route(P, res.nodes)
    cells = P.cell_str(res.nodes)
    assert all(h3.are_neighbor_cells(a, b) for a, b in itertools.pairwise(cells))
    assert m.simple and res.status == "feasible" and not res.optimal
    assert res.raw.get("model_feasible") is True
    assert res.objective_reported == pytest.approx(m.objective, rel=1e-9)


def test_gap_on_medium_disk_is_reported():
    P = make_problem(6, seed=2)
    ref = solve_exact(P)
    res = reg.solve(P, "cqm-local", time_limit_s=6)
    gap = evaluate_route(P, res.nodes).objective / ref.objective_reported - 1
    assert gap >= -1e-9
    assert gap < 0.15  # measured ~0-5 % on these disks; a regression guard, not the target
