"""The synthetic MIQP generator: determinism, exact term counts, binding constraints, every back end vs brute force."""

from __future__ import annotations

import numpy as np
import pytest

from arctic_core.errors import InvalidInputError
from arctic_core.experiments.synthetic import PAPER_SIZES, SyntheticSpec, binaries_for_terms, brute_force, make_instance
from arctic_core.solvers import solve_cqm, unavailable_reason
from arctic_core.solvers.cqm_local import complete_slacks

TINY = SyntheticSpec(n_quadratic=28, seed=3)  # 8 binaries, every pair a term: 256 assignments


def test_seeded_determinism():
    a, b = make_instance(TINY), make_instance(TINY)
    for f in ("c", "Q", "w", "R"):
        assert np.array_equal(getattr(a, f), getattr(b, f))
    assert (a.T1, a.T2, a.slack_penalty, a.L, a.U) == (b.T1, b.T2, b.slack_penalty, b.L, b.U)
    c = make_instance(SyntheticSpec(n_quadratic=28, seed=4))
    assert not np.array_equal(a.Q, c.Q)


@pytest.mark.parametrize("q", [*PAPER_SIZES, 10, 300])
def test_exact_quadratic_term_counts(q):
    inst = make_instance(SyntheticSpec(n_quadratic=q, seed=0))
    assert inst.n_quadratic == q
    assert inst.n == binaries_for_terms(q)
    assert inst.n * (inst.n - 1) // 2 >= q > (inst.n - 1) * (inst.n - 2) // 2
    cqm = inst.to_cqm()
    assert cqm.objective.num_interactions == q
    assert len(cqm.variables) == inst.n + 2 and len(cqm.constraints) == 4


def test_paper_sizes_are_the_measured_binaries():
    assert [binaries_for_terms(q) for q in PAPER_SIZES] == [50, 52, 62]


def test_sparse_q_on_more_binaries():
    inst = make_instance(SyntheticSpec(n_quadratic=50, n=20, seed=0))
    assert inst.n == 20 and inst.n_quadratic == 50
    with pytest.raises(InvalidInputError):
        SyntheticSpec(n_quadratic=50, n=5)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_constraints_bind(seed):
    inst = make_instance(SyntheticSpec(n_quadratic=36, seed=seed))  # 9 binaries
    opt, _ = brute_force(inst)
    assert brute_force(inst, drop=("c1",))[0] < opt - 1e-9  # dropping either constraint changes the optimum
    assert brute_force(inst, drop=("c2",))[0] < opt - 1e-9
    s1, s2 = inst.slacks(inst.x0)  # the unconstrained descent point violates both
    assert s1 > 0 and s2 > 0


def test_cqm_energy_equals_miqp_objective():
    inst = make_instance(TINY)
    cqm = inst.to_cqm()
    rng = np.random.default_rng(0)
    for _ in range(20):
        x = (rng.random(inst.n) < 0.5).astype(int)
        sample = inst.sample(x)
        feasible = bool(inst.L <= x.sum() <= inst.U)
        assert cqm.check_feasible(sample) == feasible
        if feasible:
            assert cqm.objective.energy(sample) == pytest.approx(float(inst.objective(x)), abs=1e-9)
        else:
            assert inst.objective(x) == np.inf
        assert complete_slacks(cqm, {k: v for k, v in sample.items() if k.startswith("x")}) == pytest.approx(sample)


BACKENDS = ["gurobi", "cplex", "scip", "cqm-local"]


@pytest.mark.parametrize("backend", BACKENDS)
def test_every_backend_matches_brute_force(backend):
    why = unavailable_reason(backend)
    if why:
        pytest.skip(why)
    inst = make_instance(TINY)
    opt, _ = brute_force(inst)
    res = solve_cqm(inst.to_cqm(), backend, time_limit_s=20 if backend != "cqm-local" else 1.5)
    x = inst.x_from_sample(res.sample)
    assert float(inst.objective(x)) == pytest.approx(opt, abs=1e-6)
    assert res.objective_reported == pytest.approx(opt, abs=1e-5)
    if backend != "cqm-local":
        assert res.optimal and res.status == "optimal"
        assert res.trajectory and res.time_to_best_s <= res.solve_seconds + 1e-9
    else:
        assert not res.optimal and res.bound is None


def test_licence_is_checked_and_stated():
    if unavailable_reason("gurobi"):
        pytest.skip("gurobi not available")
    res = solve_cqm(make_instance(TINY).to_cqm(), "gurobi", time_limit_s=10)
    assert "licence accepts 10 variables" in res.licence


def test_bad_inputs():
    with pytest.raises(InvalidInputError):
        SyntheticSpec(n_quadratic=0)
    with pytest.raises(InvalidInputError):
        solve_cqm(make_instance(TINY).to_cqm(), "scip", time_limit_s=0)
    assert "unknown back end" in unavailable_reason("nope")
    with pytest.raises(InvalidInputError):
        brute_force(make_instance(SyntheticSpec(n_quadratic=300)))
