"""The voyage in time (planner): a time slider under the map, the ship at that time on the ice of that moment.

The slider steps through the voyage of the route on show, from its departure to its arrival (an hour a step;
the ice days' midnights and the waypoints' ETAs are marked under it). The ship's position comes from the
route's own timed voyage (:func:`arctic_core.routing.track.positions_at`: each leg's great circle at the leg's
mean speed over ground) and the map shows the ice of the day the ship is in. The map and the slider are one
``st.fragment`` inside the planner's: a slider step reruns only them, and the map frame gets the same base and
overlay keys with a new ship (and, when the ship crosses midnight, another day's base file).
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import functools
import html
from typing import Any

import streamlit as st

from arctic_core.errors import ArcticCoreError
from arctic_core.routing import track
from ui import mapview, waypoints
from ui.runs import Run
from ui.runs import deg_min as _deg_min

#: Session key of the slider (a naive UTC datetime) and of the voyage it belongs to.
CLOCK = "voyage.clock"
_CLOCK_OF = "voyage.clock_of"


@dataclasses.dataclass(frozen=True)
class Moment:
    """The ship at the slider's time: position, course, leg, km sailed, and the ice day it is in."""

    t: dt.datetime  # naive UTC (the slider's value)
    lat: float
    lng: float
    course_deg: float
    leg: int  # 0-based: from waypoint leg + 1 to leg + 2
    sailed_km: float
    total_km: float
    day: int  # index of the features' day the ship is in
    date: str
    n_days: int


def _naive(iso: str) -> dt.datetime:
    t = dt.datetime.fromisoformat(iso)
    return (t.astimezone(dt.UTC) if t.tzinfo else t).replace(tzinfo=None)


def bounds(run: Run | None) -> tuple[dt.datetime, dt.datetime] | None:
    """(departure, arrival) of a run's voyage as naive UTC datetimes; None without a timed voyage."""
    if run is None or run.voyage_pending or not run.has_voyage or len(run.summary["legs"]) < 2:
        return None
    s = run.summary
    depart, arrive = _naive(s["depart"]), _naive(s["arrive"])
    return (depart, arrive) if arrive > depart else None


def _identity(run: Run) -> str:
    s = run.summary
    return f"{run.run_id}:{run.label}:{s['depart']}:{s['arrive']}:{len(s['legs'])}"


def clock(run: Run | None) -> dt.datetime | None:
    """The slider's time for ``run``, kept inside its voyage (a new route keeps the moment when it can)."""
    b = bounds(run)
    if b is None:
        return None
    ss = st.session_state
    t = ss.get(CLOCK)
    if not isinstance(t, dt.datetime):
        t = b[0]
    t = min(max(t, b[0]), b[1])
    ss[CLOCK] = t
    ss[_CLOCK_OF] = _identity(run)  # type: ignore[arg-type]
    return t


def moment(run: Run | None, F: Any) -> Moment | None:
    """Where the ship of ``run`` is at the slider's time, and the ice day it is in (None: no timed voyage)."""
    t = clock(run)
    if t is None or run is None:
        return None
    try:
        p = track.positions_at_times(run.summary["legs"], [t.replace(tzinfo=dt.UTC)])
    except ArcticCoreError:
        return None
    d0 = F.dates[0]
    hours = (t - dt.datetime(d0.year, d0.month, d0.day)).total_seconds() / 3600.0
    day = int(track.day_at(hours, len(F.dates)))
    return Moment(t=t, lat=float(p.lat[0]), lng=float(p.lng[0]), course_deg=float(p.course_deg[0]),
                  leg=int(p.leg[0]), sailed_km=float(p.sailed_km[0]), total_km=float(run.summary["legs_km"]),
                  day=day, date=str(F.dates[day]), n_days=len(F.dates))


def ship_marker(m: Moment | None, label: str) -> dict[str, Any] | None:
    """What the map frame draws as the ship (``ui.deckmap``'s ``ship``): position, course and a tooltip."""
    if m is None:
        return None
    where = f"{_deg_min(m.lat, 'N', 'S', 2)} {_deg_min(m.lng, 'E', 'W', 3)}"
    return {"lat": round(m.lat, 5), "lng": round(m.lng, 5), "course": round(m.course_deg, 1),
            "t": m.t.strftime("%Y-%m-%dT%H:%M"), "day": m.date,
            "tip": f"{label} at {m.t:%d %b %H:%M} UTC · {where} · course {m.course_deg:03.0f}°"}


#: The map's ship marker, inline beside the slider's readout (the same orange arrow).
_ARROW = ('<svg width="12" height="12" viewBox="0 0 24 24" style="vertical-align:-1px"><path d="M12 2 L19 21 L12 17 '
          'L5 21 Z" fill="#ff6f00" stroke="#1b2631" stroke-width="2" stroke-linejoin="round"/></svg>')


def time_slider(run: Run | None, m: Moment | None, *, routing_day: int) -> None:
    """The slider under the map and one line saying where the ship is and on which day's ice."""
    b = bounds(run)
    if b is None or m is None or run is None:
        return
    hours = (b[1] - b[0]).total_seconds() / 3600.0
    step = dt.timedelta(hours=1) if hours > 12 else dt.timedelta(minutes=10)
    st.slider(
        f"Voyage in time — {run.label}",
        min_value=b[0],
        max_value=b[1],
        step=step,
        key=CLOCK,
        format="DD MMM HH:mm [UTC]",
        help="Steps through the voyage from departure to arrival: the ship's position at that time (its legs at "
        "each leg's mean speed, as the waypoint table times them) on the ice of that day.",
    )
    n = len(run.summary["legs"])
    where = f"{_deg_min(m.lat, 'N', 'S', 2)} {_deg_min(m.lng, 'E', 'W', 3)}"
    note = ""
    if m.day != routing_day and not run.request.depart:  # a static voyage: timed on one day's ice
        note = f" · the ETAs were timed on the ice of day {routing_day + 1} (set a departure to time each day)"
    st.html(
        f'<div class="arctic-clock" data-lat="{m.lat:.5f}" data-lng="{m.lng:.5f}" data-day="{m.date}" '
        f'style="font-size:13px;">{_ARROW} <b>{m.t:%d %b %H:%M} UTC</b>: {html.escape(where)}, '
        f"course {m.course_deg:03.0f}°T, "
        f"leg WP{m.leg + 1}→WP{min(m.leg + 2, n)}, {m.sailed_km / 1.852:,.0f} of {m.total_km / 1.852:,.0f} nm "
        f"sailed · map: ice of <b>{m.date}</b> (day {m.day + 1} of {m.n_days}){html.escape(note)}</div>"
    )


@st.fragment
def map_in_time(G: Any, F: Any, aoi: Any, *, overlay: dict[str, Any], revision: str, run: Run | None,
                routing_day: int) -> None:
    """The planner's map with the ship at the slider's time, and the slider: reruns alone on a slider step."""
    dragged = st.session_state.pop(waypoints.DRAGGED, False)  # a waypoint dragged: the page re-scores it
    if st.session_state.pop(mapview.ENDPOINT_CLICKED, False) or dragged:
        st.rerun()  # a map click moved an endpoint: the sidebar shows it, so rerun the page
    m = moment(run, F)
    mapview.ice_map(G, F, aoi, overlay=overlay, selectable=True, key="ice_map", revision=revision,
                    ship=ship_marker(m, run.label if run is not None else ""), day=None if m is None else m.day,
                    drag=waypoints.drag_handles(run), on_drag=functools.partial(waypoints.on_drag, run))
    time_slider(run, m, routing_day=routing_day)
