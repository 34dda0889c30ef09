"""Path recovery: flow order, active-subgraph shortest path, relinking with repaired cells counted."""

from __future__ import annotations

import numpy as np

from arctic_core.routing.model import build_cqm
from arctic_core.routing.recovery import recover_from_arcs, recover_route
from arctic_core.solvers.exact import solve_exact
from factories import make_problem


def _route_arcs(P, nodes):
    return P.arc_index(nodes[:-1], nodes[1:])


def test_flow_recovery_of_exact_route_needs_no_repair():
    P = make_problem(4, seed=1)
    r = solve_exact(P)
    M = build_cqm(P)
    rec = recover_route(M, M.route_sample(r.nodes))
    assert rec.method == "flow" and rec.repaired_cells == 0 and rec.is_solver_route
    assert np.array_equal(rec.nodes, r.nodes)


def test_detached_cycle_is_dropped_and_reported():
    P = make_problem(4, seed=1)
    r = solve_exact(P)
    arcs = list(_route_arcs(P, r.nodes))
    on = np.isin(np.arange(P.n_nodes), r.nodes)
    a = int(np.flatnonzero(~on[P.arc_u] & ~on[P.arc_v])[0])
    u, v = int(P.arc_u[a]), int(P.arc_v[a])
    arcs += [int(P.arc_index(u, v)[0]), int(P.arc_index(v, u)[0])]
    rec = recover_from_arcs(P, arcs)
    assert np.array_equal(rec.nodes, r.nodes)
    assert rec.unused_active_arcs == 2 and rec.is_solver_route


def test_gap_is_relinked_and_marked_as_repair():
    P = make_problem(4, seed=1)
    r = solve_exact(P)
    arcs = _route_arcs(P, r.nodes)
    keep = np.delete(arcs, [len(arcs) // 2, len(arcs) // 2 + 1])  # break the route in the middle
    rec = recover_from_arcs(P, keep)
    assert rec.method == "relinked" and not rec.is_solver_route
    assert rec.inserted_arcs >= 1 and rec.repaired_cells >= 1
    assert rec.nodes[0] == P.start and rec.nodes[-1] == P.goal
    assert any("repair" in n for n in rec.notes)


def test_nothing_active_is_a_full_repair():
    P = make_problem(3, seed=1)
    rec = recover_from_arcs(P, [])
    assert rec.method == "relinked" and rec.repaired_cells == len(rec.nodes)
