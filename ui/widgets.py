"""Dashboard widgets: scenario sidebar, grouped weight sliders, solver picker, start/goal controls, map, legend, errors.

Widgets read and write ``st.session_state`` through the keys in :mod:`ui.state` and hand
the pages frozen core objects (``Weights``, ``RouteRequest``); no model logic here.
"""

from __future__ import annotations

import dataclasses
import functools
import html
import logging
from collections.abc import Sequence
from typing import Any

import h3
import streamlit as st

from arctic_core import pipeline, viz
from arctic_core.config import WEIGHT_SPECS, ConcDirection, Weights
from arctic_core.errors import ArcticCoreError
from arctic_core.grid import aoi as aoi_mod
from ui import cache, constants, runs, state
from ui.runs import Run

log = logging.getLogger(__name__)


# ----------------------------------------------------------------------------- errors
def show_error(exc: ArcticCoreError, what: str = "") -> None:
    """The core's message as an in-page error (never a traceback); earlier runs stay."""
    log.info("%s failed: %s", what or "action", exc)
    st.error(f"{what + ': ' if what else ''}{exc}", icon=":material/error:")


# ----------------------------------------------------------------------------- scenario
def _reset_endpoints() -> None:
    for k in (state.START, state.GOAL, state.LIVE):
        state.put(k, None)
    state.put(state.CLICK_TARGET, "start")
    state.put(state.MAP_NONCE, state.get(state.MAP_NONCE) + 1)


def scenario_sidebar() -> None:
    """AOI preset (or a GeoJSON file), H3 resolution and the data in use (shared by every page)."""
    sb = st.sidebar
    presets = list(aoi_mod.PRESETS)
    if state.get(state.PRESET) not in presets and presets:
        state.put(state.PRESET, presets[0])
    sb.selectbox(
        "Corridor (AOI)",
        presets,
        key=state.PRESET,
        on_change=_reset_endpoints,
        format_func=lambda k: aoi_mod.PRESETS[k].label,
        help="Built-in areas of interest; the paper's corridor is Bering Strait -> Sabetta.",
    )
    with sb.expander("Custom AOI file", expanded=bool(state.get(state.AOI_PATH))):
        path = st.text_input(
            "GeoJSON path (overrides the corridor)",
            value=state.get(state.AOI_PATH) or "",
            key="aoi_path_input",
            placeholder="/path/to/aoi.geojson",
        )
        if (path.strip() or None) != state.get(state.AOI_PATH):
            state.put(state.AOI_PATH, path.strip() or None)
            _reset_endpoints()
    sb.select_slider(
        "H3 resolution",
        options=constants.RESOLUTIONS,
        key=state.RES,
        on_change=_reset_endpoints,
        help="5 is the paper's (~253 km² a cell). Finer grids take longer to build the first time.",
    )
    day = state.get(state.DATE) or "first day"
    sb.caption(f"Ice data: **{state.get(state.DATA_LABEL)}** · day **{day}** (change on the Data page)")


def load_scenario() -> tuple[Any, Any, Any] | None:
    """(AOI, graph, features) of the current scenario, built once and cached; None after an error."""
    try:
        with st.spinner("Building the sea-cell grid and ice features (first time only)..."):
            return cache.scenario(
                state.get(state.PRESET),
                state.get(state.AOI_PATH),
                int(state.get(state.RES)),
                state.get(state.DATA_PATH),
                state.get(state.VAR_MAP),
            )
    except ArcticCoreError as exc:
        show_error(exc, "Loading the scenario")
        return None


def day_index(F: Any) -> int:
    """Index of the selected day in the features (first day when unset or absent)."""
    names = [str(d) for d in F.dates]
    want = state.get(state.DATE)
    return names.index(want) if want in names else 0


# ----------------------------------------------------------------------------- weights
def _reset_weights() -> None:
    for spec in WEIGHT_SPECS:
        st.session_state[state.weight_key(spec.name)] = spec.default
    st.session_state[state.CONC_DIR] = ConcDirection.HIGH.value


def weights_from_state() -> Weights | None:
    """The weights the sliders hold (their keys are current at the start of a rerun), before drawing them.

    Lets a page solve and draw the map first and render the sliders afterwards.
    """
    try:
        values = {s.name: st.session_state[state.weight_key(s.name)] for s in WEIGHT_SPECS}
        return Weights.from_mapping({**values, "conc_direction": st.session_state[state.CONC_DIR]})
    except ArcticCoreError as exc:
        show_error(exc, "Weights")
        return None


def weight_sliders(container: Any = None) -> Weights | None:
    """Sliders for every weight, grouped (Ice, Geometry, Length window, Calibration) and explained."""
    box = container or st.sidebar
    box.subheader("Cost weights")
    box.button(
        "Reset to the paper's defaults",
        on_click=_reset_weights,
        width="stretch",
        help="Put every weight back to its default from arctic_core.config.WEIGHT_SPECS.",
    )
    groups: dict[str, list[Any]] = {}
    for spec in WEIGHT_SPECS:
        groups.setdefault(spec.group, []).append(spec)
    values: dict[str, Any] = {}
    for group, specs in groups.items():
        with box.expander(group, expanded=group == "Ice"):
            for spec in specs:
                cast = int if isinstance(spec.default, int) else float
                key = state.weight_key(spec.name)
                values[spec.name] = st.slider(
                    f"{spec.name} ({spec.unit})",
                    min_value=cast(spec.low),
                    max_value=cast(spec.high),
                    step=cast(spec.step),
                    key=key,
                    help=spec.help,
                )
            if group == "Ice":
                st.radio(
                    "Concentration penalty",
                    [d.value for d in ConcDirection],
                    key=state.CONC_DIR,
                    format_func=lambda v: ConcDirection(v).label,
                    help="The paper prints p_conc as penalising *low* concentration; "
                    "the physical reading (default) penalises dense ice.",
                )
    try:
        return Weights.from_mapping({**values, "conc_direction": st.session_state[state.CONC_DIR]})
    except ArcticCoreError as exc:
        show_error(exc, "Weights")
        return None


# ----------------------------------------------------------------------------- solver
def solver_picker() -> tuple[str, bool, float]:
    """(solver name, available, time limit s): every back end is listed, unavailable ones say why."""
    choices = cache.solver_choices()
    by_name = {c[0]: c for c in choices}
    if state.get(state.SOLVER) not in by_name:
        state.put(state.SOLVER, "exact")

    def fmt(name: str) -> str:
        _, label, ok, _ = by_name[name]
        return label if ok else f"{label} — unavailable"

    name = st.selectbox("Solver", list(by_name), key=state.SOLVER, format_func=fmt)
    ok, reason = by_name[name][2], by_name[name][3]
    if not ok:
        st.warning(f"{by_name[name][1]} cannot run here: {reason}", icon=":material/block:")
    tl = constants.TIME_LIMIT_S
    limit = st.number_input(
        "Time limit (s)",
        min_value=tl["min"],
        max_value=tl["max"],
        step=tl["step"],
        key=state.TIME_LIMIT,
        disabled=name == "exact",
        help="Wall-clock budget of the solve (the exact solver finishes in milliseconds).",
    )
    with st.expander("All back ends"):
        for n, label, avail, why in choices:
            st.markdown(f"{':green[●]' if avail else ':red[●]'} **{label}** (`{n}`)" + ("" if avail else f" — {why}"))
    return name, ok, float(limit)


# ----------------------------------------------------------------------------- start / goal
def _endpoint(role: str, aoi: Any) -> tuple[float, float] | None:
    v = state.get(state.START if role == "start" else state.GOAL)
    if v is not None:
        return tuple(v)  # type: ignore[return-value]
    return aoi.start if role == "start" else aoi.goal


def endpoints(aoi: Any) -> tuple[tuple[float, float] | None, tuple[float, float] | None]:
    """Current (start, goal) as (lat, lng): the user's, else the AOI's defaults."""
    return _endpoint("start", aoi), _endpoint("goal", aoi)


def set_endpoint(role: str, point: tuple[float, float], G: Any, aoi: Any, *, source: str) -> bool:
    """Snap and store a start/goal; a point off the grid leaves a warning and changes nothing."""
    try:
        snap = pipeline.snap_point(G, aoi, point, role, pipeline.DEFAULT_SNAP_KM)
    except ArcticCoreError as exc:
        state.put(state.MAP_MESSAGE, ("warning", f"{source}: {exc}"))
        return False
    state.put(state.START if role == "start" else state.GOAL, (snap.lat, snap.lng))
    state.put(state.MAP_MESSAGE, ("success", f"{role.capitalize()} set to sea cell {snap.cell} ({source})."))
    state.put(state.CLICK_TARGET, "goal" if role == "start" else "start")
    return True


def on_map_select(map_key: str, G: Any, aoi: Any) -> None:
    """Map click callback: first click sets the start, the next the goal; land or a route is a warning."""
    sel = st.session_state.get(map_key)
    objects = dict((sel or {}).get("selection", {}).get("objects", {})) if sel else {}
    if not any(objects.values()):
        return  # a click that cleared the selection
    hexes = objects.get(viz.HEX_LAYER_ID) or []
    if hexes:
        cell = str(hexes[0].get("h"))
        if not h3.is_valid_cell(cell) or G.index_of([h3.str_to_int(cell)])[0] < 0:
            state.put(state.MAP_MESSAGE, ("warning", f"Cell {cell} is not a sea cell of this grid; pick another."))
            return
        if set_endpoint(state.get(state.CLICK_TARGET), h3.cell_to_latlng(cell), G, aoi, source="map click"):
            # a fresh widget key drops the selection: Streamlit dims every unselected hexagon while
            # one is selected, which would grey out the whole ice map after each click
            state.put(state.MAP_NONCE, state.get(state.MAP_NONCE) + 1)
    elif objects.get(viz.LAND_LAYER_ID):
        state.put(state.MAP_MESSAGE, ("warning", "That is land: click a sea hexagon to set the start or the goal."))
    else:
        state.put(state.MAP_MESSAGE, ("warning", "Click a sea hexagon (not a route) to set the start or the goal."))


def endpoint_controls(G: Any, aoi: Any) -> None:
    """Start/goal panel: what is set, what the next click sets, ports or typed LAT,LNG, swap and reset."""
    start, goal = endpoints(aoi)
    fmt = lambda p: "—" if p is None else f"{p[0]:.3f}, {p[1]:.3f}"  # noqa: E731
    st.markdown(f":green[●] **Start** {fmt(start)}  \n:red[●] **Goal** {fmt(goal)}")
    st.caption(f"Next map click sets the **{state.get(state.CLICK_TARGET)}**.")
    c1, c2 = st.columns(2)
    if c1.button("Swap", width="stretch", help="Exchange start and goal"):
        state.put(state.START, goal)
        state.put(state.GOAL, start)
    if c2.button("Reset", width="stretch", help="Back to the corridor's default start and goal"):
        _reset_endpoints()
    with st.form("typed_endpoint", border=False):
        port = st.selectbox("Named port", ["—", *constants.PORTS], key=state.PORT_PICK)
        text = st.text_input("or LAT,LNG", key=state.COORD_INPUT, placeholder="e.g. 71.5, 150.2")
        b1, b2 = st.columns(2)
        as_start = b1.form_submit_button("Set start", width="stretch")
        as_goal = b2.form_submit_button("Set goal", width="stretch")
    if as_start or as_goal:
        role = "start" if as_start else "goal"
        try:
            point = pipeline.parse_latlng(text, role) if text.strip() else constants.PORTS.get(port)
        except ArcticCoreError as exc:
            show_error(exc, "Coordinates")
            return
        if point is None:
            st.warning("Pick a port or type LAT,LNG first.")
            return
        set_endpoint(role, point, G, aoi, source=port if not text.strip() else "typed coordinates")
        st.rerun()


def show_map_message() -> None:
    """The message the last click or endpoint change left (shown once)."""
    msg = state.get(state.MAP_MESSAGE)
    if msg:
        level, text = msg
        (st.warning if level == "warning" else st.success)(text)
        state.put(state.MAP_MESSAGE, None)


# ----------------------------------------------------------------------------- map
def map_controls(values: dict[str, Any], missing: frozenset[str]) -> None:
    """Layer, projection and basemap pickers above the map."""
    c1, c2, c3 = st.columns([1.3, 1.3, 1])
    keys = list(viz.MAP_LAYERS)
    c1.selectbox(
        "Colour cells by",
        keys,
        key=state.LAYER,
        format_func=lambda k: (
            viz.MAP_LAYERS[k].label + ("" if viz.layer_available(k, values, missing) else " (not available)")
        ),
    )
    c2.selectbox("Projection", list(constants.VIEWS), key=state.VIEW, format_func=constants.VIEWS.get)
    c3.toggle(
        "Web basemap",
        key=state.BASEMAP,
        help="Tiles from the internet; off by default (ships are offline). "
        "Land is always drawn from the shoreline data.",
    )


def route_layers(runs: Sequence[Run], live: Run | None, aoi_name: str, res: int) -> list[dict[str, Any]]:
    """PathLayer records of the kept runs on this scenario and of the live route."""
    recs: list[dict[str, Any]] = []
    for r in runs:
        if r.summary["aoi"] == aoi_name and r.summary["resolution"] == res:
            recs += viz.route_paths(r.lat, r.lng, name=r.label, color=r.color, detail=f"{r.summary['km']:.0f} km")
    if live is not None:
        recs += viz.route_paths(
            live.lat,
            live.lng,
            name="live exact route",
            color=viz.LIVE_ROUTE_COLOR,
            detail=f"{live.summary['km']:.0f} km, objective {live.summary['objective']:.1f}",
        )
    return recs


def ice_map(G: Any, F: Any, aoi: Any, *, routes: list[dict[str, Any]], selectable: bool, key: str) -> None:
    """The H3 ice map with land, routes and markers; with ``selectable`` clicks set start/goal."""
    preset, aoi_path = state.get(state.PRESET), state.get(state.AOI_PATH)
    res, data_path, var_map = int(state.get(state.RES)), state.get(state.DATA_PATH), state.get(state.VAR_MAP)
    layer = state.get(state.LAYER)

    def hexes(name: str) -> Any:
        return cache.hex_layer(preset, aoi_path, cache.mtime(aoi_path), res, data_path, cache.mtime(data_path),
                               var_map, day_index(F), name)

    try:
        js, vmin, vmax, _ = hexes(layer)
    except ArcticCoreError as exc:
        st.warning(f"{exc}; showing ice thickness instead.")
        layer = "thickness"
        js, vmin, vmax, _ = hexes(layer)
    start, goal = endpoints(aoi)
    markers = [
        {"position": [p[1], p[0]], "color": list(c), "name": n}
        for p, c, n in ((start, viz.START_COLOR, "start"), (goal, viz.GOAL_COLOR, "goal"))
        if p is not None
    ]
    frame = _frame(G, state.get(state.VIEW))
    deck = viz.ice_deck(
        js,
        land=cache.land_layer(pipeline.aoi_bbox(aoi)),
        frame=frame,
        routes=routes,
        markers=markers,
        basemap=bool(state.get(state.BASEMAP)),
    )
    alt = f"Ice map of {aoi.name}: {G.n_nodes} H3 cells coloured by {viz.MAP_LAYERS[layer].label.lower()}"
    if selectable:
        st.pydeck_chart(
            deck,
            on_select=functools.partial(on_map_select, key, G, aoi),
            selection_mode="single-object",
            key=key,
            height=constants.MAP_HEIGHT_PX,
            alt=alt,
        )
    else:
        st.pydeck_chart(deck, key=key, height=constants.MAP_HEIGHT_PX, alt=alt)
    legend(layer, vmin, vmax)


def _frame(G: Any, view: str) -> viz.MapFrame:
    return viz.frame_for(G.lat, G.lng, view=view)


def legend(layer: str, vmin: float, vmax: float) -> None:
    """Colour legend of the hexagons plus the marker and route keys."""
    spec = viz.MAP_LAYERS[layer]
    stops = viz.legend_stops(spec, vmin, vmax)
    grad = ", ".join(c for _, c in stops)
    ticks = "".join(f"<span>{v:.2f}</span>" for v, _ in stops)
    st.html(
        f'<div class="arctic-legend"><b>{html.escape(spec.label)} ({html.escape(spec.unit)})</b>'
        f'<div style="height:12px;border-radius:3px;background:linear-gradient(to right,{grad});"></div>'
        f'<div style="display:flex;justify-content:space-between;font-size:11px;">{ticks}</div>'
        '<div style="font-size:12px;margin-top:4px;">'
        '<span style="color:#00c853;">●</span> start &nbsp; <span style="color:#d50000;">●</span> goal &nbsp; '
        '<span style="display:inline-block;width:18px;height:3px;background:#191919;vertical-align:middle;"></span>'
        ' live exact route &nbsp; <span style="display:inline-block;width:12px;height:10px;background:#d6cdba;'
        'border:1px solid #786e5f;vertical-align:middle;"></span> land &nbsp; coloured lines: kept runs</div></div>'
    )


# ----------------------------------------------------------------------------- requests and metrics
def current_request(aoi: Any, weights: Weights) -> pipeline.RouteRequest | None:
    """The RouteRequest of the current settings (None after an error, shown in the page)."""
    start, goal = endpoints(aoi)
    try:
        return pipeline.RouteRequest(
            preset=state.get(state.PRESET),
            aoi_path=state.get(state.AOI_PATH),
            res=int(state.get(state.RES)),
            start=start,
            goal=goal,
            data_path=state.get(state.DATA_PATH),
            var_map=state.get(state.VAR_MAP),
            date=state.get(state.DATE),
            weights=weights,
        )
    except ArcticCoreError as exc:
        show_error(exc, "Request")
        return None


def metrics_panel(run: Run, *, title: str) -> None:
    """The paper's metrics of one run as tiles."""
    s = run.summary
    st.markdown(f"**{html.escape(title)}** — {s['solver']} · {s['status']}")
    gap = run.gap_pct
    tiles = [
        ("Objective", f"{s['objective']:.2f}"),
        ("Gap to optimum", "n/a" if gap is None else f"{gap:.2f} %"),
        ("Selected nodes", f"{s['selected_nodes']}"),
        ("Distance", f"{s['km']:.0f} km"),
        ("Zigzag", f"{s['zigzag_pct']:.1f} %"),
        ("CO2", f"{s['co2_kg'] / 1000:.1f} t"),
        ("Solve time", f"{s['solve_seconds'] * 1000:.0f} ms"),
    ]
    cols = st.columns(2)
    for i, (label, value) in enumerate(tiles):
        cols[i % 2].metric(label, value)
    for note in s.get("notes", []):
        st.caption(f"Note: {note}")


def next_color(n: int) -> tuple[int, int, int]:
    """Colour of the n-th run of the session."""
    return viz.ROUTE_COLORS[n % len(viz.ROUTE_COLORS)]


def live_route(req: pipeline.RouteRequest) -> Run | None:
    """The certified exact route of the current settings, re-solved only when the request changed."""
    cur = state.get(state.LIVE)
    if cur is not None and cur.request == req:
        return cur
    try:
        run = runs.execute(req, "exact", 60.0, run_id=0, color=viz.LIVE_ROUTE_COLOR, label="live exact")
    except ArcticCoreError as exc:
        state.put(state.LIVE, None)
        show_error(exc, "Exact route")
        return None
    log.info("live exact route re-solved in %.0f ms", run.wall_s * 1000)
    state.put(state.LIVE, run)
    return run


def keep_run(req: pipeline.RouteRequest, solver: str, limit_s: float, live: Run | None) -> Run | None:
    """Solve with the chosen back end (progress shown) and add the run to this session's list."""
    available = {c[0]: c for c in cache.solver_choices()}
    if solver not in available or not available[solver][2]:
        reason = available.get(solver, (solver, solver, False, "unknown solver"))[3]
        st.error(f"Solver {solver} cannot run here: {reason}")
        return None
    n = state.get(state.RUN_COUNTER) + 1
    color, label = next_color(n - 1), f"#{n} {solver}"
    if solver == "exact" and live is not None and live.request == req:
        run = dataclasses.replace(live, run_id=n, color=color, label=label)
    else:
        with st.status(f"Solving with {solver} (limit {limit_s:g} s)...", expanded=False) as status:
            try:
                run = runs.execute(req, solver, limit_s, run_id=n, color=color, label=label)
            except ArcticCoreError as exc:
                status.update(label=f"{solver} failed", state="error")
                show_error(exc, f"Solver {solver}")
                return None
            status.update(label=f"{solver}: {run.summary['status']} in {run.wall_s:.2f} s", state="complete")
    kept = [*state.get(state.RUNS), run][-constants.MAX_RUNS :]
    state.put(state.RUNS, kept)
    state.put(state.RUN_COUNTER, n)
    return run
