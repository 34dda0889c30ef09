"""One contract over every back end: exact optimum on small problems, never below it, clear failure messages."""

from __future__ import annotations

import numpy as np
import pytest

from arctic_core import solvers as reg
from arctic_core.config import Weights
from arctic_core.errors import InfeasibleModelError, InvalidInputError, LicenceLimitError, SolverUnavailableError
from arctic_core.routing.corridor import corridor_reduce
from arctic_core.routing.metrics import evaluate_route
from arctic_core.routing.model import build_cqm
from arctic_core.solvers.exact import solve_exact
from factories import make_problem

AVAILABLE = {name for name, _, ok, _ in reg.available_solvers() if ok}
EXACT_BACKENDS = ["exact", "gurobi", "cplex", "scip"]


def _need(name):
    if name not in AVAILABLE:
        pytest.skip(f"{name} not available here")


@pytest.mark.parametrize("name", [*EXACT_BACKENDS, "cqm-local"])
@pytest.mark.parametrize("seed", [0, 1])
def test_contract_small_problem(name, seed):
    _need(name)
    P = make_problem(2, seed=seed)  # 19 cells: fits every free licence (168 variables)
    ref = solve_exact(P)
    res = reg.solve(P, name, time_limit_s=20)
    m = evaluate_route(P, res.nodes)
    assert m.simple and res.nodes[0] == P.start and res.nodes[-1] == P.goal
    assert res.raw["objective_evaluated"] == pytest.approx(m.objective)
    assert m.objective >= ref.objective_reported * (1 - 1e-9)  # nobody beats the certified optimum
    if res.objective_reported is not None:
        assert res.objective_reported >= ref.objective_reported * (1 - 1e-6)
    if name in EXACT_BACKENDS:
        assert res.optimal and res.status == "optimal"
        assert m.objective == pytest.approx(ref.objective_reported, rel=1e-6)
    if name == "cqm-local":  # tiny: the windows cover the whole graph
        assert m.objective == pytest.approx(ref.objective_reported, rel=1e-6)


@pytest.mark.parametrize("name", ["scip", "cplex"])
def test_length_window_optimum_matches(name):
    _need(name)
    P = make_problem(2, seed=4, weights=Weights(L_min=9, W_len=3.0))
    ref = solve_exact(P)
    res = reg.solve(P, name, time_limit_s=30)
    assert evaluate_route(P, res.nodes).objective == pytest.approx(ref.objective_reported, rel=1e-6)


def test_unknown_solver_lists_installed():
    with pytest.raises(SolverUnavailableError, match="registered: exact"):
        reg.get_solver("quantum-magic")


def test_available_solvers_shape():
    rows = reg.available_solvers()
    assert [r[0] for r in rows] == list(reg.SOLVERS)
    for name, label, ok, reason in rows:
        assert isinstance(label, str) and label
        assert ok == (reason == ""), name


def test_missing_leap_token_is_clear(monkeypatch, tmp_path):
    monkeypatch.delenv("DWAVE_API_TOKEN", raising=False)
    monkeypatch.setenv("DWAVE_CONFIG_FILE", str(tmp_path / "none.conf"))
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    monkeypatch.setenv("HOME", str(tmp_path))
    from arctic_core.solvers.dwave_hybrid import leap_token

    if leap_token():
        pytest.skip("a Leap token is configured on this machine")
    with pytest.raises(SolverUnavailableError, match="DWAVE_API_TOKEN"):
        reg.solve(make_problem(2), "dwave-hybrid", time_limit_s=5)


@pytest.mark.cloud
def test_leap_hybrid_real():
    _need("dwave-hybrid")
    P = make_problem(3)
    res = reg.solve(P, "dwave-hybrid", time_limit_s=5)
    assert evaluate_route(P, res.nodes).objective >= solve_exact(P).objective_reported * (1 - 1e-9)


@pytest.mark.parametrize("name", ["gurobi", "cplex"])
def test_licence_too_small_is_detected_before_solving(name):
    _need(name)
    P = make_problem(6)  # 127 cells, ~1,400 variables: above both free licences
    with pytest.raises(LicenceLimitError) as exc:
        reg.solve(P, name, time_limit_s=5)
    msg = str(exc.value)
    assert "variables" in msg and "corridor" in msg and "licen" in msg.lower()


def test_corridor_makes_it_fit_gurobi():
    _need("gurobi")
    P = make_problem(6, seed=2)
    ref = solve_exact(P)
    cor = corridor_reduce(P, rings=0, reference=ref.nodes, certified_route=ref.nodes)
    assert cor.optimum_inside and cor.kept_cells < P.n_nodes
    if build_cqm(cor.problem).size.variables > 200:
        pytest.skip("corridor still above the pip licence")
    res = reg.solve(cor.problem, "gurobi", time_limit_s=20)
    assert evaluate_route(P, cor.sub.to_parent(res.nodes)).objective == pytest.approx(ref.objective_reported, rel=1e-6)


def test_time_limit_hit_is_reported():
    _need("scip")
    P = make_problem(8, seed=5)
    try:
        res = reg.solve(P, "scip", time_limit_s=0.5)
    except InfeasibleModelError as exc:
        assert "time_limit_s" in str(exc)
    else:
        assert res.status in ("time_limit", "optimal")
        if res.status == "time_limit":
            assert not res.optimal


@pytest.mark.parametrize("name", ["scip", "cplex", "gurobi"])
def test_infeasible_model_is_clear(name):
    _need(name)
    P = make_problem(2, seed=0)
    M = build_cqm(P)
    M.cqm.add_constraint_from_iterable([(M.x_labels[0], 1.0)], ">=", 2.0, label="impossible")
    with pytest.raises(InfeasibleModelError, match="infeasible"):
        reg.solve(P, name, time_limit_s=10, model=M)


def test_bad_time_limit():
    with pytest.raises(InvalidInputError, match="time_limit_s"):
        reg.solve(make_problem(2), "exact", time_limit_s=0)


def test_route_of_exact_backend_matches_solver():
    P = make_problem(3)
    assert np.array_equal(reg.solve(P, "exact", time_limit_s=1).nodes, solve_exact(P).nodes)
