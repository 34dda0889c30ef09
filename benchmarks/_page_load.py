"""The dashboard benchmark's page-load phase (split out of bench_dashboard.py): fresh browser contexts timed from
``page.goto`` to the ice visible, the page shell's picture (``ui/shell.py``) as a browser gets it, the map frame's
marks, and opening a link once so the server knows its picture."""

from __future__ import annotations

import asyncio
import base64
import logging
import time
from typing import Any

from benchmarks._procstats import pct

log = logging.getLogger("bench_dashboard")


async def launch(pw: Any) -> Any:
    from tests.browser_support import CHROMIUM, CHROMIUM_ARGS

    return await pw.chromium.launch(executable_path=str(CHROMIUM), args=list(CHROMIUM_ARGS), headless=True)


#: The page shell's picture (``ui/shell.py``): its marks (epoch ms) and its canvas as a PNG data URL.
SHELL_JS = "() => { const s = window.__arcticShell; if (!s) return null; return {marks: s.marks, state: s.state, " \
           "png: s.marks.painted && s.canvas ? s.canvas.toDataURL('image/png') : ''}; }"

#: The first picture's canvas as a PNG data URL ("" when the frame drew none).
PREVIEW_PNG_JS = "() => { const c = document.getElementById('preview'); " \
                 "return c && window.__deckmap.marks.preview ? c.toDataURL('image/png') : ''; }"


async def frame_of(page: Any, timeout_s: float = 120.0, want: str = "lastDrawn") -> Any:
    deadline = time.perf_counter() + timeout_s
    while time.perf_counter() < deadline:
        for f in page.frames:
            if "/component/ui.deckmap.deckmap/" in f.url:
                try:
                    if await f.evaluate(f"() => !!(window.__deckmap && window.__deckmap.{want})"):
                        return f
                except Exception:  # the frame is still loading
                    pass
        await asyncio.sleep(0.1)
    msg = "the map frame did not draw"
    raise TimeoutError(msg)


def shell_picture_s(base: str, query: str) -> float | None:
    """What a browser needs before it paints the shell's picture (``ui/shell.py``): the page, and the picture's file
    when the page does not carry it; seconds to both, or None when the page has no picture for this link."""
    import urllib.request

    from ui import shell

    t = time.perf_counter()
    with urllib.request.urlopen(f"{base}/?{query}", timeout=120) as r:
        cfg = shell.config_in(r.read().decode("utf-8", "replace"))
    if cfg is None:
        return None
    if not cfg.get("data"):
        with urllib.request.urlopen(f"{base}/{cfg['preview']}", timeout=120) as r:
            r.read()
    return time.perf_counter() - t


async def warm_link(base: str, preset: str) -> None:
    """One session opens the planner's link, as a first visitor would (the shell then knows its picture)."""
    from tests.browser_support import LightSession

    s = LightSession(base, query=f"preset={preset}")
    await s.open()
    await s.close()


async def fresh_contexts(base: str, preset: str, n: int, query: str = "") -> dict[str, Any]:
    """``n`` fresh browser contexts (empty cache) open the planner one after the other on a warm server.

    Per context, seconds from ``page.goto`` to the map frame's steps (``window.__deckmap.marks`` of
    ``ui/deckmap_frontend``): the frame created, its script running, the first render message, the
    first picture of the ice drawn and painted (``previewPainted``: a task queued from the next
    animation frame, i.e. after the browser painted it), deck.js parsed, the base layers arrived and
    converted, and the interactive map drawn (``firstMap``). ``visible`` is the first of
    ``previewPainted`` and ``firstMap`` whose picture shows ice (``tests/browser_support.ice_pixel_fraction``
    >= 3 % of the preview canvas read back, or of a screenshot of the frame once the map has drawn).
    Screenshots are not used for timing: in a software-rendered browser one takes seconds while the
    frame's main thread parses deck.js.
    Also the bytes and URLs of every request the page made (all must go to the app's own server).
    ``query`` is more of the page's URL parameters (``sea=depth,currents&layer=waves``: the map's sea layers).
    """
    from playwright.async_api import async_playwright

    from tests.browser_support import ice_pixel_fraction

    rows: list[dict[str, Any]] = []
    outside: list[str] = []
    async with async_playwright() as pw:
        browser = await launch(pw)
        for _ in range(n):
            ctx = await browser.new_context(viewport={"width": 1440, "height": 900})
            page = await ctx.new_page()
            sizes: dict[str, int] = {}

            async def sized(resp: Any, sizes: dict[str, int] = sizes) -> None:
                try:
                    sizes[resp.url] = len(await resp.body())
                except Exception:  # redirects and aborted requests have no body
                    sizes[resp.url] = 0

            page.on("request", lambda r: outside.append(r.url) if not r.url.startswith(base) else None)
            page.on("response", lambda r: asyncio.ensure_future(sized(r)))
            t0 = time.time() * 1000.0
            await page.goto(f"{base}/?preset={preset}" + (f"&{query}" if query else ""), timeout=180_000)
            frame = await frame_of(page, want="marks.firstMap")
            marks = await frame.evaluate("() => window.__deckmap.marks")
            shell = await page.evaluate(SHELL_JS) or {"marks": {}, "png": ""}
            shell_ice = ice_pixel_fraction(base64.b64decode(shell["png"].split(",", 1)[1])) if shell["png"] else 0.0
            marks.update({f"shell_{k}": v for k, v in shell["marks"].items()})
            # what the first picture showed (its canvas, read back) and what the settled map shows (a screenshot)
            shown = await frame.evaluate(PREVIEW_PNG_JS)
            preview_ice = ice_pixel_fraction(base64.b64decode(shown.split(",", 1)[1])) if shown else 0.0
            png = await page.locator("iframe[title='ui.deckmap.deckmap']").first.screenshot(timeout=60_000)
            map_ice = ice_pixel_fraction(png)
            row = {k: (v - t0) / 1000.0 for k, v in marks.items()}
            painted = [row[k] for k, ice in (("shell_painted", shell_ice), ("previewPainted", preview_ice),
                                             ("firstMap", map_ice)) if k in row and ice >= 0.03]
            row["visible"] = min(painted) if painted else None
            row["preview_ice_fraction"], row["map_ice_fraction"] = round(preview_ice, 3), round(map_ice, 3)
            row["shell_ice_fraction"] = round(shell_ice, 3)
            row["bytes"] = sum(sizes.values())
            row["largest"] = sorted(((v, u.rsplit("/", 1)[-1]) for u, v in sizes.items()), reverse=True)[:3]
            rows.append(row)
            log.info("  context: %s", {k: (round(v, 2) if isinstance(v, float) else v) for k, v in row.items()})
            await ctx.close()
        await browser.close()
    keys = sorted({k for r in rows for k, v in r.items() if isinstance(v, float)})
    summary = {k: {"p50": pct([r[k] for r in rows if isinstance(r.get(k), float)], 50),
                   "p95": pct([r[k] for r in rows if isinstance(r.get(k), float)], 95)} for k in keys}
    return {"contexts": n, "seconds_from_goto": summary, "rows": rows, "outside_requests": outside}
