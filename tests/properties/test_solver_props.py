"""Properties on random small hex graphs: exact = brute force (with and without length windows), CQM cost >= the
certified optimum, cqm-local routes valid."""

from __future__ import annotations

import itertools

import h3
import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from arctic_core import solvers as reg
from arctic_core.config import Weights
from arctic_core.grid.graph import components
from arctic_core.routing.metrics import evaluate_route
from arctic_core.routing.model import build_cqm
from arctic_core.solvers.exact import solve_exact
from factories import make_problem

SETTINGS = settings(
    max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much]
)


def _all_simple_paths(P, limit=3_000):
    out, stack = [], [(P.start, [P.start])]
    while stack and len(out) < limit:
        u, path = stack.pop()
        if u == P.goal:
            out.append(path)
            continue
        for v in P.arc_v[P.arc_ptr[u] : P.arc_ptr[u + 1]].tolist():
            if v not in path:
                stack.append((v, [*path, v]))
    return out


def _connected(P) -> bool:
    labels = components(P)
    return bool(labels[P.start] == labels[P.goal])


@SETTINGS
@given(seed=st.integers(0, 10_000), k_drop=st.sampled_from([(1, 0.0), (2, 0.3), (2, 0.45)]))
def test_exact_equals_brute_force(seed, k_drop):
    P = make_problem(k_drop[0], seed=seed, drop=k_drop[1])
    assume(_connected(P))  # a disconnected start/goal is test_exact's NoRouteError case, not this property
    ref = solve_exact(P)
    paths = _all_simple_paths(P)
    assume(len(paths) < 3_000)  # enumeration complete
    costs = [evaluate_route(P, p).objective for p in paths]
    assert ref.optimal
    assert abs(ref.objective_reported - min(costs)) <= 1e-9 * min(costs)
    rng = np.random.default_rng(seed)
    for k in rng.integers(0, len(costs), size=min(5, len(costs))):
        assert ref.objective_reported <= costs[int(k)] + 1e-9


def _best_simple(P) -> float:
    """Minimum objective over every simple start->goal path: depth-first, pruned by "cost so far >= best" (valid:
    arc costs > 0, turn weights and Phi_len >= 0)."""
    turn = {(int(a), int(b)): float(w) for a, b, w in zip(P.turn_a, P.turn_b, P.turn_w, strict=True)}
    best = [np.inf]

    def dfs(node: int, last: int, cost: float, hops: int, seen: set[int]) -> None:
        if cost >= best[0]:
            return
        if node == P.goal:
            best[0] = min(best[0], cost + P.phi_len(hops))
            return
        for a in range(P.arc_ptr[node], P.arc_ptr[node + 1]):
            v = int(P.arc_v[a])
            if v in seen or (last >= 0 and (last, a) not in turn):
                continue
            seen.add(v)
            dfs(v, a, cost + float(P.arc_cost[a]) + (turn[(last, a)] if last >= 0 else 0.0), hops + 1, seen)
            seen.discard(v)

    dfs(P.start, -1, 0.0, 0, {P.start})
    return float(best[0])


@SETTINGS
@given(seed=st.integers(0, 10_000), drop=st.sampled_from([0.0, 0.3]), extra=st.integers(-3, 8),
       W_len=st.sampled_from([0.5, 5.0, 50.0]), W_turn=st.sampled_from([0.0, 5.0, 40.0]))
def test_exact_with_length_window_equals_brute_force(seed, drop, extra, W_len, W_turn):
    """Any active window (L_min above or L_max below the plain optimum): the certified optimum over simple paths."""
    P0 = make_problem(2, seed=seed, drop=drop)
    assume(_connected(P0))
    hops = len(solve_exact(P0).nodes) - 1
    assume(extra != 0 and hops + extra >= 1)
    w = Weights(L_min=hops + extra, W_len=W_len, W_turn=W_turn) if extra > 0 else Weights(
        L_max=hops + extra, W_len=W_len, W_turn=W_turn)
    P = make_problem(2, seed=seed, drop=drop, weights=w)
    ref = solve_exact(P)
    best = _best_simple(P)
    assert ref.optimal and ref.status == "optimal"
    assert abs(ref.objective_reported - best) <= 1e-9 * best
    assert evaluate_route(P, ref.nodes).simple


@SETTINGS
@given(seed=st.integers(0, 10_000))
def test_cqm_cost_at_least_dijkstra(seed):
    P = make_problem(3, seed=seed)
    ref = solve_exact(P)
    M = build_cqm(P, flow_vartype="NONE")
    rng = np.random.default_rng(seed)
    # random valid routes: sample as model points, they must be feasible and cost >= the optimum
    for _ in range(3):
        path = [P.start]
        seen = {P.start}
        while path[-1] != P.goal and len(path) < 60:
            nb = [v for v in P.arc_v[P.arc_ptr[path[-1]] : P.arc_ptr[path[-1] + 1]].tolist() if v not in seen]
            if not nb:
                break
            v = int(rng.choice(nb))
            path.append(v)
            seen.add(v)
        if path[-1] != P.goal:
            continue
        s = M.route_sample(path)
        assert M.is_feasible(s)
        assert M.energy(s) >= ref.objective_reported - 1e-9


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000))
def test_cqm_local_route_is_contiguous_water(seed):
    P = make_problem(4, seed=seed, drop=0.15)
    assume(_connected(P))
    ref = solve_exact(P)
    res = reg.solve(P, "cqm-local", time_limit_s=2)
    cells = P.cell_str(res.nodes)
    assert set(res.nodes.tolist()) <= set(range(P.n_nodes))  # only sea cells of the problem
    assert all(h3.are_neighbor_cells(a, b) for a, b in itertools.pairwise(cells))
    assert evaluate_route(P, res.nodes).objective >= ref.objective_reported - 1e-9
