"""Waypoint editing (planner): the waypoint table as an editor whose edited route is re-scored live.

The table under the map (``ui.voyage.waypoint_rows``) takes a new latitude/longitude for any interior waypoint,
in decimal degrees or degrees and minutes (``71°16.2′N``, ``071 16.2N``, ``71.27``; ``arctic_core.geo.
parse_latlng``). The edited route is scored by the library's route-file scorer (``ui.runs.rescore``: the
``score`` command's and the API's ``scoring.score_waypoints``) on the run's own problem, drawn on the map in
orange, and its km, hours, fuel and worst RIO are shown beside the original's. The first and last waypoints are
the start and goal: they are moved with the start/goal controls, not here.

An interior waypoint can also be dragged on the map (``ui.deckmap``: the frame draws the moved point and its two
legs while the pointer moves and sends one ``{drag: {id, wp, lat, lng}}`` on release). A drag is an edit like a
typed one, re-scored by the same path (:func:`current_edit`). Drags and typed edits merge as *the latest action
wins*: a drag folds the table's edits so far and the dragged position into the moved positions
(:data:`_MOVED`) and starts a fresh table showing them, so an edit typed afterwards sits on top of the drag (a
typed latitude alone keeps the dragged longitude) and a later drag of a row replaces what was typed there.
Typed text that does not parse is dropped by a drag. "Undo edits" clears both.

The editor's edits are in the session state when a rerun starts (like the weight sliders): the page re-scores
and draws the map first, then the editor under it. A re-score is kept per (run, positions), so reruns that do
not change a waypoint cost nothing.
"""

from __future__ import annotations

import dataclasses
import html
import re
from collections.abc import Mapping
from typing import Any

import streamlit as st

from arctic_core import geo, pipeline, viz
from arctic_core.errors import ArcticCoreError
from ui import cache, constants, state
from ui.runs import Run, deg_min, rescore
from ui.voyage import waypoint_rows

EDITOR = "voyage.wp_editor"  # + the run's identity: a new route gets a fresh table
_EDIT = "voyage.wp_edit"  # the last re-score: Edit
_NONCE = "voyage.wp_nonce"  # bumped by "Undo edits" and by a drag: a fresh editor
_MOVED = "voyage.wp_moved"  # {"of": identity, "rows": {row: (lat, lon)}}: moved by drags (and folded edits)
#: Set by a drag: the map's fragment then reruns the page, which re-scores the edit.
DRAGGED = "voyage.wp_dragged"
#: Colour of the edited route on the map (not one of the runs' colours).
EDIT_COLOR = (255, 111, 0)
EDITABLE = ("latitude", "longitude")


@dataclasses.dataclass(frozen=True)
class Edit:
    """The waypoints as edited, and their re-score (``run``) or why there is none (``error``)."""

    of: str  # identity of the run edited
    positions: tuple[tuple[float, float], ...]
    changed: tuple[int, ...]  # 0-based rows moved
    run: Run | None = None
    error: str | None = None


def _identity(run: Run) -> str:
    s = run.summary
    return viz.digest(f"{run.run_id}:{run.label}:{s.get('depart')}:{s.get('arrive')}:{s.get('legs_km')}")


def editor_key(run: Run) -> str:
    """Widget key of the editor of ``run``."""
    return f"{EDITOR}.{_identity(run)}.{st.session_state.get(_NONCE, 0)}"


def parse_position(lat_text: Any, lon_text: Any, wp: int) -> tuple[float, float]:
    """(lat, lon) of a waypoint typed as two cells; the core's one-line error naming the waypoint otherwise."""
    lat_s, lon_s = str(lat_text if lat_text is not None else "").strip(), str(lon_text or "").strip()
    if not lat_s or not lon_s:
        msg = f"WP{wp}: give both latitude and longitude"
        raise ValueError(msg)
    hemi = re.compile(r"[NSEW]\s*$", re.IGNORECASE)
    if hemi.search(lat_s) or hemi.search(lon_s):  # one cell in degrees and minutes: both with hemispheres
        lat_s, lon_s = _hemisphere(lat_s, "N", "S"), _hemisphere(lon_s, "E", "W")
    try:
        return geo.parse_latlng(f"{lat_s}, {lon_s}", f"WP{wp}")
    except ArcticCoreError as exc:
        msg = (f"{exc} — type decimal degrees (71.27, -169.5) or degrees and minutes with the hemisphere "
               "(71°16.2′N, 072°04.2′E)")
        raise ValueError(msg) from None


def _hemisphere(text: str, pos: str, neg: str) -> str:
    """A signed decimal cell (``-169.5``) in hemisphere form (``169.5W``); any other text as it is."""
    try:
        v = float(text)
    except ValueError:
        return text
    return f"{abs(v)}{pos if v >= 0 else neg}"


def _moved(run: Run) -> dict[int, tuple[float, float]]:
    """Rows of ``run`` moved by drags (and the edits folded in by them): row -> exact (lat, lon)."""
    m = st.session_state.get(_MOVED)
    if not isinstance(m, Mapping) or m.get("of") != _identity(run):
        return {}
    return dict(m.get("rows") or {})


def _table_rows(run: Run) -> dict[Any, Mapping[str, Any]]:
    """The editor's ``edited_rows`` (row -> typed cells) for ``run``."""
    value = st.session_state.get(editor_key(run))
    return dict((value or {}).get("edited_rows") or {}) if isinstance(value, Mapping) else {}


def table_rows(run: Run, moved: Mapping[int, tuple[float, float]] | None = None) -> list[dict[str, Any]]:
    """The waypoint table's rows: the voyage's, with the moved (dragged) positions in the position cells."""
    rows = waypoint_rows(run)
    for k, (la, lo) in (_moved(run) if moved is None else moved).items():
        if 0 <= k < len(rows):
            rows[k] = {**rows[k], "latitude": deg_min(la, "N", "S", 2),
                       "longitude": deg_min(geo.wrap_lng(lo), "E", "W", 3)}
    return rows


def edited_positions(run: Run, edited_rows: Mapping[Any, Mapping[str, Any]],
                     moved: Mapping[int, tuple[float, float]] | None = None) -> tuple[list[tuple[float, float]],
                                                                                      list[int], list[str]]:
    """The waypoints of ``run`` with the ``moved`` positions (default: this session's drags) and the editor's
    ``edited_rows`` over them applied: (positions, rows moved from the voyage's, problems).

    Unedited waypoints keep their exact positions (the table shows them rounded to 0.1′); so does the cell of an
    edited row that was not typed in.
    """
    legs = run.summary.get("legs") or []
    moved = _moved(run) if moved is None else moved
    rows = table_rows(run, moved)
    voyage = [(float(w["lat"]), float(w["lon"])) for w in legs]
    pos = [moved.get(k, p) for k, p in enumerate(voyage)]
    problems: list[str] = []
    for key, change in sorted(((int(k), v) for k, v in edited_rows.items()), key=lambda kv: kv[0]):
        if not 0 <= key < len(pos) or not any(c in change for c in EDITABLE):
            continue
        if key in (0, len(pos) - 1):
            role = "start" if key == 0 else "goal"
            problems.append(f"WP{key + 1} is the {role}: move it with the start/goal controls in the sidebar "
                            "(the table moves the waypoints between them)")
            continue
        lat_t = change.get("latitude", rows[key]["latitude"])
        lon_t = change.get("longitude", rows[key]["longitude"])
        try:
            p = parse_position(lat_t, lon_t, key + 1)
        except ValueError as exc:
            problems.append(str(exc))
            continue
        pos[key] = (p[0] if "latitude" in change else pos[key][0], p[1] if "longitude" in change else pos[key][1])
    changed = [k for k, (p, q) in enumerate(zip(pos, voyage, strict=True)) if p != q]
    return pos, changed, problems


#: Built problems are kept for re-scoring up to this resolution (a res-7 problem holds gigabytes of arcs).
MAX_CACHED_RES = 6


@st.cache_resource(show_spinner=False, max_entries=2)
def _built(request: pipeline.RouteRequest, *mtimes: float | None) -> pipeline.BuiltProblem:
    """The built problem of a run's request (read-only; shared by the sessions editing the same route): the
    second and later edits of a route skip assembling its costs again. ``mtimes``: of its files (part of the key)."""
    del mtimes
    return pipeline.build_problem(request)


def current_edit(run: Run | None) -> Edit | None:
    """The edit of ``run``'s waypoints in the editor (re-scored once per new set of positions); None: no edit."""
    if run is None or not run.has_voyage or run.voyage_pending:
        return None
    rows, dragged = _table_rows(run), _moved(run)
    if not rows and not dragged:
        return None
    positions, moved, problems = edited_positions(run, rows, dragged)
    ident = _identity(run)
    if problems:
        return Edit(ident, tuple(positions), tuple(moved), error="; ".join(problems))
    if not moved:
        return None
    last = st.session_state.get(_EDIT)
    if isinstance(last, Edit) and last.of == ident and last.positions == tuple(positions):
        return last
    lat, lng = [p[0] for p in positions], [p[1] for p in positions]
    try:
        req = run.request
        built = (_built(req, *(cache.mtime(f) for f in (req.data_path, req.aoi_path, req.vessel)))
                 if req.res <= MAX_CACHED_RES else None)
        scored = rescore(run, lat, lng, run_id=run.run_id, color=EDIT_COLOR, label=f"{run.label} edited",
                         built=built)
        edit = Edit(ident, tuple(positions), tuple(moved), run=scored)
    except ArcticCoreError as exc:
        edit = Edit(ident, tuple(positions), tuple(moved), error=str(exc))
    st.session_state[_EDIT] = edit
    return edit


def drag_handles(run: Run | None) -> list[list[float]] | None:
    """[lng, lat] of the waypoints the map lets one drag (the route the table follows, as edited: the frame
    drags its interior ones); None when the map shows no voyage to edit."""
    if run is None or not run.has_voyage or run.voyage_pending or len(run.summary.get("legs") or []) < 3:
        return None
    positions, _, _ = edited_positions(run, _table_rows(run))
    return [[round(float(geo.wrap_lng(lo)), 6), round(la, 6)] for la, lo in positions]


def on_drag(run: Run | None, drag: Mapping[str, Any]) -> None:
    """``ui.deckmap`` drag callback (``{"wp": 0-based waypoint, "lat", "lng"}``): the waypoint moved there, as if
    typed into the table. The table's edits so far are folded into the moved positions and a fresh table shows
    them (the latest action wins); the page then reruns (:data:`DRAGGED`) and re-scores."""
    import math

    if run is None or not run.has_voyage or run.voyage_pending:
        return
    n = len(run.summary.get("legs") or [])
    try:
        wp, lat, lng = int(drag["wp"]), float(drag["lat"]), float(drag["lng"])
    except (KeyError, TypeError, ValueError):
        return
    if not 0 < wp < n - 1 or not (math.isfinite(lat) and math.isfinite(lng)) or abs(lat) > 90:
        return  # the frame drags interior waypoints only
    positions, changed, _ = edited_positions(run, _table_rows(run))  # typed text that does not parse is dropped
    moved = {k: positions[k] for k in changed}
    moved[wp] = (round(lat, 6), round(float(geo.wrap_lng(lng)), 6))
    st.session_state[_MOVED] = {"of": _identity(run), "rows": moved}
    st.session_state[_NONCE] = st.session_state.get(_NONCE, 0) + 1  # a fresh table: the typed edits are folded in
    st.session_state[DRAGGED] = True


def overlay(edit: Edit | None) -> dict[str, list[dict[str, Any]]]:
    """Map records of the edited route (its legs and waypoints, orange; the scorer sails it over the grid's cells,
    so its waypoints are its own) and of the waypoints as edited (orange dots where they were dragged or typed:
    what the map drags; without a re-score, as a drag onto land left them, only these)."""
    if edit is None or not edit.changed:
        return {"legs": [], "waypoints": []}
    run = edit.run if edit.run is not None and edit.run.has_voyage else None
    scored = run is not None
    recs = viz.waypoint_records([{"lat": edit.positions[k][0], "lon": edit.positions[k][1]} for k in edit.changed],
                                name="edited", color=EDIT_COLOR)
    for k, r in zip(edit.changed, recs, strict=True):
        r["tip"] = r["h"] = f"WP{k + 1} as edited{'' if scored else ': not scored (see the waypoint table)'}"
    if run is None:
        return {"legs": [], "waypoints": recs}
    wps = run.summary["legs"]
    lat, lng = [w["lat"] for w in wps], [w["lon"] for w in wps]
    return {"legs": viz.leg_paths(lat, lng, color=EDIT_COLOR),
            "waypoints": [*viz.waypoint_records(wps, name=run.label, color=EDIT_COLOR), *recs]}


def _figures(run: Run) -> dict[str, float | None]:
    s = run.summary
    pol = s.get("polaris") or {}
    return {"nm": None if s.get("legs_km") is None else s["legs_km"] / 1.852, "hours": s.get("hours"),
            "fuel_t": s.get("fuel_t"), "worst_rio": pol.get("worst_rio") if pol.get("ice_class") else None,
            "objective": s.get("objective")}


_LABELS = {"nm": ("Distance", "nm", 0), "hours": ("Sailing time", "h", 1), "fuel_t": ("Fuel", "t", 1),
           "worst_rio": ("Worst RIO", "", 1), "objective": ("Objective", "", 2)}


def comparison_html(original: Run, edited: Run) -> str:
    """The edited route's figures beside the original's (one HTML table; ``data-*`` carry the numbers)."""
    a, b = _figures(original), _figures(edited)
    rows = []
    for k, (label, unit, nd) in _LABELS.items():
        x, y = a[k], b[k]
        if x is None and y is None:
            continue
        fx = "n/a" if x is None else f"{x:,.{nd}f}"
        fy = "n/a" if y is None else f"{y:,.{nd}f}"
        d = "" if x is None or y is None else f"{y - x:+,.{nd}f}"
        rows.append(f'<tr data-figure="{k}" data-original="{x}" data-edited="{y}"><td>{label}'
                    f'{" (" + unit + ")" if unit else ""}</td><td>{fx}</td><td><b>{fy}</b></td><td>{d}</td></tr>')
    gap = edited.gap_pct
    gap_txt = "" if gap is None else f" · gap to the certified optimum {gap:.2f} %"
    return ('<div class="arctic-rescore" style="font-size:13px;"><b>Re-scored</b> (as <code>arctic-route score'
            f"</code> scores a route file; drawn in orange on the map){html.escape(gap_txt)}"
            '<table style="border-collapse:collapse;margin-top:2px;"><tr><th></th><th>original</th><th>edited</th>'
            "<th>change</th></tr>" + "".join(rows) + "</table></div>")


def _undo() -> None:
    st.session_state[_NONCE] = st.session_state.get(_NONCE, 0) + 1
    st.session_state.pop(_EDIT, None)
    st.session_state.pop(_MOVED, None)  # the drags too


def _keep(edit: Edit) -> None:
    """Button callback: add the re-scored route to this session's runs (Compare, downloads)."""
    from ui.widgets import next_color

    if edit.run is None:
        return
    n = state.get(state.RUN_COUNTER) + 1
    run = dataclasses.replace(edit.run, run_id=n, color=next_color(n - 1), label=f"#{n} edited")
    state.put(state.RUNS, [*state.get(state.RUNS), run][-constants.MAX_RUNS:])
    state.put(state.RUN_COUNTER, n)
    _undo()


def waypoint_editor(run: Run, edit: Edit | None) -> None:
    """The waypoint table with editable latitude/longitude, then the re-score of the edit (or why it failed)."""
    rows = table_rows(run)
    if not rows:
        return
    cols = list(rows[0])
    st.data_editor(
        rows,
        key=editor_key(run),
        hide_index=True,
        width="stretch",
        height=min(38 + 35 * len(rows), 320),
        num_rows="fixed",
        disabled=[c for c in cols if c not in EDITABLE],
        column_config={
            "latitude": st.column_config.TextColumn("latitude ✎", help="Type a new latitude of an interior "
                                                    "waypoint: 71.27 or 71°16.2′N"),
            "longitude": st.column_config.TextColumn("longitude ✎", help="Type a new longitude: 72.07, -169.5 or "
                                                     "072°04.2′E"),
        },
    )
    if edit is None:
        st.caption("Edit an interior waypoint's latitude or longitude (decimal or degrees and minutes), or drag it "
                   "on the map, to re-score the route through it.")
        return
    if edit.error:
        st.error(f"Edited waypoints not scored: {edit.error}", icon=":material/error:")
    elif edit.run is not None:
        st.html(comparison_html(run, edit.run))
        for w in edit.run.summary.get("warnings") or []:
            st.caption(f"⚠ {w}")
    c1, c2 = st.columns(2)
    c1.button("Keep the edited route", on_click=_keep, args=(edit,), disabled=edit.run is None, width="stretch",
              key="voyage.wp_keep", help="Add it to this session's runs (Compare, route files).")
    c2.button("Undo edits", on_click=_undo, width="stretch", key="voyage.wp_undo")
