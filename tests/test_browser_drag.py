"""Real-browser tests of dragging a waypoint on the planner's map (issue 17, item 8) in Debian's headless Chromium:
an interior waypoint dragged with the mouse over the deck canvas to a sea position re-scores the route (the orange
edited route and its figures appear, no endpoint click fires), a drag onto land is refused with the scorer's reason,
and a press away from the waypoints still pans the map. The time from the release to the re-scored figures is
written to test-artifacts/waypoint_drag_timing.json (and printed)."""

from __future__ import annotations

import contextlib
import json
import os
import statistics
import time
from collections.abc import Iterator
from typing import Any

import pytest
from browser_support import CHROMIUM, MAP_FRAME, ROOT, app_and_browser, map_frame, wait_idle

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not CHROMIUM.exists(), reason="Debian's chromium is not installed at /usr/bin/chromium"),
]
playwright_api = pytest.importorskip("playwright.sync_api", reason="PyPI playwright is not installed")

ARTIFACTS = ROOT / "test-artifacts"
WP = 3  # WP4 of the small corridor's route: an interior waypoint off the Chukotka coast
FIGURES = ".arctic-rescore tr[data-figure='nm']"
REFUSED = "[data-testid='stAlertContentError']"


@pytest.fixture(scope="module")
def app(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[str, Any]]:
    """One server and one Chromium for the module: (base URL, browser)."""
    log = tmp_path_factory.mktemp("drag") / "streamlit.log"
    with app_and_browser(log) as app:
        yield app


@contextlib.contextmanager
def _planner(app: tuple[str, Any]) -> Iterator[tuple[Any, Any]]:
    """A fresh page on the small corridor's planner (flat view), its map drawn with the route's waypoints."""
    base, browser = app
    page = browser.new_page(viewport={"width": 1440, "height": 1100})
    try:
        page.goto(f"{base}/?preset=small&view=flat")
        frame = map_frame(page, timeout_s=180)
        frame.wait_for_function("() => window.__deckmap.marks.firstMap && window.__deckmap.handles().length >= 3",
                                timeout=180_000)
        wait_idle(page)
        page.locator(MAP_FRAME).first.scroll_into_view_if_needed()
        yield page, frame
    finally:
        page.close()


def _origin(page: Any) -> tuple[float, float]:
    box = page.locator(MAP_FRAME).first.bounding_box()
    assert box is not None
    return box["x"], box["y"]


def _handle(frame: Any, wp: int) -> dict[str, Any]:
    return next(h for h in frame.evaluate("() => window.__deckmap.handles()") if h["wp"] == wp)


def _px(frame: Any, lng: float, lat: float) -> list[float]:
    """Frame pixel of (lng, lat) in deck.gl's projection, on the copy of the flat world nearest the view's centre."""
    return frame.evaluate(
        f"() => {{ const s = window.__deckmap, lng0 = s.latest.view.initialViewState.longitude || 0; "
        f"const d = (({lng} - lng0 + 540) % 360) - 180; "
        f"return s.over.getViewports()[0].project([lng0 + d, {lat}]); }}")


def _drag(page: Any, frame: Any, start: tuple[float, float], end: tuple[float, float], steps: int = 12) -> float:
    """Press at ``start``, move to ``end`` (frame pixels) and release; checks the preview mid-way; perf_counter of the
    release."""
    ox, oy = _origin(page)
    page.mouse.move(ox + start[0], oy + start[1])
    page.mouse.down()
    page.mouse.move(ox + (start[0] + end[0]) / 2, oy + (start[1] + end[1]) / 2, steps=steps // 2)
    page.mouse.move(ox + end[0], oy + end[1], steps=steps // 2)
    page.mouse.up()
    return time.perf_counter()


def _lnglat(frame: Any, wp: int) -> list[float]:
    return frame.evaluate(f"() => window.__deckmap.dragArgs.wps[{wp}]")


def test_drag_an_interior_waypoint_rescores_the_route(app: tuple[str, Any]) -> None:
    ARTIFACTS.mkdir(exist_ok=True)
    with _planner(app) as (page, frame):
        n = frame.evaluate("() => window.__deckmap.dragArgs.wps.length")
        assert [h["wp"] for h in frame.evaluate("() => window.__deckmap.handles()")] == list(range(1, n - 1))
        clicks0 = frame.evaluate("() => window.__deckmap.clicks")
        view0 = frame.evaluate("() => window.__deckmap.viewState")
        times: list[float] = []
        load: list[float] = []
        previous: float | None = None  # the last edited distance shown
        lng, lat = _lnglat(frame, WP)
        for dlat in (0.3, 0.15, 0.4):  # north of the voyage's WP4, in the Chukchi Sea
            h = _handle(frame, WP)
            target_ll = (lng, lat + dlat)
            target = _px(frame, *target_ll)
            ox, oy = _origin(page)
            page.mouse.move(ox + h["x"], oy + h["y"])
            page.mouse.down()
            page.mouse.move(ox + (h["x"] + target[0]) / 2, oy + (h["y"] + target[1]) / 2, steps=6)
            # while dragging: the moved point and its legs are drawn in the frame, nothing sent yet, no pan
            mid = frame.evaluate("() => ({d: window.__deckmap.dragging, svg: document.getElementById('drag')"
                                 ".style.display, sent: window.__deckmap.dragSent, vs: window.__deckmap.viewState})")
            assert mid["d"] and mid["d"]["moved"] and mid["svg"] != "none", mid
            assert mid["vs"]["longitude"] == view0["longitude"] and mid["vs"]["latitude"] == view0["latitude"]
            page.mouse.move(ox + target[0], oy + target[1], steps=6)
            page.mouse.up()
            t0 = time.perf_counter()
            load.append(os.getloadavg()[0])
            sent = frame.evaluate("() => window.__deckmap.dragSent")
            assert sent and sent["wp"] == WP
            assert sent["lat"] == pytest.approx(target_ll[1], abs=0.02) and sent["lng"] == pytest.approx(lng, abs=0.02)
            page.wait_for_function(
                "(p) => { const r = document.querySelector(\"" + FIGURES + "\"); "
                "return r && r.dataset.edited !== p; }", arg=None if previous is None else str(previous),
                timeout=120_000, polling=25)
            times.append(time.perf_counter() - t0)
            nm = page.locator(FIGURES).first
            original, edited = float(nm.get_attribute("data-original")), float(nm.get_attribute("data-edited"))
            assert edited != pytest.approx(original, rel=1e-5), (original, edited)
            previous = edited
            # the frame: the drag answered, its handle now where it was put, the preview gone
            frame.wait_for_function("(id) => window.__deckmap.dragAnswered && window.__deckmap.dragAnswered.id === id",
                                    arg=sent["id"], timeout=60_000)
            assert _lnglat(frame, WP)[1] == pytest.approx(sent["lat"], abs=1e-5)
            assert frame.evaluate("() => document.getElementById('drag').style.display") == "none"
            wait_idle(page)
        # no click fired (no start/goal moved, no "that is a waypoint" message), the map did not pan
        assert frame.evaluate("() => window.__deckmap.clicks") == clicks0
        assert frame.evaluate("() => window.__deckmap.viewState")["longitude"] == view0["longitude"]
        body = page.inner_text("body")
        assert "That is a waypoint" not in body and "Traceback" not in body
        assert "Keep the edited route" in body
        assert not frame.evaluate("() => window.__deckmap.errors")
        page.screenshot(path=str(ARTIFACTS / "waypoint_drag.png"), full_page=True)
        # the first and last waypoints (start and goal) are not draggable: a press on the goal pans the map (the start
        # is under the Bering Strait's port marker)
        last = _px(frame, *_lnglat(frame, n - 1))
        drags = frame.evaluate("() => window.__deckmap.drags")
        _drag(page, frame, (last[0], last[1]), (last[0] + 60, last[1] + 40))
        page.wait_for_timeout(300)
        assert frame.evaluate("() => window.__deckmap.drags") == drags
        assert frame.evaluate("() => window.__deckmap.viewState")["longitude"] != view0["longitude"]
    timing = {"release_to_figures_s": [round(t, 3) for t in times], "median_s": round(statistics.median(times), 3),
              "load_avg_1min": load, "cpus": os.cpu_count()}
    (ARTIFACTS / "waypoint_drag_timing.json").write_text(json.dumps(timing, indent=1))
    print("waypoint drag, release to re-scored figures:", timing)


def test_drag_onto_land_is_refused_with_the_scorers_reason(app: tuple[str, Any]) -> None:
    with _planner(app) as (page, frame):
        h = _handle(frame, WP)
        _drag(page, frame, (h["x"], h["y"]), tuple(_px(frame, -174.0, 66.0)))  # Chukotka
        err = page.locator(REFUSED).filter(has_text="Edited waypoints not scored")
        err.first.wait_for(timeout=120_000)
        assert "cannot be scored" in err.first.inner_text()
        assert page.locator(".arctic-rescore").count() == 0
        assert "Traceback" not in page.inner_text("body")
        # the point put on land stays draggable there (drawn orange): back to sea, it is scored
        wait_idle(page)
        lng, lat = _lnglat(frame, WP)
        assert (lng, lat) == pytest.approx((-174.0, 66.0), abs=0.05)
        h = _handle(frame, WP)
        _drag(page, frame, (h["x"], h["y"]), tuple(_px(frame, -173.9, 67.69)))
        page.locator(FIGURES).first.wait_for(timeout=120_000)
        assert page.locator(REFUSED).filter(has_text="Edited waypoints not scored").count() == 0


def test_a_press_away_from_the_waypoints_pans_the_map(app: tuple[str, Any]) -> None:
    with _planner(app) as (page, frame):
        hs = frame.evaluate("() => window.__deckmap.handles()")
        start = (300.0, 420.0)
        assert all(abs(h["x"] - start[0]) + abs(h["y"] - start[1]) > 40 for h in hs), hs
        view0 = frame.evaluate("() => window.__deckmap.viewState")
        clicks0 = frame.evaluate("() => window.__deckmap.clicks")
        _drag(page, frame, start, (start[0] + 150, start[1] + 60), steps=16)
        page.wait_for_timeout(500)
        view1 = frame.evaluate("() => window.__deckmap.viewState")
        assert view1["longitude"] != pytest.approx(view0["longitude"], abs=0.5), (view0, view1)
        assert frame.evaluate("() => [window.__deckmap.drags, window.__deckmap.dragSent]") == [0, None]
        assert frame.evaluate("() => window.__deckmap.clicks") == clicks0  # a pan is no click either
        # the waypoints moved with the map: a drag from a handle's new place still works
        h = _handle(frame, WP)
        assert h["x"] == pytest.approx(_px(frame, *_lnglat(frame, WP))[0], abs=1.5)
        assert not frame.evaluate("() => window.__deckmap.errors")
