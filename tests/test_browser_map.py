"""Real-browser tests of the planner's map (issue 17) in Debian's headless Chromium: the first picture of the ice
before deck.gl, no request to any host but the app's own server on any page, the map furniture (scale bar, cursor
position, labels, zoom/reset), a port marker click setting an endpoint, and a failing back end showing its reason.
Screenshots of every page go to test-artifacts/."""

from __future__ import annotations

import base64
import contextlib
import json
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from browser_support import (
    CHROMIUM,
    MAP_FRAME,
    ROOT,
    app_and_browser,
    ice_pixel_fraction,
    map_frame,
    wait_idle,
)

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not CHROMIUM.exists(), reason="Debian's chromium is not installed at /usr/bin/chromium"),
]
playwright_api = pytest.importorskip("playwright.sync_api", reason="PyPI playwright is not installed")

ARTIFACTS = ROOT / "test-artifacts"
#: The other pages: (sidebar link, URL path Streamlit derives from the page file).
PAGES = (("Compare runs", "Compare"), ("Ice data", "Data"), ("Benchmarks", "Benchmarks"), ("What-if sweep", "Sweep"))
DM = re.compile(r"^\d\d°\d\d\.\d′[NS] \d{3}°\d\d\.\d′[EW]$")


@contextlib.contextmanager
def _app(tmp_path: Path) -> Iterator[tuple[str, Any]]:
    """A fresh server and a Chromium browser: yields (base URL, browser)."""
    with app_and_browser(tmp_path / "streamlit.log") as app:
        yield app


def _first_map(frame: Any, timeout_s: float = 120.0) -> dict[str, Any]:
    frame.wait_for_function("() => window.__deckmap && window.__deckmap.marks.firstMap", timeout=timeout_s * 1000)
    return frame.evaluate("() => window.__deckmap.marks")


def test_first_picture_before_deck_gl_and_no_outside_requests(tmp_path: Path) -> None:
    """A fresh browser context: the ice is painted from the preview before deck.js runs, the interactive map
    follows, and every request of every page goes to the app's own server."""
    ARTIFACTS.mkdir(exist_ok=True)
    with _app(tmp_path) as (base, browser):
        ctx = browser.new_context(viewport={"width": 1440, "height": 1000})
        page = ctx.new_page()
        requests: list[str] = []
        page.on("request", lambda r: requests.append(r.url))
        page.goto(f"{base}/?preset=nsr")
        frame = map_frame(page)
        marks = _first_map(frame)
        assert "previewPainted" in marks and "deckParsed" in marks, marks
        assert marks["previewPainted"] <= marks["deckParsed"] <= marks["firstMap"], marks
        shown = frame.evaluate("() => document.getElementById('preview').toDataURL('image/png')")
        assert ice_pixel_fraction(base64.b64decode(shown.split(",", 1)[1])) > 0.05, "the first picture shows no ice"
        wait_idle(page)
        assert ice_pixel_fraction(page.locator(MAP_FRAME).first.screenshot()) > 0.05
        page.screenshot(path=str(ARTIFACTS / "page_planner.png"), full_page=True)
        (ARTIFACTS / "first_map_marks.json").write_text(
            json.dumps({k: v - marks["frame"] for k, v in marks.items()}, indent=1))
        for link, name in PAGES:  # through the sidebar, in the same session, as a user goes
            page.locator("[data-testid='stSidebarNav']").get_by_text(link, exact=True).click()
            page.wait_for_function(f"() => location.pathname.endsWith('/{name}')", timeout=60_000)
            wait_idle(page)
            page.wait_for_timeout(1500)
            page.screenshot(path=str(ARTIFACTS / f"page_{name.lower()}.png"), full_page=True)
            assert "Traceback" not in page.inner_text("body"), name
            assert "preset=nsr" in page.url, f"{name} dropped the shareable link: {page.url}"
        ctx.close()
    outside = [u for u in requests if not u.startswith(base) and not u.startswith(("data:", "blob:", "about:"))]
    assert requests and not outside, f"requests to other hosts: {outside[:5]}"


def test_map_furniture_scale_cursor_labels_zoom(tmp_path: Path) -> None:
    with _app(tmp_path) as (base, browser):
        page = browser.new_page(viewport={"width": 1440, "height": 1000})
        page.goto(f"{base}/?preset=nsr&view=flat")
        frame = map_frame(page)
        _first_map(frame)
        wait_idle(page)
        scale = frame.locator("#scale").inner_text()
        assert re.search(r"\d+ nm", scale) and re.search(r"\d+ km", scale), scale
        # the bars' lengths say the same distance as the map: metres per pixel at the centre, Web Mercator
        vs = frame.evaluate("() => window.__deckmap.viewState")
        import math

        m_px = 2 * math.pi * 6371008.8 * math.cos(math.radians(vs["latitude"])) / (512 * 2 ** vs["zoom"])
        nm = float(frame.locator("#scale").get_attribute("data-nm"))
        bar = frame.locator("#scale .bar").first.bounding_box()
        assert bar is not None and abs(bar["width"] - nm * 1852 / m_px) <= 2.5
        labels = frame.evaluate("() => [...document.querySelectorAll('.lbl')]"
                                ".filter(e => e.style.display !== 'none').map(e => e.textContent)")
        for want in ("Laptev Sea", "Kara Sea", "Vilkitsky Strait", "Sannikov Strait", "70°N", "Sabetta",
                     "Bering Strait"):
            assert want in labels, (want, labels)
        # the cursor readout: degrees and minutes of the point under the mouse (deck's own unprojection)
        box = page.locator(MAP_FRAME).first.bounding_box()
        assert box is not None
        x, y = 300.0, 250.0
        page.mouse.move(box["x"] + x, box["y"] + y)
        page.wait_for_timeout(600)
        text = frame.locator("#cursor").inner_text().strip()
        assert DM.match(text), text
        lng, lat = frame.evaluate(f"() => window.__deckmap.over.getViewports()[0].unproject([{x}, {y}])")
        parts = re.match(r"(\d+)°(\d+\.\d)′([NS]) (\d+)°(\d+\.\d)′([EW])", text)
        assert parts is not None
        d1, m1, h1, d2, m2, h2 = parts.groups()
        assert abs((int(d1) + float(m1) / 60) * (1 if h1 == "N" else -1) - lat) < 0.05
        got_lng = (int(d2) + float(m2) / 60) * (1 if h2 == "E" else -1)
        assert abs((got_lng - lng + 180) % 360 - 180) < 0.05
        # zoom in, then reset
        z0 = frame.evaluate("() => window.__deckmap.viewState.zoom")
        frame.locator("#zin").click()
        page.wait_for_timeout(400)
        assert frame.evaluate("() => window.__deckmap.viewState.zoom") == pytest.approx(z0 + 1)
        assert float(frame.locator("#scale").get_attribute("data-metres-per-px")) < m_px * 0.6  # the bars re-scaled
        frame.locator("#reset").click()
        page.wait_for_timeout(400)
        assert frame.evaluate("() => window.__deckmap.viewState.zoom") == pytest.approx(z0)
        assert not frame.evaluate("() => window.__deckmap.errors")
        page.screenshot(path=str(ARTIFACTS / "map_furniture.png"))


def test_port_marker_click_sets_the_start(tmp_path: Path) -> None:
    with _app(tmp_path) as (base, browser):
        page = browser.new_page(viewport={"width": 1440, "height": 1000})
        page.goto(f"{base}/?preset=small&view=flat")
        frame = map_frame(page)
        _first_map(frame)
        wait_idle(page)
        ports = frame.locator(".lbl.port:not(.off)")
        names = ports.all_inner_texts()
        assert names == ["Bering Strait"], names  # the only port the small corridor's grid reaches
        grey = frame.locator(".lbl.port.off").all_inner_texts()
        assert "Pevek" in grey and "Murmansk" in grey
        frame.locator(".lbl.port.off", has_text="Pevek").first.click()  # outside: nothing happens
        for attempt in range(3):  # a click can land while the map redraws
            ports.first.click()
            try:
                page.get_by_text(re.compile(r"Start set to sea cell .*Bering Strait")).first.wait_for(timeout=15_000)
                break
            except playwright_api.TimeoutError:
                if attempt == 2:
                    raise
        wait_idle(page)
        assert "Next map click sets the goal" in page.inner_text("body")


def test_failing_back_end_shows_its_reason(tmp_path: Path) -> None:
    from arctic_core import solvers

    if solvers.unavailable_reason("gurobi") or not solvers.size_limit_reason("gurobi", 20_000, 2_000):
        pytest.skip("needs gurobipy with a size-limited licence (the pip one)")
    with _app(tmp_path) as (base, browser):
        page = browser.new_page(viewport={"width": 1440, "height": 1000})
        page.goto(f"{base}/?preset=small&solver=gurobi")
        map_frame(page)
        wait_idle(page)
        page.get_by_text("will refuse this problem").first.wait_for(timeout=30_000)  # before pressing
        page.get_by_role("button", name="Run and keep").click()
        err = page.locator("[data-testid='stAlertContentError']").filter(has_text="gurobi failed").first
        err.wait_for(timeout=120_000)
        text = err.inner_text()
        assert "size-limited" in text and "Fixes" in text, text
        page.screenshot(path=str(ARTIFACTS / "failing_back_end.png"), full_page=True)
