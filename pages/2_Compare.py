"""Compare runs: routes overlaid, the metrics table, bars per metric, ice along each route, downloads."""

from __future__ import annotations

import pandas as pd
import streamlit as st

from arctic_core import viz
from ui import page, runs, state, widgets

page.setup()

st.markdown("#### Compare runs")
kept: list[runs.Run] = state.get(state.RUNS)
if not kept:
    st.info("No runs yet: on the Route planner page pick a solver and press **Run and keep**.")
    st.stop()

rows = [r.row() for r in kept]
table = pd.DataFrame(rows).set_index("run")
st.dataframe(
    table,
    width="stretch",
    column_config={
        "objective": st.column_config.NumberColumn("objective", format="%.2f"),
        "gap_pct": st.column_config.NumberColumn("gap to optimum %", format="%.3f"),
        "km": st.column_config.NumberColumn("km", format="%.0f"),
        "zigzag_pct": st.column_config.NumberColumn("zigzag %", format="%.1f"),
        "co2_t": st.column_config.NumberColumn("CO2 t", format="%.1f"),
        "solve_s": st.column_config.NumberColumn("solve s", format="%.3f"),
    },
)
c1, c2 = st.columns([1, 3])
c1.download_button(
    "Download comparison (CSV)", runs.rows_csv(kept), file_name="route_comparison.csv", mime="text/csv", width="stretch"
)
if c2.button("Clear all runs", help="Forget every run of this session"):
    state.put(state.RUNS, [])
    st.rerun()

tab_map, tab_bars, tab_profile, tab_files = st.tabs(["Map", "Metrics", "Ice along the route", "Downloads"])
with tab_map:
    loaded = widgets.load_scenario()
    if loaded is not None:
        aoi, G, F = loaded
        same = [
            r for r in kept if r.summary["aoi"] == aoi.name and r.summary["resolution"] == int(state.get(state.RES))
        ]
        if len(same) < len(kept):
            st.caption(f"{len(kept) - len(same)} run(s) on another corridor or resolution are not drawn.")
        widgets.ice_map(
            G,
            F,
            aoi,
            routes=widgets.route_layers(same, None, aoi.name, int(state.get(state.RES))),
            selectable=False,
            key="compare_map",
        )
        st.html(
            " ".join(
                f'<span style="display:inline-block;width:18px;height:4px;background:rgb{tuple(r.color)};'
                f'vertical-align:middle;"></span> {r.label}'
                for r in same
            )
        )
with tab_bars:
    bar_rows = [{**r.row(), "label": r.label, "color": r.color} for r in kept]
    st.plotly_chart(viz.metric_bars_figure(bar_rows), width="stretch", key="bars")
with tab_profile:
    st.plotly_chart(
        viz.profile_figure([{"label": r.label, "color": r.color, "profile": r.profile} for r in kept]),
        width="stretch",
        key="profiles",
    )
with tab_files:
    for r in kept:
        cols = st.columns([3, 1, 1])
        cols[0].markdown(f"**{r.label}** — {r.summary['km']:.0f} km, objective {r.summary['objective']:.2f}")
        cols[1].download_button(
            "GeoJSON",
            runs.geojson_text(r),
            file_name=f"route_{r.run_id}_{r.solver}.geojson",
            mime="application/geo+json",
            key=f"dl_{r.run_id}",
            width="stretch",
        )
        if cols[2].button("Remove", key=f"rm_{r.run_id}", width="stretch"):
            state.put(state.RUNS, [x for x in kept if x.run_id != r.run_id])
            st.rerun()
