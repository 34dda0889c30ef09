"""The paper's published numbers (Tables solver_perf, ars_quantitative, cqm_budget), to print beside ours."""

from __future__ import annotations

#: Table solver_perf: quadratic terms -> solver -> (best objective, time to optimal s).
SOLVER_PERF = {
    1194: {"gurobi": (-224.0030, 56.0), "cplex": (-224.0031, 372.82), "cqm": (-224.0030, 5.0)},
    1316: {"gurobi": (-208.6590, 116.0), "cplex": (-208.6590, 2682.18), "cqm": (-208.6590, 5.0)},
    1867: {"gurobi": (-237.3735, 5425.154), "cplex": (-137.8564, 146079.36), "cqm": (-237.3735, 5.0)},
}

#: Table ars_quantitative: graph -> rows (solver, nodes, quadratic terms, objective, selected nodes, km,
#: zigzag %, CO2 kg, time s). Our presets small/medium/large stand for the paper's three graphs.
ARS = {
    "small": [
        ("gurobi", 2045, 5596, 1618.8303, 84, 1483.14, 25.77, 741569, 4200),
        ("cplex", 2045, 5596, 1613.0589, 84, 1483.03, 25.78, 741514, 4200),
        ("cqm", 2045, 5596, 1608.4692, 82, 1448.62, 21.81, 724310, 5),
    ],
    "medium": [
        ("gurobi", 5130, 14234, 2583.7516, 174, 3165.44, 34.33, 1582719, 4200),
        ("cplex", 5130, 14234, 2572.5410, 173, 3148.78, 32.40, 1573889, 4200),
        ("cqm", 5130, 14234, 2566.8319, 172, 3130.94, 29.84, 1565471, 15),
    ],
    "large": [
        ("gurobi", 7884, 21959, 5119.9791, 225, 4097.32, 35.88, 2048659, 4200),
        ("cplex", 7884, 21959, 5102.3211, 224, 4079.49, 34.90, 2039746, 4200),
        ("cqm", 7884, 21959, 5028.4132, 222, 4043.29, 32.28, 2021646, 30),
    ],
}
ARS_COLS = ("solver", "nodes", "quadratic_terms", "objective", "selected_nodes", "km", "zigzag_pct", "co2_kg", "time_s")

#: Table cqm_budget: (objective, selected nodes, km, zigzag %, CO2 kg, budget s) on the large graph.
CQM_BUDGET = [
    (5028.4132, 222, 4043.2914, 32.2754, 2021645.71, 30),
    (5028.4132, 222, 4043.2914, 32.2754, 2021645.71, 60),
    (5030.4076, 222, 4043.3109, 32.7742, 2021655.46, 90),
    (5031.7375, 222, 4043.3238, 32.7852, 2021661.91, 120),
    (5028.4132, 222, 4043.2914, 32.2754, 2021645.71, 150),
]
BUDGET_COLS = ("objective", "selected_nodes", "km", "zigzag_pct", "co2_kg", "budget_s")


def solver_perf_rows() -> list[dict[str, object]]:
    """Table solver_perf as rows."""
    return [
        {"quadratic_terms": q, "solver": s, "best_objective": obj, "time_to_optimal_s": t}
        for q, d in SOLVER_PERF.items()
        for s, (obj, t) in d.items()
    ]


def ars_rows(graph: str) -> list[dict[str, object]]:
    """Table ars_quantitative rows of one graph."""
    return [dict(zip(ARS_COLS, r, strict=True)) for r in ARS[graph]]


def budget_rows() -> list[dict[str, object]]:
    """Table cqm_budget as rows."""
    return [dict(zip(BUDGET_COLS, r, strict=True)) for r in CQM_BUDGET]
