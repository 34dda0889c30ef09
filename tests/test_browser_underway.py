"""Real-browser tests of issue 19's dashboard parts in Debian's headless Chromium: the Under way page (keep a run on
the planner, re-plan it from a fix off its track: the map frame draws the plan and the new route together, and no
request goes to any host but the app's own server) and the planner's "map clicks add via points" mode."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from browser_support import (
    CHROMIUM,
    DECK_CANVAS,
    MAP_FRAME,
    ROOT,
    app_and_browser,
    map_frame,
    mercator_px,
    wait_idle,
    wait_map_drawn,
)

from ui import planning, underway

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not CHROMIUM.exists(), reason="Debian's chromium is not installed at /usr/bin/chromium"),
]
playwright_api = pytest.importorskip("playwright.sync_api", reason="PyPI playwright is not installed")

ARTIFACTS = ROOT / "test-artifacts"
#: What the map frame holds in its overlay: per layer id, the number of records and the colours of the legs.
OVERLAY_JS = """() => { const s = window.__deckmap; return {
  drawn: s.lastDrawn, key: s.overlayKey, layers: s.overlay.map((l) => ({id: l.id, n: (l.props.data || []).length,
  colors: l.id === 'legs' ? [...new Set(l.props.data.map((d) => d.color.slice(0, 3).join(',')))] : [],
  names: l.id === 'endpoints' ? l.props.data.map((d) => d.name) : []}))}; }"""


@contextlib.contextmanager
def _app(tmp_path: Path) -> Iterator[tuple[str, Any]]:
    with app_and_browser(tmp_path / "streamlit.log") as app:
        yield app


def test_under_way_page_draws_plan_and_new_route_offline(tmp_path: Path) -> None:
    ARTIFACTS.mkdir(exist_ok=True)
    with _app(tmp_path) as (base, browser):
        page = browser.new_page(viewport={"width": 1440, "height": 1100})
        requests: list[str] = []
        page.on("request", lambda r: requests.append(r.url))
        page.goto(f"{base}/?preset=small&view=flat")
        map_frame(page)
        wait_idle(page)
        page.get_by_role("button", name="Run and keep").click()
        page.get_by_text("Waypoints of #1 exact").first.wait_for(timeout=120_000)
        wait_idle(page)
        page.locator("[data-testid='stSidebarNav']").get_by_text("Under way", exact=True).click()
        page.wait_for_function("() => location.pathname.endsWith('/Under_way')", timeout=60_000)
        frame = map_frame(page)
        wait_idle(page)
        frame.wait_for_function("() => { const d = window.__deckmap.lastDrawn; return d && "
                                "d.revision.startsWith('plan:'); }", timeout=60_000)
        before = frame.evaluate(OVERLAY_JS)
        legs = next(layer for layer in before["layers"] if layer["id"] == "legs")
        assert legs["colors"] == [",".join(map(str, underway.PLAN_COLOR))], before  # the plan alone
        page.get_by_role("textbox", name="Ship's position (fix)").fill("67°40.0′N 171°00.0′W")
        page.get_by_role("button", name="Re-plan from the fix").click()
        page.get_by_text("re-planned in").first.wait_for(timeout=120_000)
        frame.wait_for_function("() => { const d = window.__deckmap.lastDrawn; return d && "
                                "!d.revision.startsWith('plan:') && d.overlay === window.__deckmap.overlayKey; }",
                                timeout=60_000)
        wait_idle(page)
        after = frame.evaluate(OVERLAY_JS)
        by_id = {layer["id"]: layer for layer in after["layers"]}
        assert set(by_id["legs"]["colors"]) == {",".join(map(str, underway.PLAN_COLOR)), "25,25,25"}, after
        assert by_id["waypoints"]["n"] >= 2 and "fix" in by_id["endpoints"]["names"], after
        assert page.locator(MAP_FRAME).count() == 1
        body = page.inner_text("body")
        assert "Traceback" not in body and "leaves the plan at" in body
        assert page.locator("[data-testid='stDataFrame']").count() == 1  # what changed (a canvas grid)
        assert "preset=small" in page.url, page.url
        page.screenshot(path=str(ARTIFACTS / "page_under_way.png"), full_page=True)
    outside = [u for u in requests if not u.startswith(base) and not u.startswith(("data:", "blob:", "about:"))]
    assert requests and not outside, f"requests to other hosts: {outside[:5]}"


def test_map_clicks_add_via_points_in_order(tmp_path: Path) -> None:
    import h3

    from arctic_core import pipeline, viz

    G = pipeline.sea_graph(pipeline.load_aoi("small", None, None), 5)
    with _app(tmp_path) as (base, browser):
        page = browser.new_page(viewport={"width": 1440, "height": 1000})
        page.goto(f"{base}/?preset=small&view=flat")
        wait_map_drawn(page)
        wait_idle(page)
        page.get_by_text("Via points and no-go areas").first.click()
        page.get_by_role("button", name="Map clicks add via points").click()
        page.get_by_text("Next map click adds a via point").first.wait_for(timeout=30_000)
        wait_idle(page)
        box = page.locator(DECK_CANVAS).first.bounding_box()
        frame = viz.frame_for(G.lat, G.lng, view="flat")
        # a sea cell near the corridor's middle, well inside the first frame
        i = int(((G.lat - 69.0) ** 2 + ((G.lng % 360) - 183.0) ** 2).argmin())
        x, y = mercator_px(float(G.lat[i]), float(G.lng[i]), c_lat=frame.lat, c_lng=frame.lng, zoom=frame.zoom,
                           width=box["width"], height=box["height"])
        want = h3.int_to_str(int(G.cells[i]))
        for attempt in range(4):  # software WebGL can miss a click while it redraws
            page.mouse.move(box["x"] + x, box["y"] + y)
            page.wait_for_timeout(700)
            page.mouse.click(box["x"] + x, box["y"] + y)
            try:
                page.get_by_text(f"Via point 1 set to sea cell {want}").first.wait_for(timeout=8_000)
                break
            except playwright_api.TimeoutError:
                if attempt == 3:
                    raise
        wait_idle(page)
        frame_el = map_frame(page)
        frame_el.wait_for_function(f"() => window.__deckmap.overlay.some((l) => l.id === '{planning.VIA_LAYER_ID}')",
                                   timeout=60_000)
        assert "via=" in page.url, page.url
        assert page.locator("textarea").first.input_value().count(",") == 1  # the box lists the clicked point
        assert "Traceback" not in page.inner_text("body")
