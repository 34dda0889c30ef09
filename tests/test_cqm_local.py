"""cqm-local: feasible contiguous water routes from the decomposition, gap reported, never the exact solver's."""

from __future__ import annotations

import itertools

import h3
import numpy as np
import pytest

from arctic_core import solvers as reg
from arctic_core.errors import InvalidInputError
from arctic_core.routing.corridor import restrict_problem, ring_mask
from arctic_core.routing.metrics import evaluate_route
from arctic_core.routing.recovery import recover_route
from arctic_core.solvers import _hierarchy as hier
from arctic_core.solvers import cqm_local
from arctic_core.solvers.exact import solve_exact
from factories import make_problem


def test_hierarchy_levels_and_coarsening():
    P = make_problem(10, seed=1)
    levels = hier.hierarchy(P, 16)
    assert levels[-1] is P and len(levels) >= 3
    assert levels[0].n_nodes <= 16
    res = [hier.resolution(L) for L in levels]
    assert res == list(range(res[0], res[-1] + 1))  # every parent resolution, coarsest first
    C = levels[-2]
    assert C.n_nodes < P.n_nodes and C.n_arcs > 0 and np.all(C.arc_cost > 0)
    assert C.start != C.goal and np.all(C.turn_w >= 0)


def test_window_bqm_ground_state_is_the_window_optimum():
    """The Lagrange multiplier makes the BQM's ground state the subproblem's optimum (checked against exact)."""
    from dwave.samplers import TreeDecompositionSolver

    P = make_problem(4, seed=5)
    R = hier.fewest_hops(P, None)
    sub = restrict_problem(P, ring_mask(P, R, 1))
    S = sub.problem
    inc = evaluate_route(S, np.searchsorted(sub.node_map, R)).objective
    W, bqm, invert = cqm_local.window_bqm(S, 0.55 * inc + 1.0)
    assert bqm.num_variables == len(W.x_labels)  # in-degree rows left out of the BQM: no slack binaries
    sample = invert(TreeDecompositionSolver().sample(bqm).first.sample)
    assert W.cqm.check_feasible(sample)  # feasible for the *full* window CQM, in-degree rows included
    rec = recover_route(W, sample)
    assert rec.is_solver_route and rec.unused_active_arcs == 0
    assert evaluate_route(S, rec.nodes).objective == pytest.approx(solve_exact(S).objective_reported, rel=1e-9)


def test_strip_mask_and_forward_arcs():
    P = make_problem(6, seed=2)
    R = hier.fewest_hops(P, None)
    seg = R[2:9]
    both = cqm_local.strip_mask(P, seg, 0, 1, 0)
    assert np.array_equal(both, ring_mask(P, seg, 1))
    left = cqm_local.strip_mask(P, seg, 0, 2, 1)
    right = cqm_local.strip_mask(P, seg, 0, 2, -1)
    assert left[seg].all() and right[seg].all()
    off = np.flatnonzero((left | right) & ~ring_mask(P, seg, 0))
    assert not np.any(left[off] & right[off])  # the two sides do not overlap off the stretch
    par = cqm_local.strip_mask(P, seg, 1, 3, 1)
    assert par[seg[[0, -1]]].all() and not par[seg[1:-1]].any()  # a parallel corridor, ends kept
    F = hier.forward_arcs(P, P.lat[seg], P.lng[seg], -0.3)
    assert F.n_nodes == P.n_nodes and 0 < F.n_arcs < P.n_arcs
    assert np.all(F.arc_index(F.arc_u, F.arc_v) >= 0) and np.all(F.turn_a < F.n_arcs)


def test_route_is_contiguous_water_feasible_and_never_from_exact(monkeypatch):
    called = []
    monkeypatch.setattr("arctic_core.solvers.exact.solve_exact", lambda *a, **k: called.append(1))
    monkeypatch.setattr(
        "arctic_core.solvers.exact_adapter.solve_exact", lambda *a, **k: called.append(1), raising=False
    )
    P = make_problem(8, seed=3, drop=0.1)
    res = reg.solve(P, "cqm-local", time_limit_s=6)
    assert not called  # the exact solver is never used to make the route
    m = evaluate_route(P, res.nodes)
    cells = P.cell_str(res.nodes)
    assert all(h3.are_neighbor_cells(a, b) for a, b in itertools.pairwise(cells))
    assert m.simple and res.status == "feasible" and not res.optimal
    assert res.raw.get("model_feasible") is True
    assert res.objective_reported == pytest.approx(m.objective, rel=1e-9)
    assert res.raw["windows_by_method"].get("tree", 0) > 0
    top = res.raw["top_level"]
    assert top["best_tabu"] is not None  # tabu found a feasible top-level route
    assert res.solve_seconds < 6


@pytest.mark.parametrize(("k", "seed", "drop"), [(6, 2, 0.0), (10, 1, 0.0)])
def test_gap_to_certified_optimum_is_small(k, seed, drop):
    P = make_problem(k, seed=seed, drop=drop)
    ref = solve_exact(P)
    res = reg.solve(P, "cqm-local", time_limit_s=6)
    gap = evaluate_route(P, res.nodes).objective / ref.objective_reported - 1
    assert gap >= -1e-9  # never below the certified optimum
    assert gap < 0.01  # measured 0.0 % on these disks; the target is 1 %


def test_same_seed_same_route_when_converged():
    P = make_problem(6, seed=7)
    a = reg.solve(P, "cqm-local", time_limit_s=20, seed=3)
    b = reg.solve(P, "cqm-local", time_limit_s=20, seed=3)
    assert a.solve_seconds < 10  # converged well before the budget, so the result is reproducible
    assert np.array_equal(a.nodes, b.nodes)


def test_bad_options_are_clear_errors():
    P = make_problem(3, seed=0)
    with pytest.raises(InvalidInputError, match="min_progress"):
        reg.solve(P, "cqm-local", time_limit_s=2, min_progress=2.0)
    with pytest.raises(InvalidInputError, match="time_limit"):
        reg.solve(P, "cqm-local", time_limit_s=0)


def test_route_rows_check_agrees_with_the_full_check():
    from arctic_core.routing.model import build_cqm

    P = make_problem(4, seed=1)
    M = build_cqm(P)
    route = solve_exact(P).nodes
    sample = M.route_sample(route)
    assert cqm_local.route_rows_feasible(M, sample, route) and M.is_feasible(sample)
    broken = dict(sample)
    a, b = int(route[1]), int(route[2])
    broken[f"x[{a},{b}]"] = 0.0  # drop one arc: flow and link rows break
    assert not cqm_local.route_rows_feasible(M, broken, route) and not M.is_feasible(broken)
