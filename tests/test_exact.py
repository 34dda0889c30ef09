"""Exact solver: certified optimum, length windows resolved over simple paths, budgets, unreachable goals."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from arctic_core.config import Weights
from arctic_core.errors import NoRouteError
from arctic_core.routing.metrics import evaluate_route
from arctic_core.routing.problem import RoutingProblem
from arctic_core.solvers.exact import _cut_loops, solve_exact
from factories import make_problem


def brute_force(P: RoutingProblem) -> tuple[float, list[int]]:
    """Minimum objective over ALL simple start->goal paths: depth-first enumeration, pruned only
    by the (valid) bound "cost so far >= best" since every arc cost is > 0 and Phi_len >= 0."""
    out: dict[int, list[int]] = {}
    for a in range(P.n_arcs):
        out.setdefault(int(P.arc_u[a]), []).append(a)
    turn = {(int(a), int(b)): float(w) for a, b, w in zip(P.turn_a, P.turn_b, P.turn_w, strict=True)}
    best = [np.inf, []]

    def dfs(node: int, last_arc: int, cost: float, path: list[int], seen: set[int]) -> None:
        if cost >= best[0]:
            return
        if node == P.goal:
            total = cost + P.phi_len(len(path) - 1)
            if total < best[0]:
                best[0], best[1] = total, list(path)
            return
        for a in out.get(node, []):
            v = int(P.arc_v[a])
            if v in seen:
                continue
            step = float(P.arc_cost[a]) + (turn[(last_arc, a)] if last_arc >= 0 else 0.0)
            seen.add(v)
            path.append(v)
            dfs(v, a, cost + step, path, seen)
            path.pop()
            seen.discard(v)

    dfs(P.start, -1, 0.0, [P.start], {P.start})
    return float(best[0]), list(best[1])


@pytest.mark.parametrize("seed", range(4))
def test_equals_brute_force(seed: int) -> None:
    P = make_problem(k=2, seed=seed, weights=Weights(W_turn=8.0, W_drift=1.0))
    r = solve_exact(P)
    best, _ = brute_force(P)
    m = evaluate_route(P, r.nodes)
    assert r.optimal and r.status == "optimal"
    assert m.objective == pytest.approx(best, rel=1e-9)
    assert r.objective_reported == pytest.approx(m.objective, rel=1e-12)


def _window(seed: int, kind: str, extra: int, W_len: float, W_turn: float = 5.0) -> RoutingProblem:
    hops = len(solve_exact(make_problem(k=2, seed=seed)).nodes) - 1
    w = (Weights(L_min=hops + extra, W_len=W_len, W_turn=W_turn) if kind == "min"
         else Weights(L_max=max(1, hops - extra), W_len=W_len, W_turn=W_turn))
    return make_problem(k=2, seed=seed, weights=w)


@pytest.mark.parametrize(("seed", "kind", "extra", "W_len"), [
    (3, "min", 2, 50.0), (3, "max", 1, 5.0), (0, "min", 4, 50.0), (0, "min", 8, 50.0), (1, "min", 8, 2.0),
    (2, "min", 6, 50.0), (4, "min", 8, 10.0), (5, "min", 6, 50.0), (2, "max", 2, 3.0),
])
def test_window_certified_optimum_equals_brute_force(seed: int, kind: str, extra: int, W_len: float) -> None:
    """With an active window the route is the certified optimum over simple paths (brute force), never a bound."""
    P = _window(seed, kind, extra, W_len)
    r = solve_exact(P)
    best, _ = brute_force(P)
    m = evaluate_route(P, r.nodes)
    assert r.optimal and r.status == "optimal" and m.simple
    assert m.objective == pytest.approx(best, rel=1e-9)
    assert r.bound == pytest.approx(best, rel=1e-9) and r.gap == 0.0
    assert r.notes and "length window" in r.notes[0]


def test_window_resolves_a_looping_walk_bound() -> None:
    """The hop-indexed walk bound loops here; the elementary search still certifies the brute-force optimum."""
    P = _window(0, "min", 6, 50.0, W_turn=0.5)
    r = solve_exact(P)
    el = r.raw["elementary"]
    assert el["relaxations"] >= 1 and el["critical_cells"] >= 1
    assert "revisits a cell" in r.notes[-1] and "certified" in r.notes[-1]
    walk_bound = float(r.notes[-1].split("the walk bound ")[1].split()[0])
    best, path = brute_force(P)
    assert walk_bound < best * (1 - 1e-6)  # the walk bound alone was not tight
    assert r.optimal and r.objective_reported == pytest.approx(best, rel=1e-9)
    assert len(np.unique(r.nodes)) == len(r.nodes) == len(path)


def test_budget_exhausted_reports_bound_best_route_and_gap() -> None:
    """Out of time: status "bound", a simple route, a valid lower bound and the gap between them."""
    P = _window(0, "min", 8, 50.0, W_turn=0.5)
    r = solve_exact(P, time_limit_s=1e-9)
    best, _ = brute_force(P)
    m = evaluate_route(P, r.nodes)
    assert r.status == "bound" and not r.optimal and m.simple
    assert r.bound <= best + 1e-9 <= m.objective + 2e-9
    assert r.objective_reported == pytest.approx(m.objective, rel=1e-12)
    assert r.gap == pytest.approx((m.objective - r.bound) / m.objective, rel=1e-9) and r.gap > 0
    assert "time limit" in r.notes[-1]


def test_pure_python_kernels_give_the_same_optimum(monkeypatch) -> None:
    """Without numba the same search code runs in Python and certifies the same optimum."""
    from arctic_core.solvers import _elementary

    P = _window(2, "min", 6, 50.0)
    fast = solve_exact(P)
    monkeypatch.setenv("ARCTIC_ROUTE_NO_NUMBA", "1")
    monkeypatch.setattr(_elementary, "_KERNELS", {})
    slow = solve_exact(P)
    assert slow.raw["elementary"]["compiled"] is False and fast.raw["elementary"]["compiled"] is True
    assert slow.optimal and fast.optimal
    assert slow.objective_reported == pytest.approx(fast.objective_reported, rel=1e-12)


def test_unreachable_goal_explains_why() -> None:
    P = make_problem(k=2)
    far = make_problem(k=1, lat=60.0, lng=10.0)
    from arctic_core.grid.graph import build_graph
    from arctic_core.routing.assemble import graph_to_problem

    cells = np.concatenate([P.cells, far.cells])
    G = build_graph(cells)
    vals = {"thickness_m": np.zeros(G.n_nodes), "conc_frac": np.zeros(G.n_nodes)}
    from arctic_core.routing.costs import derive_thresholds

    Q = graph_to_problem(G, vals, start=0, goal=int(G.index_of(far.cells[0])[0]), weights=Weights(),
                         thresholds=derive_thresholds(vals))
    with pytest.raises(NoRouteError, match="separate water bodies"):
        solve_exact(Q)


def test_cut_loops() -> None:
    assert _cut_loops(np.array([0, 1, 2, 3, 1, 4, 5, 2, 6])).tolist() == [0, 1, 4, 5, 2, 6]
    assert _cut_loops(np.array([0, 1, 2])).tolist() == [0, 1, 2]


def test_revisit_to_dodge_a_turn_is_resolved() -> None:
    """The plain optimal walk loops round cell 1 to dodge a sharp turn (a lower bound only); the elementary
    search certifies the only simple route, 0-1-4, with its sharp turn."""
    # arcs (sorted): 0->1, 1->2, 1->4, 2->3, 3->1 ; turn 0->1->4 is very expensive
    au, av = np.array([0, 1, 1, 2, 3]), np.array([1, 2, 4, 3, 1])
    ta, tb, tw = np.array([0, 0, 1, 3, 4, 4]), np.array([1, 2, 3, 4, 1, 2]), np.array([0, 100, 0, 0, 0, 0.0])
    P = RoutingProblem(cells=np.arange(5, dtype=np.uint64) + np.uint64(0x85000000), lat=np.zeros(5), lng=np.zeros(5),
                       arc_u=au, arc_v=av, arc_cost=np.ones(5), arc_km=np.ones(5), turn_a=ta, turn_b=tb, turn_w=tw,
                       start=0, goal=4)
    r = solve_exact(P)
    assert r.optimal and r.status == "optimal" and r.gap == 0.0
    assert r.nodes.tolist() == [0, 1, 4] and r.objective_reported == pytest.approx(102.0)
    assert r.bound == pytest.approx(102.0)
    assert "the walk bound 5 revisits a cell" in r.notes[-1] and "certified" in r.notes[-1]


def test_beats_random_paths() -> None:
    P = make_problem(k=4, seed=11)
    r = solve_exact(P)
    opt = evaluate_route(P, r.nodes).objective
    rng = np.random.default_rng(0)
    G = nx.DiGraph()
    G.add_weighted_edges_from(zip(P.arc_u.tolist(), P.arc_v.tolist(), rng.uniform(0.1, 10, P.n_arcs), strict=True))
    for _ in range(30):
        for u, v in G.edges:
            G[u][v]["weight"] = rng.uniform(0.1, 10)
        path = nx.shortest_path(G, P.start, P.goal, weight="weight")
        assert evaluate_route(P, path).objective >= opt - 1e-9


@pytest.mark.parametrize("seed", range(6))
def test_compiled_kernel_equals_scipy_search(seed: int, monkeypatch) -> None:
    """The numba A* and the SciPy reduced-cost Dijkstra certify the same optimum."""
    from arctic_core.solvers import _astar_kernel, exact

    P = make_problem(k=6, seed=seed, weights=Weights(W_turn=float(seed * 3), W_drift=1.0))
    assert _astar_kernel.available()
    monkeypatch.setattr(exact, "KERNEL_MIN_TURNS", 0)
    fast = solve_exact(P)
    monkeypatch.setattr(_astar_kernel, "available", lambda: False)
    monkeypatch.setattr(_astar_kernel, "loaded", lambda: False)
    slow = solve_exact(P)
    assert fast.optimal and slow.optimal
    assert fast.objective_reported == pytest.approx(slow.objective_reported, rel=1e-12)


def test_kernel_warm_up_makes_it_the_default(monkeypatch) -> None:
    from arctic_core.solvers import _astar_kernel, exact

    assert _astar_kernel.warm_up() and _astar_kernel.loaded()
    P = make_problem(k=3, seed=1)
    called = []
    real = _astar_kernel.astar
    monkeypatch.setattr(_astar_kernel, "astar", lambda *a: called.append(1) or real(*a))
    assert P.n_turns < exact.KERNEL_MIN_TURNS and solve_exact(P).optimal and called


def _iced_problem(thick_fn, limit: float, k: int = 4):
    from arctic_core.grid.graph import build_graph
    from arctic_core.routing.assemble import graph_to_problem
    from arctic_core.routing.costs import derive_thresholds
    from factories import disk_cells

    G = build_graph(disk_cells(k=k))
    thick = thick_fn(G)
    vals = {"thickness_m": thick, "conc_frac": np.clip(thick, 0, 1)}
    P = graph_to_problem(G, vals, start=int(np.argmin(G.lng)), goal=int(np.argmax(G.lng)),
                         weights=Weights(max_thick_m=limit), thresholds=derive_thresholds(vals))
    return G, thick, P


def test_ice_limit_closes_arcs_and_keeps_turns_consistent() -> None:
    rng = np.random.default_rng(0)
    G, thick, P = _iced_problem(lambda G: rng.uniform(0, 1.0, G.n_nodes), 0.9, k=2)
    assert P.meta["ice_limit"]["closed_arcs"] == int(np.sum(np.maximum(thick[G.arc_u], thick[G.arc_v]) > 0.9))
    assert P.n_arcs < len(G.arc_u)
    assert np.all(P.arc_v[P.turn_a] == P.arc_u[P.turn_b]) and np.all(P.arc_u[P.turn_a] != P.arc_v[P.turn_b])
    r = solve_exact(P)
    assert r.optimal
    route = r.nodes
    assert np.all(np.maximum(thick[route[:-1]], thick[route[1:]]) <= 0.9)
    assert evaluate_route(P, route).objective == pytest.approx(brute_force(P)[0], rel=1e-9)


def test_ice_wall_is_reported_as_ice_blocked() -> None:
    def wall(G):
        mid = float(np.median(G.lng))
        return np.where(np.abs(G.lng - mid) < 0.5, 2.5, 0.1)

    _, _, P = _iced_problem(wall, 1.0)
    assert P.meta["ice_limit"]["connected_without_limit"]
    with pytest.raises(NoRouteError, match=r"ice-blocked.*max_thick_m = 1 m"):
        solve_exact(P)
    _, _, open_water = _iced_problem(wall, 3.0)  # a limit above the wall leaves it passable
    assert solve_exact(open_water).optimal
