"""The ice map on the pages: layer pickers, the base (cached, kept by the browser) and overlay layers, clicks, legend.

The heavy base layers come from ``ui.cache.base_layers`` (built once per scenario, day, colouring,
ice class and projection) and reach the browser once (``ui.deckmap``); a weight change only sends
the overlay: routes, legs, waypoints and the start/goal markers.
"""

from __future__ import annotations

import functools
import html
from collections.abc import Mapping, Sequence
from typing import Any

import h3
import streamlit as st

from arctic_core import pipeline, viz
from arctic_core.errors import ArcticCoreError
from ui import cache, chartlayer, constants, deckmap, planning, ports, state, voyage
from ui.runs import Run

#: Bytes of the base layers sent in this script run (0 when the browser already held them); for tests.
LAST_BASE_SENT = "map.last_base_sent"
#: What a click on a port marker of the map frame reports as its layer (its ``h`` is the port's name).
PORT_LAYER = "port"
#: Set when a map click moved an endpoint (the planner then reruns the whole page to show it).
ENDPOINT_CLICKED = "map.endpoint_clicked"


def map_controls(values: Mapping[str, Any], missing: frozenset[str]) -> None:
    """Layer, projection and basemap pickers above the map, and the sea layers under them."""
    c1, c2, c3, c4 = st.columns([1.2, 1.2, 0.9, 1.0])
    keys = list(viz.MAP_LAYERS)
    has_class = voyage.effective_class() is not None

    def label(k: str) -> str:
        ok = has_class if k == "polaris" else viz.layer_available(k, values, missing)
        return viz.MAP_LAYERS[k].label + ("" if ok else " (not available)")

    c1.selectbox("Colour cells by", keys, key=state.LAYER, format_func=label)
    c2.selectbox("Projection", list(constants.VIEWS), key=state.VIEW, format_func=constants.VIEWS.get)
    c3.toggle(
        "Hex route",
        key=state.HEX_ROUTE,
        help="Also draw each route's chain of H3 cells (wide, faint) under the legs it sails (thin, solid).",
    )
    c4.toggle(
        "Web basemap",
        key=state.BASEMAP,
        help="Tiles from the internet; off by default (ships are offline). "
        "Land is always drawn from the shoreline data.",
    )
    st.pills(
        "Sea layers", list(viz.SEA_LAYERS), selection_mode="multi", key=state.SEA, format_func=viz.SEA_LAYERS.get,
        help="Over the cells: water depth where it is known (the charted straits without a bathymetry file; never "
        "invented) and current arrows (one per ~120 km, the mean current there; length proportional to speed).",
        label_visibility="collapsed",
    )


def _voyage_records(run: Run, color: Sequence[int], name: str) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    wps = run.summary.get("legs") or []
    if len(wps) < 2:
        return [], []
    lat, lng = [w["lat"] for w in wps], [w["lon"] for w in wps]
    return viz.leg_paths(lat, lng, color=color), viz.waypoint_records(wps, name=name, color=color,
                                                                      sea=run.summary.get("sea"))


def route_overlay(
    runs: Sequence[Run], live: Run | None, aoi_name: str, res: int, *, legs_of: Sequence[Run] = (),
    hex_route: bool | None = None,
) -> dict[str, list[dict[str, Any]]]:
    """Overlay records: every kept run on this scenario and the live route as the legs they sail (waypoints for
    the live route and the runs in ``legs_of``); a run without legs as its cell chain.

    ``hex_route`` (default: the map's "Hex route" toggle, off) adds every route's cell chain under its legs.
    """
    hex_route = bool(state.get(state.HEX_ROUTE)) if hex_route is None else hex_route
    out: dict[str, list[dict[str, Any]]] = {"routes": [], "legs": [], "waypoints": []}
    shown = [r for r in runs if r.summary["aoi"] == aoi_name and r.summary["resolution"] == res]
    for r in shown:
        legs, wps = _voyage_records(r, r.color, r.label)
        if hex_route or not legs:
            out["routes"] += viz.route_paths(r.lat, r.lng, name=r.label, color=r.color,
                                             detail=f"{r.summary['km']:.0f} km")
        out["legs"] += legs
        if r in legs_of:
            out["waypoints"] += wps
    if live is not None:
        s = live.summary
        legs, wps = _voyage_records(live, viz.LIVE_ROUTE_COLOR, "live route")
        if hex_route or not legs:
            out["routes"] += viz.route_paths(
                live.lat, live.lng, name="live exact route", color=viz.LIVE_ROUTE_COLOR,
                detail=f"{s['km']:.0f} km, objective {s['objective']:.1f}",
            )
        out["legs"] += legs
        out["waypoints"] += wps
    return out


def _pick(layer_id: str | None, cell: str | None, G: Any, aoi: Any) -> bool:
    """A map click: a sea hexagon or a port marker sets the next endpoint; land, a waypoint or a route leave a
    warning."""
    from ui import widgets

    if layer_id == PORT_LAYER and cell in constants.PORTS:
        return widgets.set_endpoint(state.get(state.CLICK_TARGET), constants.PORTS[cell], G, aoi, source=cell)
    if layer_id == viz.HEX_LAYER_ID and cell:
        if not h3.is_valid_cell(cell) or G.index_of([h3.str_to_int(cell)])[0] < 0:
            state.put(state.MAP_MESSAGE, ("warning", f"Cell {cell} is not a sea cell of this grid; pick another."))
            return False
        return widgets.set_endpoint(state.get(state.CLICK_TARGET), h3.cell_to_latlng(cell), G, aoi, source="map click")
    if layer_id == viz.LAND_LAYER_ID:
        state.put(state.MAP_MESSAGE, ("warning", "That is land: click a sea hexagon to set the start or the goal."))
    elif layer_id == viz.CHART_EGG_LAYER_ID:
        state.put(state.MAP_MESSAGE, ("warning", "That is an ice-chart egg: click a sea hexagon to set the start or "
                                              "goal."))
    elif layer_id == viz.REMOVED_LAYER_ID:
        state.put(state.MAP_MESSAGE, ("warning", "That cell touches land and is not part of the grid (grey): "
                                      "click a sea hexagon to set the start or the goal."))
    elif layer_id == viz.WAYPOINT_LAYER_ID:
        state.put(state.MAP_MESSAGE, ("warning", "That is a waypoint: click a sea hexagon to set the start or goal."))
    else:
        state.put(state.MAP_MESSAGE, ("warning", "Click a sea hexagon (not a route) to set the start or the goal."))
    return False


def on_component_click(G: Any, aoi: Any, click: Mapping[str, Any]) -> None:
    """``ui.deckmap`` click callback."""
    if _pick(click.get("layer"), click.get("h"), G, aoi):
        st.session_state[ENDPOINT_CLICKED] = True


def on_pydeck_select(map_key: str, G: Any, aoi: Any) -> None:
    """st.pydeck_chart selection callback (the basemap fallback)."""
    sel = st.session_state.get(map_key)
    objects = dict((sel or {}).get("selection", {}).get("objects", {})) if sel else {}
    if not any(objects.values()):
        return  # a click that cleared the selection
    for layer_id, picked in objects.items():
        if picked:
            cell = str(picked[0].get("h")) if layer_id == viz.HEX_LAYER_ID else None
            if _pick(layer_id, cell, G, aoi):
                # a fresh widget key drops the selection: Streamlit dims every unselected hexagon while one is
                # selected, which would grey out the whole ice map after each click
                state.put(state.MAP_NONCE, state.get(state.MAP_NONCE) + 1)
            return


def places(reach: Mapping[str, float | None]) -> list[dict[str, Any]]:
    """Labels of the map: ports (``ok``: inside this corridor's grid, clickable; ``alt``: the corridor holding a
    port outside this one), straits and seas."""
    out: list[dict[str, Any]] = [
        {"n": name, "lat": lat, "lng": lng, "k": "port", "ok": reach.get(name) is not None,
         "role": "next via point" if state.get(state.CLICK_TARGET) == planning.VIA_ROLE
         else state.get(state.CLICK_TARGET)}
        for name, (lat, lng) in constants.PORTS.items()
    ]
    out += [{"n": n, "lat": la, "lng": lo, "k": "strait"} for n, (la, lo) in constants.STRAITS.items()
            if n not in constants.PORTS]  # the Bering Strait is also a named endpoint: one label
    out += [{"n": n, "lat": la, "lng": lo, "k": "sea"} for n, (la, lo) in constants.SEAS.items()]
    return ports.place_hints(out)  # a port outside: the corridor that holds it (its hover text)


def _hex_key(F: Any, layer: str, ice_class: str | None, day: int | None = None) -> tuple[Any, ...]:
    """The ``cache.hex_layer`` arguments of the map: the selected day's ice, or ``day``'s (the voyage in time)."""
    from ui import widgets

    preset, aoi_path = state.get(state.PRESET), state.get(state.AOI_PATH)
    data_path = state.get(state.DATA_PATH)
    day = widgets.day_index(F) if day is None else int(day)
    return (preset, aoi_path, cache.mtime(aoi_path), int(state.get(state.RES)), data_path, cache.mtime(data_path),
            state.get(state.VAR_MAP), day, layer, ice_class if layer == "polaris" else None)


def ice_map(G: Any, F: Any, aoi: Any, *, overlay: Mapping[str, Sequence[dict[str, Any]]], selectable: bool,
            key: str, revision: str = "", markers: Sequence[dict[str, Any]] | None = None,
            ship: Mapping[str, Any] | None = None, day: int | None = None,
            drag: Sequence[Sequence[float]] | None = None, on_drag: Any = None) -> None:
    """The H3 ice map with land, routes, legs and markers; with ``selectable`` clicks set start/goal.

    ``revision`` names the state shown (the planner passes a hash of the request); see ``ui.deckmap``.
    ``markers`` replaces the start/goal markers (the Under way page marks the fix and the goal).
    ``ship`` (``ui.timeline.ship_marker``) is drawn as the ship at the voyage's time, over the ice of ``day``
    (default: the selected day). ``drag`` and ``on_drag``: waypoints the map lets one drag (``ui.deckmap``).
    """
    from ui import widgets

    layer = state.get(state.LAYER)
    cls = voyage.effective_class()
    if layer == "polaris" and cls is None:
        st.info(f"{viz.MAP_LAYERS['polaris'].note}; showing ice thickness instead.", icon=":material/info:")
        layer = "thickness"
    view = state.get(state.VIEW)
    bbox = pipeline.aoi_bbox(aoi)
    sea = _sea_choice(F)
    try:
        base_json, base_key, vmin, vmax = cache.base_layers(_hex_key(F, layer, cls, day), bbox, view, sea)
    except ArcticCoreError as exc:
        st.warning(f"{exc}; showing ice thickness instead.")
        layer = "thickness"
        base_json, base_key, vmin, vmax = cache.base_layers(_hex_key(F, layer, cls, day), bbox, view, sea)
    overlay = {**overlay, **chartlayer.overlay(_hex_key(F, layer, cls, day), cls)}
    start, goal = widgets.endpoints(aoi)
    markers = list(markers) if markers is not None else [
        {"position": [p[1], p[0]], "color": list(c), "name": n}
        for p, c, n in ((start, viz.START_COLOR, "start"), (goal, viz.GOAL_COLOR, "goal"))
        if p is not None
    ]
    frame = viz.frame_for(G.lat, G.lng, view=view)
    extra = planning.map_layers() if selectable else []  # the planner's via points and no-go areas
    alt = f"Ice map of {aoi.name}: {G.n_nodes} H3 cells coloured by {viz.MAP_LAYERS[layer].label.lower()}"
    if state.get(state.BASEMAP) or not deckmap.available():
        if ship is not None:  # st.pydeck_chart has no ship marker of its own: a marker with the ship's tooltip
            markers.append({"position": [ship["lng"], ship["lat"]], "color": [255, 111, 0], "name": ship["tip"]})
        _pydeck_map(G, F, aoi, layer, cls, frame, overlay, markers, selectable=selectable, key=key, alt=alt,
                    extra=extra, sea=sea, day=day)
    else:
        overlay_json = planning.with_layers(viz.overlay_layers_json(markers=markers, **overlay), extra)
        labels = places(cache.reachable_ports(widgets.scenario_key()))
        deckmap.deck_map(
            places=labels,
            base_json=base_json,
            base_key=base_key,
            preview=cache.preview(_hex_key(F, layer, cls, day), bbox),
            overlay_json=overlay_json,
            view=viz.view_spec(frame),
            tooltip=viz.tooltip_html(layer, depth="depth" in sea),
            height=constants.MAP_HEIGHT_PX,
            key=key,
            on_click=functools.partial(on_component_click, G, aoi) if selectable else None,
            revision=revision,
            ship=ship,
            draggable=drag,
            on_drag=on_drag,
        )
        st.session_state[LAST_BASE_SENT] = 0  # the base goes to the browser as a file, never in a script run
    legend(layer, vmin, vmax)
    if sea:
        sea_legend(sea, cache.sea_layers(widgets.scenario_key(), widgets.day_index(F), sea))


def _sea_choice(F: Any) -> tuple[str, ...]:
    """The sea layers picked that the data can draw (current arrows need currents: a note says when they do not)."""
    from arctic_core.data.variables import CUR_U, CUR_V

    sea = tuple(k for k in viz.SEA_LAYERS if k in (state.get(state.SEA) or []))
    if "currents" in sea and {CUR_U, CUR_V} & set(F.missing):
        st.info("These data have no currents (uo/vo): the map draws no current arrows.", icon=":material/info:")
        sea = tuple(k for k in sea if k != "currents")
    return sea


def sea_legend(sea: Sequence[str], records: Mapping[str, Sequence[Any]]) -> None:
    """Keys of the sea layers on the map: the depth ramp and where depth comes from, the arrows' scale."""
    from arctic_core.data import straits
    from arctic_core.viz import sea as sea_mod

    parts = []
    if "depth" in sea:
        lo, hi = sea_mod.DEPTH_RANGE
        t = [lo + f * (hi - lo) for f in (0.0, 0.25, 0.5, 0.75, 1.0)]
        grad = ", ".join(viz.hex_color(c) for c in sea_mod.depth_colors(t))
        n = len(records.get(viz.DEPTH_LAYER_ID) or [])
        charted = ", ".join(f"{s.name} {s.depth_m:.0f} m" for s in straits.STRAITS)
        ticks = "".join(f"<span>{v:.0f}{' +' if v == hi else ''}</span>" for v in t)
        parts.append(
            f'<div class="arctic-sea-depth"><b>Water depth (m)</b> · {n} cells of known depth: the charted '
            f"controlling depths ({html.escape(charted)}; no bathymetry file in the dashboard); other cells: not "
            f'known, no colour<div style="height:10px;border-radius:3px;background:linear-gradient(to right,{grad});">'
            f'</div><div style="display:flex;justify-content:space-between;font-size:11px;">{ticks}</div></div>'
        )
    if "currents" in sea:
        n = len(records.get(viz.CURRENT_LAYER_ID) or []) // 3
        parts.append(
            f'<div class="arctic-sea-currents" style="font-size:12px;margin-top:4px;"><b>Current arrows</b> · {n} '
            f"arrows, each the mean surface current of the cells within one H3 res-{sea_mod.ARROW_RES} cell "
            f"(~120 km); length {sea_mod.ARROW_KM_PER_KN:.0f} km per knot (longest {sea_mod.ARROW_MAX_KM:.0f} km), "
            "pointing the way the water flows</div>"
        )
    st.html('<div class="arctic-legend">' + "".join(parts) + "</div>")


def _pydeck_map(G: Any, F: Any, aoi: Any, layer: str, cls: str | None, frame: viz.MapFrame,
                overlay: Mapping[str, Sequence[dict[str, Any]]], markers: list[dict[str, Any]], *, selectable: bool,
                key: str, alt: str, extra: Sequence[Any] = (), sea: tuple[str, ...] = (),
                day: int | None = None) -> None:
    """The whole map as one st.pydeck_chart (web basemap on, or no deck.gl bundle): resent on every change."""
    hk = _hex_key(F, layer, cls, day)
    js, _, _, _ = cache.hex_layer(*hk, depth="depth" in sea)
    deck = viz.ice_deck(
        js,
        land=cache.land_layer(pipeline.aoi_bbox(aoi)),
        frame=frame,
        markers=markers,
        basemap=bool(state.get(state.BASEMAP)),
        tooltip_html=viz.tooltip_html(layer, depth="depth" in sea),
        highlight=viz.HIGHLIGHT_POLARIS if layer == "polaris" else viz.HIGHLIGHT,
        sea=cache.sea_layers(hk[:7], hk[7], sea) if sea else None,
        **overlay,
    )
    deck.layers = [*deck.layers, *extra]
    st.session_state[LAST_BASE_SENT] = len(js)
    if selectable:
        pkey = f"{key}_{state.get(state.MAP_NONCE)}"
        st.pydeck_chart(deck, on_select=functools.partial(on_pydeck_select, pkey, G, aoi),
                        selection_mode="single-object", key=pkey, height=constants.MAP_HEIGHT_PX, alt=alt)
    else:
        st.pydeck_chart(deck, key=key, height=constants.MAP_HEIGHT_PX, alt=alt)


def legend(layer: str, vmin: float, vmax: float) -> None:
    """Colour legend of the hexagons plus the marker, route and leg keys."""
    spec = viz.MAP_LAYERS[layer]
    stops = viz.legend_stops(spec, vmin, vmax)
    grad = ", ".join(c for _, c in stops)
    ticks = "".join(f"<span>{v:.2f}</span>" if layer != "polaris" else f"<span>{v:+.0f}</span>" for v, _ in stops)
    unit = "" if spec.unit in spec.label else f" ({html.escape(spec.unit)})"
    special = ""
    if layer == "polaris":
        special = (
            f'<span style="display:inline-block;width:12px;height:10px;background:{viz.hex_color(viz.SPECIAL_COLOR)};'
            'border:1px solid #8a7000;vertical-align:middle;"></span> special consideration (closed) &nbsp; '
            "red: RIO &lt; 0 (elevated risk, slowed) &nbsp; "
        )
    st.html(
        f'<div class="arctic-legend"><b>{html.escape(spec.label)}{unit}</b>'
        f'<div style="height:12px;border-radius:3px;background:linear-gradient(to right,{grad});"></div>'
        f'<div style="display:flex;justify-content:space-between;font-size:11px;">{ticks}</div>'
        '<div style="font-size:12px;margin-top:4px;">' + special + '<span style="color:#00c853;">●</span> start &nbsp; '
        '<span style="color:#d50000;">●</span> goal &nbsp; '
        '<span style="display:inline-block;width:18px;height:5px;background:#191919;opacity:0.55;'
        'vertical-align:middle;"></span> live hex route &nbsp; '
        '<span style="display:inline-block;width:18px;height:2px;background:#191919;vertical-align:middle;"></span>'
        ' its legs (○ waypoints: hover for ETA and speed) &nbsp; '
        '<span style="display:inline-block;width:12px;height:10px;background:#d6cdba;'
        'border:1px solid #786e5f;vertical-align:middle;"></span> land &nbsp; coloured lines: kept runs</div></div>'
    )
