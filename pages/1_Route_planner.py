"""Route planner: the H3 ice map, start/goal by click, port or coordinates, weights, solver, run and metrics."""

from __future__ import annotations

import streamlit as st

from ui import page, state, widgets

page.setup()

loaded = widgets.load_scenario()
if loaded is None:
    st.stop()
aoi, G, F = loaded
day = widgets.day_index(F)

# Solve and draw the map first (its JSON is the biggest message); the controls that set these
# values are drawn below/after it. Keyed widget values are already current at this point.
weights = widgets.weights_from_state()
request = widgets.current_request(aoi, weights) if weights is not None else None
live = widgets.live_route(request) if request is not None and state.get(state.AUTO_SOLVE) else None

st.markdown(f"#### {aoi.name} · res {state.get(state.RES)} · {G.n_nodes:,} sea cells · {F.dates[day]}")
left, right = st.columns([3, 1.25], gap="medium")
panel = right.container()
kept = None
if st.session_state.get(state.RUN_BUTTON) and request is not None:  # the click of the button drawn below
    with right:
        kept = widgets.keep_run(request, state.get(state.SOLVER), float(state.get(state.TIME_LIMIT)), live)

with left:
    widgets.map_controls(F.day(day), F.missing)
    routes = widgets.route_layers(state.get(state.RUNS), live, aoi.name, int(state.get(state.RES)))
    widgets.ice_map(G, F, aoi, routes=routes, selectable=True, key=f"ice_map_{state.get(state.MAP_NONCE)}")
    for w in F.warnings:
        st.caption(f"⚠ {w}")

with panel:
    with st.container(border=True):
        st.markdown("**Start and goal**")
        widgets.show_map_message()  # here, not above the map: the map must not move under the cursor
        widgets.endpoint_controls(G, aoi)
    with st.container(border=True):
        st.markdown("**Solve**")
        solver, available, limit_s = widgets.solver_picker()
        st.toggle(
            "Live exact route",
            key=state.AUTO_SOLVE,
            help="Re-solve the certified exact route whenever a weight, endpoint or day changes.",
        )
        st.button(
            "Run and keep",
            type="primary",
            disabled=not available or request is None,
            key=state.RUN_BUTTON,
            width="stretch",
            help="Solve with the chosen back end and add the run to Compare.",
        )

with right:
    latest = kept or (state.get(state.RUNS)[-1] if state.get(state.RUNS) else None)
    if live is not None:
        with st.container(border=True):
            widgets.metrics_panel(live, title="Live exact route")
            st.caption(f"Re-solved in {live.wall_s * 1000:.0f} ms (grid and features cached).")
    if latest is not None and latest is not live:
        with st.container(border=True):
            widgets.metrics_panel(latest, title=f"Run {latest.label}")
    st.caption(f"{len(state.get(state.RUNS))} run(s) kept this session. Compare them on the Compare page.")

widgets.weight_sliders()
