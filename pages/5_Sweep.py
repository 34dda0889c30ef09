"""Sweep: vary weights, days, ice classes, vessels; run on Dask (or here); Pareto front, one route's map, the table."""

from __future__ import annotations

import os
from typing import Any

import streamlit as st

from arctic_core import conventional, sweep
from arctic_core.config import WEIGHT_SPECS
from arctic_core.errors import ArcticCoreError
from arctic_core.pipeline import RouteRequest
from arctic_core.sweep import figures
from arctic_core.sweep import run as sweep_run
from arctic_core.sweep import spec as spec_mod
from arctic_core.voyage.ice_classes import IceClass
from arctic_core.voyage.profiles import builtin_vessels
from ui import page, state

page.setup()

RESULT = "sweep.result"
ENGINES = {"serial": "In this process (no Dask)", "local": "Local Dask cluster", "scheduler": "Dask scheduler"}
VARY = {"ice_class": "Ice class", "vessel": "Vessel", "date": "Day of the data", "objective": "Objective",
        "weight": "A cost weight"}


@st.cache_resource(show_spinner="Starting a local Dask cluster...", max_entries=1)
def local_client(workers: int) -> Any:
    """One LocalCluster (processes, 1 thread each, 127.0.0.1) per server, reused across sweeps."""
    return sweep_run.start_local_cluster(workers)


st.markdown("#### Sweep: what-if at scale")
st.caption("Every combination of the values below is solved exactly on the corridor, resolution and data of the "
           "sidebar; failed combinations are rows with their error. Pareto-optimal routes are ringed.")
try:
    base = RouteRequest(preset=state.get(state.PRESET), aoi_path=state.get(state.AOI_PATH),
                        res=int(state.get(state.RES)), data_path=state.get(state.DATA_PATH),
                        var_map=state.get(state.VAR_MAP), date=state.get(state.DATE),
                        start=state.get(state.START), goal=state.get(state.GOAL))
    days = spec_mod.available_dates(base)
except ArcticCoreError as exc:
    st.error(f"Scenario: {exc}", icon=":material/error:")
    st.stop()

vessels = list(builtin_vessels())
c1, c2 = st.columns(2)
fixed_vessel = c1.selectbox("Vessel (fixed part)", ["arc7-lng", *[v for v in vessels if v != "arc7-lng"]],
                            key="sweep.vessel")
vary = c2.multiselect("Vary", list(VARY), default=["ice_class", "date"], format_func=VARY.get, key="sweep.vary")
axes_text: list[str] = []
if "ice_class" in vary:
    ice = st.multiselect("Ice classes", [c.value for c in IceClass], default=["PC3", "PC5", "PC7"],
                         key="sweep.ice_class")
    axes_text.append("ice_class=" + ",".join(ice))
if "vessel" in vary:
    vs = st.multiselect("Vessels", vessels, default=vessels[:2], key="sweep.vessels")
    axes_text.append("vessel=" + ",".join(vs))
if "date" in vary:
    ds = st.multiselect("Days", days, default=days, key="sweep.dates")
    axes_text.append("date=" + ",".join(ds))
if "objective" in vary:
    obj = st.multiselect("Objectives", ["paper", "time", "fuel"], default=["paper", "time"], key="sweep.objectives")
    axes_text.append("objective=" + ",".join(obj))
if "weight" in vary:
    w1, w2 = st.columns(2)
    wname = w1.selectbox("Weight", [s.name for s in WEIGHT_SPECS], key="sweep.weight")
    wvals = w2.text_input("Values (comma-separated)", "0.5, 1, 2", key="sweep.weight_values")
    axes_text.append(f"{wname}={wvals}")

c3, c4, c5 = st.columns(3)
engine = c3.radio("Run", list(ENGINES), format_func=ENGINES.get, key="sweep.engine")
workers = c4.number_input("Local workers", 1, max(os.cpu_count() or 1, 2), 2, key="sweep.workers",
                          disabled=engine != "local")
scheduler = c4.text_input("Scheduler address", os.environ.get("DASK_SCHEDULER_ADDRESS", ""),
                          key="sweep.scheduler", disabled=engine != "scheduler", placeholder="tcp://host:8786")
criteria = c5.multiselect("Pareto criteria", list(sweep.pareto.CRITERIA), default=list(sweep.DEFAULT_CRITERIA),
                          key="sweep.criteria")
robust = c5.selectbox("Robust choice over days", ["off", "worst", "mean"], key="sweep.robust")

if st.button("Run sweep", type="primary", key="sweep.run"):
    try:
        spec = spec_mod.build_spec(
            RouteRequest(**{**{f: getattr(base, f) for f in ("preset", "aoi_path", "res", "data_path", "var_map",
                                                               "date", "start", "goal")}, "vessel": fixed_vessel}),
            [spec_mod.parse_vary(t) for t in axes_text])
        bar = st.progress(0.0, text=f"{spec.size} routes")
        client = local_client(int(workers)) if engine == "local" else None
        result = sweep.run_sweep(
            spec, workers=0, client=client, scheduler=scheduler.strip() or None if engine == "scheduler" else None,
            pareto=criteria or None, robust=None if robust == "off" else robust,
            progress=lambda done, total: bar.progress(done / total, text=f"{done}/{total} routes"))
        if engine == "scheduler" and not scheduler.strip():
            st.warning("No scheduler address given: the sweep ran in this process.")
        st.session_state[RESULT] = (result, spec)
        st.session_state.pop("sweep.pick", None)
    except ArcticCoreError as exc:
        st.error(f"Sweep: {exc}", icon=":material/error:")

if RESULT not in st.session_state:
    st.info("Choose what to vary and press **Run sweep**.")
    st.stop()
result, spec = st.session_state[RESULT]
table = result.table
failed = table["status"].isin(sweep.pareto.FAILED)
m = st.columns(4)
m[0].metric("Runs", len(table))
m[1].metric("Routes", int((~failed).sum()))
m[2].metric("Pareto-optimal", int(table["pareto"].sum()))
m[3].metric("Wall time", f"{result.phases['total_s']:.1f} s", help=result.mode)
for note in result.notes:
    st.caption(f"note: {note}")
if failed.all():
    st.warning("Every run failed; the table below gives each error.")
else:
    axes = [a.name for a in spec.axes]
    event = st.plotly_chart(figures.front_figure(table, axes), on_select="rerun", selection_mode="points",
                            key="sweep.front", width="stretch")
    ok_runs = [int(r) for r in table.loc[~failed, "run"]]
    clicked = figures.selected_run(event)
    if clicked in ok_runs:
        st.session_state["sweep.pick"] = clicked
    pick = st.selectbox("Route on the map (or click a point)", ok_runs, key="sweep.pick")
    row = table[table["run"] == pick].iloc[0]
    show_conv = st.toggle("Show the conventional route", value=False, key="sweep.show_conv")
    conv = None
    if show_conv and figures.fmt_point(row["from"]) and figures.fmt_point(row["to"]):
        try:
            conv = conventional.conventional_route(figures.fmt_point(row["from"]), figures.fmt_point(row["to"]),
                                                   row["vessel"] or None)
        except ArcticCoreError as exc:
            st.error(f"Conventional route: {exc}", icon=":material/error:")
        if conv is not None and not conv["available"]:
            st.caption(f"No conventional route: {conv['reason']}")
    route = result.routes.get(pick)
    if route is not None:
        label = ", ".join(f"{a} {row[a]}" for a in axes if a in row)
        st.pydeck_chart(figures.route_deck(route, name=f"run {pick}", conventional=conv), height=360,
                        key="sweep.map")
        st.caption(f"run {pick} ({label}): {row['km']:,.0f} km, {row['hours']:,.1f} h, fuel {row['fuel_t']:,.0f} t"
                   + (f"; conventional via {row['conv_via']}: {row['conv_km']:,.0f} km, {row['conv_days']:.1f} days"
                      if isinstance(row.get("conv_via"), str) else ""))
st.dataframe(table, width="stretch", hide_index=True)
st.download_button("Download the table (CSV)", table.to_csv(index=False), file_name="sweep.csv", mime="text/csv",
                   key="sweep.download")
if result.robust is not None:
    st.markdown(f"**Robust choice ({result.robust.statistic} over {len(result.robust.days)} days)**")
    st.dataframe(result.robust.scores, width="stretch", hide_index=True)
    st.markdown("Each day's exact optimum beside the pick")
    st.dataframe(result.robust.optima, width="stretch", hide_index=True)
