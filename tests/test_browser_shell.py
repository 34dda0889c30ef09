"""Real-browser test of the planner's shell (ui/shell.py) on the server scripts/run.sh starts (dashboard.py), in
Debian's headless Chromium: a link's first visitor gets Streamlit's page unchanged; the next fresh browser gets the
first picture of the ice in the page itself, before the map frame exists, where the frame then appears; the picture
shows ice, takes no clicks, stays until the frame has drawn its interactive map (the frame skips its own first
picture), and no request leaves the app's server.
Screenshots go to test-artifacts/."""

from __future__ import annotations

import base64
from pathlib import Path

import pytest
from browser_support import (
    CHROMIUM,
    MAP_FRAME,
    ROOT,
    app_and_browser,
    ice_pixel_fraction,
    map_frame,
)

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not CHROMIUM.exists(), reason="Debian's chromium is not installed at /usr/bin/chromium"),
]
playwright_api = pytest.importorskip("playwright.sync_api", reason="PyPI playwright is not installed")

ARTIFACTS = ROOT / "test-artifacts"
LINK = "/?preset=nsr"
SHELL = "() => window.__arcticShell ? {marks: window.__arcticShell.marks, state: window.__arcticShell.state, " \
        "rect: window.__arcticShell.rect, errors: window.__arcticShell.errors} : null"


def _frame_painted(page: object, timeout_s: float = 120.0) -> dict[str, float]:
    """The map frame's marks once it shows ice: its own first picture, or (under the shell) its interactive map."""
    frame = map_frame(page, timeout_s)
    frame.wait_for_function("() => window.__deckmap.marks.previewPainted || window.__deckmap.marks.firstMap",
                            timeout=timeout_s * 1000)
    return frame.evaluate("() => window.__deckmap.marks")


def test_the_shell_shows_the_links_ice_before_streamlits_page(tmp_path: Path) -> None:
    ARTIFACTS.mkdir(exist_ok=True)
    with app_and_browser(tmp_path / "streamlit.log") as (base, browser):
        first = browser.new_context(viewport={"width": 1440, "height": 900}).new_page()
        first.goto(base + LINK)
        _frame_painted(first)
        assert first.evaluate(SHELL) is None, "a link no session has opened gets Streamlit's page unchanged"
        first.context.close()

        ctx = browser.new_context(viewport={"width": 1440, "height": 900})
        page = ctx.new_page()
        outside: list[str] = []
        page.on("request", lambda r: outside.append(r.url) if not r.url.startswith(base) else None)
        page.goto(base + LINK, wait_until="commit")
        page.wait_for_function("() => window.__arcticShell && window.__arcticShell.marks.painted",
                               timeout=30_000)
        page.screenshot(path=str(ARTIFACTS / "page_planner_shell.png"))
        png = page.evaluate("() => window.__arcticShell.canvas.toDataURL('image/png')")
        assert ice_pixel_fraction(base64.b64decode(png.split(",", 1)[1])) > 0.05, "the shell's picture has no ice"
        assert page.locator("#arctic-shell").evaluate("e => getComputedStyle(e).pointerEvents") == "none"
        marks = _frame_painted(page)
        page.wait_for_function("() => window.__arcticShell.state !== 'loading'", timeout=30_000)
        shell = page.evaluate(SHELL)
        assert shell["state"] == "handed over", shell
        assert "previewByShell" in marks and "previewPainted" not in marks, \
            f"the frame drew its own picture under the shell's: {marks}"
        assert not shell["errors"], shell
        assert shell["marks"]["painted"] < marks["frame"], "the picture was on screen before the map frame existed"
        assert shell["marks"]["handedOver"] >= min(v for k, v in marks.items()
                                                   if k in ("previewPainted", "firstMap"))
        box = page.locator(MAP_FRAME).first.bounding_box()
        assert box is not None
        assert all(abs(a - b) <= 2 for a, b in zip(shell["rect"], (box["x"], box["y"], box["width"],
                                                                  box["height"]), strict=True)), (shell, box)
        page.wait_for_function("() => !document.getElementById('arctic-shell')", timeout=5_000)
        page.screenshot(path=str(ARTIFACTS / "page_planner_after_shell.png"))
        assert not outside, f"requests to other hosts: {outside[:5]}"
        ctx.close()
