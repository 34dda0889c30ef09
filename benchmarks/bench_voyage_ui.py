"""The planner's voyage in a real browser: time-slider step -> ship marker moved, waypoint edit -> re-scored figures.

Usage::

    .venv/bin/python -m benchmarks.bench_voyage_ui [--preset nsr] [--steps 12] [--edits 6]
        [--out benchmarks/results/voyage_ui.json]

One ``streamlit run dashboard.py`` server and one headless Chromium page (Debian's, SwiftShader WebGL) on the planner:

* **slider**: ``--steps`` presses of the right arrow on the voyage's time slider (an hour each); per step, the
  time from the key press to the map frame having placed the ship at the new time (``window.__deckmap.
  shipPlaced.t`` of ``ui/deckmap_frontend``: stamped when the marker is moved), and whether the step entered
  another ice day (then also the time until the frame drew that day's ice: ``lastDrawn.base``). The last
  steps jump to the arrival (``End``), which crosses days.
* **edit**: ``--edits`` edits of an interior waypoint's latitude (alternately +0.05° and +0.02°, about 3 and
  1 nm) in the waypoint table; per edit, the time from Enter to the re-scored figures showing the new distance
  (``.arctic-rescore``). Waypoints whose move the scorer refuses (a leg through a strait crossing land) are
  skipped and reported with their time to the refusal.

Times are the browser's own clock (``Date.now()`` in the page and in the map frame). Prints a summary and writes
``--out`` (JSON with the machine, load average and command).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
from pathlib import Path
from typing import Any

from benchmarks._procstats import machine, pct

CLOCK = ".st-key-voyage-clock input[type=range]"
EDITOR = "[class*='st-key-voyage-wp_editor'] [data-testid='stDataFrame']"
ROW_PX = 35


def _summary(xs: list[float]) -> dict[str, Any]:
    return {"n": len(xs), "p50_ms": pct(xs, 50), "p95_ms": pct(xs, 95), "min_ms": min(xs) if xs else None,
            "max_ms": max(xs) if xs else None, "mean_ms": statistics.fmean(xs) if xs else None}


def _slider(page: Any, frame: Any, steps: int) -> list[dict[str, Any]]:
    out = []
    keys = ["ArrowRight"] * max(steps - 1, 0) + ["End"]
    for key in keys:
        before = frame.evaluate("() => [window.__deckmap.shipKey, window.__deckmap.baseKey]")
        page.locator(CLOCK).first.focus()
        t0 = page.evaluate("() => Date.now()")
        page.keyboard.press(key)
        moved = frame.wait_for_function(
            "(k) => { const s = window.__deckmap; return s.shipPlaced && s.shipPlaced.key !== k && s.shipKey !== k "
            "&& s.shipPlaced.t; }", arg=before[0], timeout=120_000).json_value()
        row = {"key": key, "moved_ms": moved - t0, "new_day": False}
        base_now = frame.evaluate("() => window.__deckmap.latest.base_key")
        if base_now != before[1]:
            drawn = frame.wait_for_function(
                "(b) => { const d = window.__deckmap.lastDrawn; return d && d.base === b && d.t; }", arg=base_now,
                timeout=120_000).json_value()
            row.update(new_day=True, day_drawn_ms=drawn - t0)
        out.append(row)
        page.wait_for_timeout(300)
    return out


def _edit_once(page: Any, x: float, y: float, delta: float, base_lat: float | None) -> tuple[float, float, str]:
    """Edit the latitude cell at (x, y) to its first value + ``delta``: (ms to the figures or the refusal shown,
    the first value, "scored" | the refusal)."""
    page.mouse.dblclick(x, y)
    cell = page.locator("textarea.gdg-input").first
    cell.wait_for(timeout=30_000)
    if base_lat is None:
        from arctic_core import geo

        text = cell.input_value()
        base_lat = geo.parse_latlng(f"{text}, 0E" if text[-1] in "NS" else f"{text}, 0", "WP")[0]
    cell.fill(f"{base_lat + delta:.4f}")
    prev = page.evaluate("() => { const r = document.querySelector(\".arctic-rescore tr[data-figure='nm']\"); "
                         "return r ? r.dataset.edited : null; }")
    n_err = page.locator("[data-testid='stAlertContentError']").count()
    t0 = page.evaluate("() => Date.now()")
    page.keyboard.press("Enter")
    shown = page.wait_for_function(
        "([p, n]) => { const r = document.querySelector(\".arctic-rescore tr[data-figure='nm']\"); "
        "if (r && r.dataset.edited !== p) return [Date.now(), 'scored']; "
        "const e = document.querySelectorAll(\"[data-testid='stAlertContentError']\"); "
        "return e.length > n ? [Date.now(), e[e.length - 1].innerText] : null; }", arg=[prev, n_err],
        timeout=120_000).json_value()
    page.wait_for_timeout(500)
    return shown[0] - t0, base_lat, shown[1]


def _edits(page: Any, n: int) -> tuple[list[float], list[dict[str, Any]]]:
    """``n`` re-scored edits of the first interior waypoint that can move (+0.05° latitude, then +0.02°, ...):
    their times, and the waypoints refused on the way (a leg through a strait may cross land when moved)."""
    editor = page.locator(EDITOR).first
    editor.scroll_into_view_if_needed()
    box = editor.bounding_box()
    rows = (box["height"] - ROW_PX) // ROW_PX
    refused: list[dict[str, Any]] = []
    out: list[float] = []
    for row in range(1, int(rows) - 1):
        x, y = box["x"] + 100, box["y"] + ROW_PX + row * ROW_PX + ROW_PX / 2
        ms, base_lat, what = _edit_once(page, x, y, 0.05, None)
        if what != "scored":
            refused.append({"wp": row + 1, "ms": ms, "reason": what[:200]})
            page.get_by_role("button", name="Undo edits").click()  # a fresh table for the next waypoint
            page.wait_for_function("() => !document.querySelector(\"[data-testid='stAlertContentError']\")",
                                   timeout=120_000)
            page.wait_for_timeout(800)
            continue
        out.append(ms)
        for i in range(1, n):
            ms, _, what = _edit_once(page, x, y, 0.02 if i % 2 else 0.05, base_lat)
            if what == "scored":
                out.append(ms)
            else:
                refused.append({"wp": row + 1, "ms": ms, "reason": what[:200]})
        break
    return out, refused


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--preset", default="nsr")
    ap.add_argument("--steps", type=int, default=12)
    ap.add_argument("--edits", type=int, default=6)
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results/voyage_ui.json"))
    args = ap.parse_args(argv)
    from playwright.sync_api import sync_playwright

    from tests.browser_support import launch_chromium, map_frame, running_app, wait_healthy, wait_idle

    load_before = machine()["loadavg_1_5_15"]
    log = Path(tempfile.mkdtemp(prefix="bench-voyage-")) / "streamlit.log"
    with running_app(log_path=log) as (base, proc, _), sync_playwright() as p:
        wait_healthy(base, proc)
        browser = launch_chromium(p)
        page = browser.new_page(viewport={"width": 1440, "height": 1100})
        page.goto(f"{base}/?preset={args.preset}&view=flat")
        frame = map_frame(page, timeout_s=180)
        frame.wait_for_function("() => window.__deckmap.marks.firstMap", timeout=180_000)
        wait_idle(page)
        steps = _slider(page, frame, args.steps)
        edits, refused = _edits(page, args.edits)
        errors = frame.evaluate("() => window.__deckmap.errors")
        browser.close()
    same_day = [s["moved_ms"] for s in steps if not s["new_day"]]
    result = {
        "command": " ".join([Path(sys.executable).name, "-m", "benchmarks.bench_voyage_ui", *(argv or sys.argv[1:])]),
        "machine": machine(), "loadavg_before": load_before, "preset": args.preset,
        "slider_step_to_marker_moved": _summary([s["moved_ms"] for s in steps]),
        "slider_step_same_day": _summary(same_day),
        "slider_steps": steps, "edit_to_rescored_shown": _summary(edits), "edits_ms": edits, "edits_refused": refused,
        "map_errors": errors,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1))
    print(json.dumps({k: v for k, v in result.items() if k not in ("slider_steps", "edits_ms")}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
