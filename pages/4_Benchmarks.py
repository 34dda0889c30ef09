"""Benchmarks: the latest results of the paper's four experiments (tables, figures) and a button to rerun them."""

from __future__ import annotations

import pandas as pd
import streamlit as st

from arctic_core.experiments import (
    common,
    figures,
    paper,
)
from arctic_core.experiments.routing_runs import ROUTE_COLS
from ui import page

page.setup()

st.markdown("#### Benchmarks: the paper's experiments, rerun here")
st.caption(
    "Latest files in the results folder (`benchmarks/results/` in a checkout; written by `arctic-route bench ...` "
    "or the button below). "
    "Times are wall-clock on a shared 2-core machine; see docs/benchmarks.md for how ours differ."
)


def table(rows: list[dict], cols: tuple[str, ...] | None = None) -> None:
    """``rows`` as a full-width table (only ``cols``, in that order, when given)."""
    df = pd.DataFrame(rows) if cols is None else pd.DataFrame([{c: r.get(c) for c in cols} for r in rows])
    st.dataframe(df, width="stretch", hide_index=True)


def meta_caption(res: dict) -> None:
    m = res["meta"]
    st.caption(
        f"{m['mode']} run, {m['date_utc']}, {m['machine']['cpu']} ({m['machine']['cpus']} CPUs, load "
        f"{m['machine']['loadavg_1_5_15']}), seeds {m['seeds']}"
    )
    missing = [s for s in m.get("solvers", []) if not s["available"]]
    for s in missing:
        st.caption(f"not run: **{s['backend']}**: {s['reason']}")


def latest(name: str) -> dict | None:
    """The latest results of experiment ``name`` under their run caption; None (and how to run it) if there are none."""
    res = common.load_results(name)
    if res is None:
        st.info(f"No {name} results yet: run `python -m benchmarks {name} --quick`.")
    else:
        meta_caption(res)
    return res


tabs = st.tabs(["Convergence", "Scalability", "Routing", "Budget", "Run"])
with tabs[0]:
    res = latest("convergence")
    if res is not None:
        table(res["summary"])
        st.markdown("Paper, Table solver_perf")
        table(paper.solver_perf_rows())
        traj = common.load_results("convergence_trajectory")
        if traj and traj["rows"]:
            st.plotly_chart(figures.cplex_gap_figure(traj["rows"]), width="stretch", key="bench_gap")
with tabs[1]:
    res = latest("scalability")
    if res is not None:
        st.plotly_chart(figures.scalability_figure(res["summary"]), width="stretch", key="bench_scal")
        table(res["summary"])
with tabs[2]:
    res = latest("routing")
    if res is not None:
        table(res["rows"], (*ROUTE_COLS, "error"))
        presets = list(res.get("routes", {}))
        if presets:
            pick = st.selectbox("Corridor", presets, key="bench_preset")
            f = res["routes"][pick]
            st.plotly_chart(
                figures.routes_figure(f["field"], f["routes"], f"Routes on {pick} over ice thickness"),
                width="stretch",
                key="bench_routes",
            )
        with st.expander("Paper, Table ars_quantitative"):
            for g in paper.ARS:
                table(paper.ars_rows(g))
with tabs[3]:
    res = latest("budget")
    if res is not None:
        ok = [r for r in res["rows"] if r.get("objective") is not None]
        st.plotly_chart(figures.budget_figure(ok, res["meta"].get("optimum")), width="stretch", key="bench_budget")
        table(res["rows"])
        st.markdown("Paper, Table cqm_budget")
        table(paper.budget_rows())
with tabs[4]:
    exp = st.selectbox(
        "Experiment (quick sizes)",
        ["routing", "budget", "scalability", "convergence", "all"],
        key="bench_exp",
        help="routing ~3 min, budget ~2 min, scalability ~5 min, convergence ~10 min, all ~20 min on 2 shared cores",
    )
    if st.button("Run quick benchmark", type="primary", key="bench_run"):
        lines: list[str] = []
        with st.status(f"Running `python -m benchmarks {exp} --quick` ...", expanded=True) as box:
            log = st.empty()
            code = 1
            for item in common.stream_suite([exp, "--quick"]):
                if isinstance(item, int):
                    code = item
                    break
                lines.append(item)
                log.code("\n".join(lines[-12:]))
            box.update(label="done" if code == 0 else "failed", state="complete" if code == 0 else "error")
        if code != 0:
            last = next((x for x in reversed(lines) if x.strip() and not x.startswith(" ")), "no output")
            st.error(f"The benchmark stopped (exit code {code}): {last}")
        else:
            st.success("Finished: reload the page to see the new results in the tabs.")
