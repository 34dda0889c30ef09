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


def frame(rows: list[dict], cols: tuple[str, ...]) -> pd.DataFrame:
    return pd.DataFrame([{c: r.get(c) for c in cols} for r in rows])


def meta_caption(res: dict) -> None:
    m = res["meta"]
    st.caption(
        f"{m['mode']} run, {m['date_utc']}, {m['machine']['cpu']} ({m['machine']['cpus']} CPUs, load "
        f"{m['machine']['loadavg_1_5_15']}), seeds {m['seeds']}"
    )
    missing = [s for s in m.get("solvers", []) if not s["available"]]
    for s in missing:
        st.caption(f"not run: **{s['backend']}**: {s['reason']}")


tabs = st.tabs(["Convergence", "Scalability", "Routing", "Budget", "Run"])
with tabs[0]:
    res, traj = common.load_results("convergence"), common.load_results("convergence_trajectory")
    if res is None:
        st.info("No convergence results yet: run `python -m benchmarks convergence --quick`.")
    else:
        meta_caption(res)
        st.dataframe(pd.DataFrame(res["summary"]), width="stretch", hide_index=True)
        st.markdown("Paper, Table solver_perf")
        st.dataframe(pd.DataFrame(paper.solver_perf_rows()), width="stretch", hide_index=True)
        if traj and traj["rows"]:
            st.plotly_chart(figures.cplex_gap_figure(traj["rows"]), width="stretch", key="bench_gap")
with tabs[1]:
    res = common.load_results("scalability")
    if res is None:
        st.info("No scalability results yet: run `python -m benchmarks scalability --quick`.")
    else:
        meta_caption(res)
        st.plotly_chart(figures.scalability_figure(res["summary"]), width="stretch", key="bench_scal")
        st.dataframe(pd.DataFrame(res["summary"]), width="stretch", hide_index=True)
with tabs[2]:
    res = common.load_results("routing")
    if res is None:
        st.info("No routing results yet: run `python -m benchmarks routing --quick`.")
    else:
        meta_caption(res)
        cols = (*ROUTE_COLS, "error")
        st.dataframe(frame(res["rows"], cols), width="stretch", hide_index=True)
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
                st.dataframe(pd.DataFrame(paper.ars_rows(g)), width="stretch", hide_index=True)
with tabs[3]:
    res = common.load_results("budget")
    if res is None:
        st.info("No budget results yet: run `python -m benchmarks budget --quick`.")
    else:
        meta_caption(res)
        ok = [r for r in res["rows"] if r.get("objective") is not None]
        st.plotly_chart(figures.budget_figure(ok, res["meta"].get("optimum")), width="stretch", key="bench_budget")
        st.dataframe(pd.DataFrame(res["rows"]), width="stretch", hide_index=True)
        st.markdown("Paper, Table cqm_budget")
        st.dataframe(pd.DataFrame(paper.budget_rows()), width="stretch", hide_index=True)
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
