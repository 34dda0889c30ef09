"""AppTest and unit tests of dragging a waypoint on the planner's map (issue 17, item 8): the map frame's
``{drag: {id, wp, lat, lng}}`` value becomes an edit of that waypoint as if typed into the table, re-scored by the same
path (``ui.waypoints.current_edit``), merged with the table's edits (the latest action wins), cleared by "Undo edits";
drags of the start or goal are ignored, a drag onto land is refused with the scorer's reason."""

from __future__ import annotations

import itertools
import json
from typing import Any

import pytest
from apptest_support import button as _button
from apptest_support import run_app as _app
from streamlit.proto.WidgetStates_pb2 import WidgetState
from streamlit.testing.v1 import AppTest

from ui import deckmap, waypoints

LIVE = "solve.live"
ORANGE = (255, 111, 0)
_IDS = itertools.count(1)


def _map(at: AppTest) -> Any:
    return next(c for c in at.get("component_instance") if c.proto.id.endswith("ice_map"))


def _map_args(at: AppTest) -> dict[str, Any]:
    return json.loads(_map(at).proto.json_args)


def _html(at: AppTest, cls: str) -> list[str]:
    return [h.proto.body for h in at.get("html") if f'class="{cls}"' in h.proto.body]


def _drag(at: AppTest, wp: int, lat: float, lng: float, drag_id: str | None = None) -> AppTest:
    """Rerun with the map frame's value after a drag of waypoint ``wp`` (0-based) to (lat, lng)."""
    comp_id = _map(at).proto.id
    states = at._tree.get_widget_states()
    others = [w for w in states.widgets if w.id != comp_id]
    del states.widgets[:]
    states.widgets.extend(others)
    value = {"drag": {"id": drag_id or f"test:{next(_IDS)}", "wp": wp, "lat": lat, "lng": lng}}
    states.widgets.append(WidgetState(id=comp_id, json_value=json.dumps(value)))
    return at._run(states)


def _edit(at: AppTest, rows: dict[int, dict[str, str]]) -> AppTest:
    """Rerun with the waypoint editor holding ``rows`` edits, as the browser's data editor sends them."""
    editor = next(d for d in at.dataframe if "voyage.wp_editor" in d.proto.id)
    states = at._tree.get_widget_states()
    others = [w for w in states.widgets if w.id != editor.proto.id]
    del states.widgets[:]
    states.widgets.extend(others)
    value = {"edited_rows": {str(k): v for k, v in rows.items()}, "added_rows": [], "deleted_rows": []}
    states.widgets.append(WidgetState(id=editor.proto.id, string_value=json.dumps(value)))
    return at._run(states)


def _edited(at: AppTest) -> waypoints.Edit:
    edit = at.session_state["voyage.wp_edit"]
    assert isinstance(edit, waypoints.Edit)
    return edit


def _orange_legs(at: AppTest) -> bool:
    overlay = json.loads(_map_args(at)["overlay"])
    return any(tuple(r["color"][:3]) == ORANGE for layer in overlay if layer.get("id") == "legs" for r in layer["data"])


def _figure(at: AppTest, name: str) -> float:
    fig = _html(at, "arctic-rescore")
    assert fig, "no re-scored figures"
    row = next(r for r in fig[0].split("<tr") if f'data-figure="{name}"' in r)
    return float(row.split('data-edited="')[1].split('"')[0])


def test_a_drag_is_rescored_as_the_same_typed_edit() -> None:
    at = _app()
    live = at.session_state[LIVE]
    wps = live.summary["legs"]
    endpoints = (at.session_state["route.start"], at.session_state["route.goal"])
    args = _map_args(at)
    assert args["drag"]["wps"][3] == pytest.approx([wps[3]["lon"], wps[3]["lat"]], abs=1e-6)
    assert args["drag"]["done"] is None
    lat = round(wps[3]["lat"] + 0.3, 6)
    at = _drag(at, 3, lat, wps[3]["lon"], drag_id="d:1")
    assert not at.exception and not at.error, [e.value for e in at.error]
    edit = _edited(at)
    assert edit.changed == (3,) and edit.positions[3] == pytest.approx((lat, wps[3]["lon"]))
    assert _orange_legs(at)
    overlay = json.loads(_map_args(at)["overlay"])
    where = [r["position"] for layer in overlay if layer.get("id") == "waypoints" for r in layer["data"]
             if r["tip"].startswith("WP4 as edited")]
    assert where == [pytest.approx([wps[3]["lon"], lat])]  # the dragged point is drawn where it was put
    nm_drag = _figure(at, "nm")
    args = _map_args(at)
    assert args["drag"]["done"] == "d:1"  # the frame hides its preview once the page answered this drag
    assert args["drag"]["wps"][3] == pytest.approx([wps[3]["lon"], lat], abs=1e-6)  # the handle where it was put
    # the table shows the dragged position
    editor = next(d for d in at.dataframe if "voyage.wp_editor" in d.proto.id)
    assert editor.value["latitude"].iloc[3] == waypoints.deg_min(lat, "N", "S", 2)
    # a drag is not a click: no endpoint moved, no "that is a waypoint" warning
    assert at.session_state[LIVE] is live
    assert (at.session_state["route.start"], at.session_state["route.goal"]) == endpoints
    assert at.session_state["map.message"] is None
    # the same position typed into a fresh session's table: the same re-score (one scorer)
    typed = _app()
    typed = _edit_typed(typed, 3, f"{lat:.6f}", f"{wps[3]['lon']:.6f}")
    assert _figure(typed, "nm") == pytest.approx(nm_drag, rel=1e-9)
    # the value sent again (a rerun of the frame) is not a second drag
    at = _drag(at, 3, lat, wps[3]["lon"], drag_id="d:1")
    assert _edited(at).positions[3] == pytest.approx((lat, wps[3]["lon"]))


def _edit_typed(at: AppTest, row: int, lat: str, lon: str) -> AppTest:
    return _edit(at, {row: {"latitude": lat, "longitude": lon}})


def test_a_drag_onto_land_says_why_and_stays_draggable() -> None:
    at = _app()
    at = _drag(at, 3, 66.0, -174.0)  # Chukotka
    assert not at.exception
    errors = [e.value for e in at.error]
    assert any("Edited waypoints not scored" in e and "cannot be scored" in e for e in errors), errors
    assert not _html(at, "arctic-rescore") and not _orange_legs(at)
    # the point put on land is drawn (orange, unscored) where the frame lets one drag it back
    overlay = json.loads(_map_args(at)["overlay"])
    dots = [r for layer in overlay if layer.get("id") == "waypoints" for r in layer["data"]
            if tuple(r["color"][:3]) == ORANGE and "not scored" in r["tip"]]
    assert [d["position"] for d in dots] == [[-174.0, 66.0]]
    assert _map_args(at)["drag"]["wps"][3] == [-174.0, 66.0]
    wps = at.session_state[LIVE].summary["legs"]
    at = _drag(at, 3, wps[3]["lat"] + 0.3, wps[3]["lon"])  # back to sea: scored
    assert not at.error and _html(at, "arctic-rescore")


@pytest.mark.parametrize("wp", [0, 6, 99, -1])
def test_the_start_goal_and_unknown_waypoints_cannot_be_dragged(wp: int) -> None:
    at = _app()
    n = len(at.session_state[LIVE].summary["legs"])
    assert n == 7
    at = _drag(at, wp, 67.0, -172.0)
    assert not at.exception and not at.error
    assert "voyage.wp_edit" not in at.session_state and not _html(at, "arctic-rescore")


def test_drags_and_typed_edits_merge_the_latest_wins() -> None:
    at = _app()
    wps = at.session_state[LIVE].summary["legs"]
    # a typed edit of WP3, then a drag of WP4: both are in the edited route (the typed edit is kept)
    at = _edit(at, {2: {"latitude": f"{wps[2]['lat'] + 0.2:.4f}"}})
    assert _edited(at).changed == (2,)
    at = _drag(at, 3, wps[3]["lat"] + 0.3, wps[3]["lon"] + 0.2)
    e = _edited(at)
    assert e.changed == (2, 3) and e.run is not None
    assert e.positions[2] == pytest.approx((round(wps[2]["lat"] + 0.2, 4), wps[2]["lon"]))
    assert e.positions[3] == pytest.approx((wps[3]["lat"] + 0.3, wps[3]["lon"] + 0.2))
    # then the dragged WP4's latitude typed: the table wins for it, the dragged longitude is kept exactly
    at = _edit(at, {3: {"latitude": "67 30.0N"}})
    e = _edited(at)
    assert e.positions[3] == pytest.approx((67.5, wps[3]["lon"] + 0.2)) and e.changed == (2, 3)
    # and a drag of WP4 after that typed edit: the drag wins
    at = _drag(at, 3, wps[3]["lat"] + 0.1, wps[3]["lon"])
    e = _edited(at)
    assert e.positions[3] == pytest.approx((wps[3]["lat"] + 0.1, wps[3]["lon"]))
    assert e.positions[2] == pytest.approx((round(wps[2]["lat"] + 0.2, 4), wps[2]["lon"]))
    # "Undo edits" clears drags and typed edits alike
    _button(at, "Undo edits").click().run()
    assert not at.exception and not _html(at, "arctic-rescore") and not _orange_legs(at)
    assert _map_args(at)["drag"]["wps"][3] == pytest.approx([wps[3]["lon"], wps[3]["lat"]], abs=1e-6)


def test_keep_a_dragged_route() -> None:
    at = _app()
    wps = at.session_state[LIVE].summary["legs"]
    at = _drag(at, 2, wps[2]["lat"] + 0.2, wps[2]["lon"])
    scored = _edited(at).run
    assert scored is not None and scored.summary["legs_km"] != pytest.approx(at.session_state[LIVE].summary["legs_km"])
    _button(at, "Keep the edited route").click().run()
    assert not at.exception
    kept = at.session_state["runs.list"]
    assert len(kept) == 1 and kept[0].kind == "edited"
    assert kept[0].summary["legs_km"] == pytest.approx(scored.summary["legs_km"])
    assert "voyage.wp_moved" not in at.session_state  # kept: the drags are done with


def test_on_change_sends_a_drag_to_on_drag_once_and_never_to_on_click(monkeypatch: pytest.MonkeyPatch) -> None:
    state: dict[str, Any] = {}
    monkeypatch.setattr(deckmap.st, "session_state", state)
    clicks: list[Any] = []
    drags: list[Any] = []
    state["m"] = {"drag": {"id": "a:1", "wp": 2, "lat": 70.0, "lng": 170.0}}
    deckmap._on_change("m", clicks.append, drags.append)
    deckmap._on_change("m", clicks.append, drags.append)  # the same value again
    assert [d["id"] for d in drags] == ["a:1"] and not clicks
    deckmap._on_change("m", clicks.append, None)  # a map without dragging: a drag is not a click either
    state["m"] = {"click": {"id": "a:2", "layer": "ice-cells", "h": "x"}}
    deckmap._on_change("m", clicks.append, drags.append)
    assert [c["id"] for c in clicks] == ["a:2"] and len(drags) == 1


def test_no_handles_without_a_voyage() -> None:
    assert waypoints.drag_handles(None) is None
    at = _app()
    live = at.session_state[LIVE]
    import dataclasses

    pending = dataclasses.replace(live, summary={**live.summary, "legs": live.summary["legs"][:2]})
    assert waypoints.drag_handles(pending) is None  # no interior waypoint
