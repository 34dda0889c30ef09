"""Dashboard under load: weight change -> new route drawn, N concurrent sessions, first map, server CPU per rerun.

Usage::

    .venv/bin/python -m benchmarks.bench_dashboard [--preset nsr] [--sessions 16] [--browsers 2] [--changes 10]
        [--single 30] [--idle 0] [--fresh-starts 0] [--out benchmarks/results/dashboard.json]

One ``streamlit run dashboard.py`` server (the project's .streamlit/config.toml), then:

* **single**: one headless Chromium session (Debian's, SwiftShader WebGL) moves the W_dist slider
  ``--single`` times (one keyboard step each: every step is a new request); per change, the time
  from the key press to the map frame having drawn the new route (``window.__deckmap.lastDrawn``
  of ``ui/deckmap_frontend``: it is stamped after deck.gl drew the new overlay), the websocket bytes
  received, and the server's CPU seconds per rerun (``/proc/<pid>/stat``).
* **concurrent**: ``--sessions`` sessions at once: ``--browsers`` Chromium pages and the rest light
  clients (``tests/browser_support.LightSession``: Streamlit's websocket protocol, as the browser
  speaks it, no rendering). All open together (first map: page load to the map drawn, or for a
  light client to the map's base layers received), then each makes ``--changes`` weight changes
  with 1-3 s think time. Every session uses its own W_dist values; every response's Objective tile
  is checked against the objective computed here for that value (lost input or cross-talk shows
  as a mismatch or a timeout).
* **idle** (``--idle S``): one Chromium page on the planner, settled, touched by nobody: the
  requestAnimationFrame calls a second of the map frame and of the page over 10 s
  (``tests/browser_support.ACTIVITY_COUNTER_JS``), the component messages, and the CPU of this
  Chromium's processes by type (renderer, GPU, browser; ``/proc/<pid>/stat``) over ``S`` seconds.
  The map draws on change only, so an idle planner should cost next to nothing.
* **library** (``--library``): the re-solve cost alone (build costs + exact solve + voyage) via
  ``ui.runs.execute``, no server.

Prints a summary and writes ``--out`` (JSON with the machine, load average and command).
"""

from __future__ import annotations

import argparse
import asyncio
import datetime as dt
import json
import logging
import os
import random
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from benchmarks._page_load import SHELL_JS, frame_of, fresh_contexts, launch, shell_picture_s, warm_link
from benchmarks._procstats import CpuWindow, _chromium_kind, _descendants, cpu_seconds, machine, pct

ROOT = Path(__file__).resolve().parents[1]

log = logging.getLogger("bench_dashboard")

TARGETS = {"ice_visible_p50_s": 2.0, "ice_visible_p95_s": 3.0, "sessions_ice_visible_p95_s": 8.0,
           "single_p50_ms": 300.0, "concurrent_p95_s": 3.0, "first_map_p95_s": 20.0, "idle_map_raf_per_s": 3.0}
WEIGHT = "W_dist"  # every value gives another objective (the distance term is on every route)


# ----------------------------------------------------------------------------- helpers


def expected_objectives(preset: str, values: list[float]) -> dict[str, str]:
    """The Objective tile (%.2f) of the default request with W_dist = v, for every v (computed here)."""
    from arctic_core import pipeline
    from arctic_core.config import Weights

    out = {}
    for v in values:
        o = pipeline.plan_route(pipeline.RouteRequest(preset=preset, weights=Weights(**{WEIGHT: v})))
        out[f"{v:.2f}"] = f"{o.metrics.objective:.2f}"
    return out


def live_objective(html: str) -> str | None:
    """The Objective tile of the live panel in an ``st.html`` body."""
    import re

    m = re.search(r'data-run="live exact".*?data-metric="Objective"><div[^>]*>[^<]*</div><div[^>]*>([^<]*)<', html)
    return m.group(1) if m else None


# ----------------------------------------------------------------------------- browser sessions
async def idle(page: Any) -> None:
    await page.wait_for_function("() => !document.querySelector(\"[data-testid='stStatusWidget']\")", timeout=120_000)
    await page.wait_for_timeout(800)


class BrowserSession:
    """One Chromium page on the planner; weight changes are W_dist keyboard steps (+0.05 each)."""

    def __init__(self, browser: Any, base: str, preset: str) -> None:
        self.browser, self.base, self.preset = browser, base, preset
        self.frames_in: list[int] = []
        self.value = 1.0

    async def open(self) -> float:
        """Seconds from ``goto`` to the interactive map drawn; ``self.ice_visible_s``: to the first picture painted."""
        t0, t0_epoch = time.perf_counter(), time.time() * 1000.0
        self.page = await self.browser.new_page(viewport={"width": 1440, "height": 1000})
        self.page.on("websocket", lambda ws: ws.on("framereceived", lambda d: self.frames_in.append(len(d))))
        await self.page.goto(f"{self.base}/?preset={self.preset}", timeout=180_000)
        self.frame = await frame_of(self.page)
        first_map = time.perf_counter() - t0
        shell = await self.page.evaluate(SHELL_JS) or {"marks": {}}
        frame_marks = await self.frame.evaluate("() => window.__deckmap.marks")
        shown = [m for m in (shell["marks"].get("painted"), frame_marks.get("previewPainted"),
                             frame_marks.get("firstMap")) if m]
        self.ice_visible_s = (min(shown) - t0_epoch) / 1000.0 if shown else first_map
        await idle(self.page)
        await self.page.locator(".st-key-w-group").get_by_text("Geometry").click()
        await idle(self.page)
        self.slider = self.page.locator(f".st-key-w-{WEIGHT} input[type=range]").first
        await self.slider.focus()
        return first_map

    async def change(self) -> tuple[float, int, float]:
        """One step right: seconds from the key press to the new route drawn, bytes received, seconds to its legs.

        The map frame's ``lastDrawn.revision`` is ``<request hash>:route`` once the new route is
        drawn and ``<request hash>:voyage`` once its legs are (the planner's second fragment run).
        """
        prev = (await self.frame.evaluate("() => window.__deckmap.lastDrawn.revision")).split(":")[0]
        n0 = len(self.frames_in)
        t_press = await self.page.evaluate("Date.now()")
        await self.page.keyboard.press("ArrowRight")
        self.value = round(self.value + 0.05, 2)
        js = "(p) => { const d = window.__deckmap.lastDrawn; return d.revision.split(':')[0] !== p " \
             "&& d.revision.endsWith(':voyage'); }"
        await self.frame.wait_for_function(js, arg=prev, timeout=60_000)
        stamps = [h["t"] for h in await self.frame.evaluate("() => window.__deckmap.history")
                  if h["revision"].split(":")[0] != prev and h["t"] >= t_press]
        route, legs = min(stamps), max(stamps)
        await idle(self.page)
        return (route - t_press) / 1000.0, sum(self.frames_in[n0:]), (legs - t_press) / 1000.0

    async def objective(self) -> str | None:
        html = await self.page.inner_html("[data-testid='stMain']")
        return live_objective(html.replace("&quot;", '"'))

    async def close(self) -> None:
        await self.page.close()


# ----------------------------------------------------------------------------- phases
async def single(base: str, preset: str, n: int, pid: int) -> dict[str, Any]:
    """One browser session, ``n`` weight changes."""
    from playwright.async_api import async_playwright

    async with async_playwright() as pw:
        browser = await launch(pw)
        s = BrowserSession(browser, base, preset)
        first = await s.open()
        await asyncio.sleep(2.0)
        lat, sizes, cpu, legs = [], [], [], []
        with CpuWindow(pid) as window:
            for _ in range(n):
                c0 = cpu_seconds(pid)
                dt_s, b, dt_legs = await s.change()
                cpu.append(cpu_seconds(pid) - c0)
                lat.append(dt_s * 1000)
                legs.append(dt_legs * 1000)
                sizes.append(b)
        obj = await s.objective()
        await s.close()
        await browser.close()
    want = expected_objectives(preset, [round(1.0 + 0.05 * n, 2)])[f"{1.0 + 0.05 * n:.2f}"]
    return {
        "changes": n, "first_map_s": first, "route_drawn_ms": {"p50": pct(lat, 50), "p95": pct(lat, 95),
                                                              "min": min(lat), "max": max(lat), "all": lat},
        "route_and_legs_drawn_ms": {"p50": pct(legs, 50), "p95": pct(legs, 95)},
        "ws_bytes_per_change": {"p50": pct(sizes, 50), "max": max(sizes)},
        "server_cpu_ms_per_change": {"p50": 1000 * pct(cpu, 50), "mean": 1000 * statistics.mean(cpu)},
        "final_objective": obj, "expected_objective": want, "ok": obj == want, "cpu": window.result,
    }


async def idle_page(base: str, preset: str, seconds: float) -> dict[str, Any]:
    """One settled planner page nobody touches: rAF calls a second, component messages, Chromium CPU by process."""
    from playwright.async_api import async_playwright

    from tests.browser_support import ACTIVITY_COUNTER_JS

    async def activity(page: Any, frame: Any) -> dict[str, Any]:
        return {"map_raf": await frame.evaluate("() => window.__rafCalls"),
                "page_raf": await page.evaluate("() => window.__rafCalls"),
                "messages": await page.evaluate("() => ({...window.__componentMessages})"), "t": time.perf_counter()}

    async with async_playwright() as pw:
        browser = await launch(pw)
        page = await browser.new_page(viewport={"width": 1440, "height": 1000})
        await page.add_init_script(ACTIVITY_COUNTER_JS)
        await page.goto(f"{base}/?preset={preset}", timeout=180_000)
        frame = await frame_of(page)
        await frame.wait_for_function("() => window.__deckmap.lastDrawn.revision.endsWith(':voyage')",
                                      timeout=120_000)
        await idle(page)
        await asyncio.sleep(3.0)  # settled
        a0 = await activity(page, frame)
        await asyncio.sleep(10.0)
        a1 = await activity(page, frame)
        dt_s = a1["t"] - a0["t"]
        procs = {pid: k for pid in _descendants(os.getpid()) if (k := _chromium_kind(pid))}
        c0 = {pid: cpu_seconds(pid) for pid in procs}
        t0 = time.perf_counter()
        await asyncio.sleep(seconds)
        wall = time.perf_counter() - t0
        by_kind: dict[str, float] = {}
        for pid, kind in procs.items():
            try:
                by_kind[kind] = by_kind.get(kind, 0.0) + 100 * (cpu_seconds(pid) - c0[pid]) / wall
            except OSError:  # the process ended
                continue
        frames = await frame.evaluate("() => window.__deckmap.frames || null")
        await browser.close()
    return {
        "raf_window_s": dt_s,
        "map_raf_per_s": (a1["map_raf"] - a0["map_raf"]) / dt_s,
        "page_raf_per_s": (a1["page_raf"] - a0["page_raf"]) / dt_s,
        "component_messages": {k: n - a0["messages"].get(k, 0) for k, n in a1["messages"].items()
                               if n - a0["messages"].get(k, 0)},
        "cpu_window_s": wall, "chromium_cpu_pct_of_a_core": by_kind,
        "chromium_cpu_pct_total": sum(by_kind.values()), "deck_frames": frames, "loadavg": list(os.getloadavg()),
    }


class Phases:
    """Start together, open the pages, then all change weights once every session has its first map."""

    def __init__(self, n: int) -> None:
        self.n, self.opened_count = n, 0
        self.start, self.opened = asyncio.Event(), asyncio.Event()

    async def mark_opened(self) -> None:
        self.opened_count += 1
        if self.opened_count >= self.n:
            self.opened.set()
        await self.opened.wait()


async def light_session(base: str, preset: str, idx: int, values: list[float], want: dict[str, str],
                        phases: Phases, think: tuple[float, float], rng: random.Random) -> dict[str, Any]:
    from tests.browser_support import LightSession

    s = LightSession(base, query=f"preset={preset}")
    await phases.start.wait()
    t0 = time.perf_counter()
    shell_s = await asyncio.to_thread(shell_picture_s, base, f"preset={preset}")
    try:
        first = await s.open()
        # connect, then the first run up to the map and its base layers file (what a browser frame would draw)
        done = first.t_base if first.t_base is not None else first.t_route
        first_map = s.connect_s + (done if done is not None else time.perf_counter() - t0)
        await s.change(s.set_choice("button_group", "w.group", "Geometry"))  # the W_dist slider's group
    finally:
        await phases.mark_opened()
    ice_visible = shell_s if shell_s is not None else first_map
    out: dict[str, Any] = {"kind": "light", "session": idx, "first_map_s": first_map, "ice_visible_s": ice_visible,
                           "first_run": {"t_map": first.t_map, "base_bytes": first.base_bytes},
                           "latency_s": [], "done_s": [], "mismatch": [], "timeouts": 0, "reruns": 0}
    for v in values:
        await asyncio.sleep(rng.uniform(*think))
        wid = s.set_slider(f"w.{WEIGHT}", v)
        t = time.perf_counter()
        try:
            r = await s.change(wid, timeout_s=60.0)
        except TimeoutError:
            out["timeouts"] += 1
            continue
        got = live_objective(" ".join(el.html.body for el in s.elements.values() if el.WhichOneof("type") == "html"))
        out["latency_s"].append(r.t_route if r.t_route is not None else time.perf_counter() - t)
        out.setdefault("legs_s", []).append(r.t_map)
        out.setdefault("timeline", []).append([round(t - t0, 2), round(out["latency_s"][-1], 3)])
        out["done_s"].append(r.t_done)
        if got != want[f"{v:.2f}"] or r.base_bytes:
            out["mismatch"].append({"value": v, "got": got, "want": want[f"{v:.2f}"], "base_bytes": r.base_bytes})
    out["reruns"] = s.runs
    await s.close()
    return out


async def browser_session(browser: Any, base: str, preset: str, idx: int, n: int, want: dict[str, str],
                          phases: Phases, think: tuple[float, float], rng: random.Random) -> dict[str, Any]:
    s = BrowserSession(browser, base, preset)
    await phases.start.wait()
    try:
        first = await s.open()
    finally:
        await phases.mark_opened()
    out: dict[str, Any] = {"kind": "browser", "session": idx, "first_map_s": first,
                           "ice_visible_s": s.ice_visible_s, "latency_s": [],
                           "mismatch": [], "timeouts": 0}
    for _ in range(n):
        await asyncio.sleep(rng.uniform(*think))
        try:
            dt_s, _, _ = await s.change()
        except Exception:
            out["timeouts"] += 1
            continue
        out["latency_s"].append(dt_s)
    got, exp = await s.objective(), want.get(f"{s.value:.2f}")
    if got != exp:
        out["mismatch"].append({"value": s.value, "got": got, "want": exp})
    await s.close()
    return out


async def concurrent(base: str, preset: str, sessions: int, browsers: int, changes: int, pid: int,
                     think: tuple[float, float]) -> dict[str, Any]:
    """``sessions`` sessions at once (``browsers`` of them Chromium pages)."""
    from playwright.async_api import async_playwright

    n_light = sessions - browsers
    values = {i: [round(2.0 + 0.05 * (i * changes + k + 1), 2) for k in range(changes)] for i in range(n_light)}
    b_values = [round(1.0 + 0.05 * (k + 1), 2) for k in range(changes)]
    t = time.perf_counter()
    want = expected_objectives(preset, sorted({v for vs in values.values() for v in vs} | set(b_values)))
    log.info("expected objectives of %d values in %.0f s", len(want), time.perf_counter() - t)
    rng = random.Random(7)
    phases = Phases(sessions)
    async with async_playwright() as pw:
        browser = await launch(pw) if browsers else None
        tasks = [asyncio.create_task(light_session(base, preset, i, values[i], want, phases, think,
                                                   random.Random(rng.random()))) for i in range(n_light)]
        tasks += [asyncio.create_task(browser_session(browser, base, preset, n_light + j, changes, want, phases,
                                                      think, random.Random(rng.random()))) for j in range(browsers)]
        with CpuWindow(pid) as opening:
            phases.start.set()
            await phases.opened.wait()
        with CpuWindow(pid) as window:
            results = await asyncio.gather(*tasks, return_exceptions=True)
        cpu, wall = window.result["server_cpu_s"], window.result["wall_s"]
        if browser is not None:
            await browser.close()
    ok = [r for r in results if isinstance(r, dict)]
    errors = [repr(r) for r in results if not isinstance(r, dict)]
    lat = [x for r in ok for x in r["latency_s"]]
    legs = [x for r in ok for x in r.get("legs_s", []) if x is not None]
    first = [r["first_map_s"] for r in ok]
    vis = [r["ice_visible_s"] for r in ok]
    n_changes = len(lat)
    by_kind = {k: [x for r in ok if r["kind"] == k for x in r["latency_s"]] for k in ("light", "browser")}
    return {
        "sessions": sessions, "browsers": browsers, "light_clients": n_light, "changes_per_session": changes,
        "think_s": list(think), "wall_s": wall,
        "weight_change_s": {"p50": pct(lat, 50), "p95": pct(lat, 95), "max": max(lat) if lat else None,
                            "n": len(lat)},
        "weight_change_with_legs_s_light": {"p50": pct(legs, 50), "p95": pct(legs, 95)},
        "weight_change_s_by_kind": {k: {"p50": pct(v, 50), "p95": pct(v, 95), "n": len(v)} for k, v in by_kind.items()},
        "first_map_s": {"p50": pct(first, 50), "p95": pct(first, 95), "max": max(first) if first else None},
        "ice_visible_s": {"p50": pct(vis, 50), "p95": pct(vis, 95), "max": max(vis) if vis else None},
        "ice_visible_s_by_kind": {k: pct([r["ice_visible_s"] for r in ok if r["kind"] == k], 95)
                                  for k in ("light", "browser")},
        "first_map_s_by_kind": {k: pct([r["first_map_s"] for r in ok if r["kind"] == k], 95)
                                for k in ("light", "browser")},
        "lost_or_crossed": sum(len(r["mismatch"]) for r in ok), "timeouts": sum(r["timeouts"] for r in ok),
        "mismatches": [m for r in ok for m in r["mismatch"]][:10],
        "session_errors": errors,
        "cpu_opening": opening.result, "cpu_changes": window.result, "server_cpu_s": cpu,
        "weight_changes": n_changes,
        # every weight change is two fragment runs: the route, then its voyage
        "server_cpu_ms_per_weight_change": 1000 * cpu / max(n_changes, 1),
        "server_cpu_ms_per_rerun": 1000 * cpu / max(2 * n_changes, 1),
        "server_cpu_utilisation": cpu / wall,
    }


def library_resolve(preset: str, n: int = 10) -> dict[str, float]:
    """Median / max ms of a weight change on a warm cache (build costs + exact solve + voyage), no server."""
    from arctic_core import pipeline
    from arctic_core.config import Weights
    from ui import runs

    base = pipeline.RouteRequest(preset=preset, res=5)
    runs.execute(base, "exact", 60.0, run_id=0, color=(0, 0, 0))
    times = []
    for i in range(n):
        req = pipeline.RouteRequest(preset=preset, res=5, weights=Weights(W_dist=1.0 + 0.1 * (i + 1)))
        t = time.perf_counter()
        runs.execute(req, "exact", 60.0, run_id=i + 1, color=(0, 0, 0))
        times.append(time.perf_counter() - t)
    return {"preset": preset, "median_ms": 1000 * statistics.median(times), "max_ms": 1000 * max(times)}


def time_to_first_map(runs: int, preset: str) -> list[dict[str, float]]:
    """Per run: seconds from spawning a fresh server to health, page shell and ice map drawn."""
    from playwright.sync_api import sync_playwright

    from tests.browser_support import launch_chromium, running_app, wait_healthy, wait_map_drawn

    out = []
    with sync_playwright() as p:
        browser = launch_chromium(p)
        for _ in range(runs):
            page = browser.new_page(viewport={"width": 1440, "height": 900})
            with running_app() as (base, proc, t0):
                t_health = wait_healthy(base, proc)
                page.goto(f"{base}/?preset={preset}")
                page.get_by_text("Corridor (AOI)").wait_for(timeout=60_000)
                t_shell = time.perf_counter()
                t_map = wait_map_drawn(page, timeout_s=180)
            page.close()
            out.append({"health_s": t_health - t0, "shell_s": t_shell - t0, "map_s": t_map - t0})
        browser.close()
    return out


# ----------------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    """Run the benchmarks, print a summary, write the JSON."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--preset", default="nsr", help="corridor of every session (default: the paper's nsr)")
    ap.add_argument("--sessions", type=int, default=16, help="concurrent sessions (0: skip)")
    ap.add_argument("--browsers", type=int, default=2, help="of which Chromium pages (the rest light clients)")
    ap.add_argument("--changes", type=int, default=10, help="weight changes per concurrent session")
    ap.add_argument("--think", type=float, nargs=2, default=(1.0, 3.0), metavar=("MIN", "MAX"),
                    help="seconds between a session's changes (uniform)")
    ap.add_argument("--single", type=int, default=30, help="weight changes of the single browser session (0: skip)")
    ap.add_argument("--idle", type=float, default=0.0, metavar="S",
                    help="seconds of Chromium CPU on an idle planner page (0: skip; rAF rate over 10 s first)")
    ap.add_argument("--library", action="store_true", help="also time the re-solve alone (no server)")
    ap.add_argument("--contexts", type=int, default=0,
                    help="fresh browser contexts, one after the other, timing page load -> ice visible (0: skip)")
    ap.add_argument("--query", default="", help="more URL parameters for --contexts, e.g. 'sea=depth,currents'")
    ap.add_argument("--fresh-starts", type=int, default=0, help="fresh servers for time-to-first-map (0: skip)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "dashboard.json"))
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    from tests.browser_support import CHROMIUM, running_app, wait_healthy

    if not CHROMIUM.exists():
        log.error("no %s: install Debian's chromium (apt-get install chromium)", CHROMIUM)
        return 2
    result: dict[str, Any] = {
        "meta": {"date_utc": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"), "machine_before": machine(),
                 "command": " ".join([".venv/bin/python -m benchmarks.bench_dashboard", *(argv or sys.argv[1:])]),
                 "preset": args.preset, "targets": TARGETS},
    }
    log_path = Path(tempfile.gettempdir()) / "bench_dashboard_server.log"
    result["meta"]["server_log"] = str(log_path)
    with running_app(log_path=log_path) as (base, proc, _):
        wait_healthy(base, proc, timeout_s=180)
        time.sleep(15)  # the solver kernel loads in the background 10 s after start
        asyncio.run(warm_link(base, args.preset))  # a warm server: the link has been opened once
        if args.contexts:
            log.info("%d fresh browser contexts: page load -> ice map visible", args.contexts)
            result["contexts"] = asyncio.run(fresh_contexts(base, args.preset, args.contexts, args.query))
            r = result["contexts"]["seconds_from_goto"]  # "visible" needs blue ice cells: none on the wave layer
            none = {"p50": float("nan"), "p95": float("nan")}
            log.info("  ice visible p50 %.2f s, p95 %.2f s; interactive map p50 %.2f s; outside requests: %d",
                     r.get("visible", none)["p50"], r.get("visible", none)["p95"], r["firstMap"]["p50"],
                     len(result["contexts"]["outside_requests"]))
        if args.single:
            log.info("single browser session, %d weight changes", args.single)
            result["single"] = asyncio.run(single(base, args.preset, args.single, proc.pid))
            r = result["single"]
            log.info("  route drawn p50 %.0f ms, p95 %.0f ms (with legs p50 %.0f ms); %s B/change; server CPU "
                     "%.0f ms/change; machine %.0f %% busy", r["route_drawn_ms"]["p50"], r["route_drawn_ms"]["p95"],
                     r["route_and_legs_drawn_ms"]["p50"], r["ws_bytes_per_change"]["p50"],
                     r["server_cpu_ms_per_change"]["p50"], 100 * r["cpu"]["machine_busy_frac"])
        if args.idle:
            log.info("idle planner page, %.0f s", args.idle)
            result["idle"] = asyncio.run(idle_page(base, args.preset, args.idle))
            r = result["idle"]
            log.info("  map frame %.1f rAF/s, page %.1f rAF/s, messages %s; Chromium CPU %.1f %% of a core %s",
                     r["map_raf_per_s"], r["page_raf_per_s"], r["component_messages"] or "none",
                     r["chromium_cpu_pct_total"], {k: round(v, 2) for k, v in r["chromium_cpu_pct_of_a_core"].items()})
        if args.sessions:
            log.info("%d concurrent sessions (%d browsers), %d changes each", args.sessions, args.browsers,
                     args.changes)
            result["concurrent"] = asyncio.run(concurrent(base, args.preset, args.sessions, args.browsers,
                                                          args.changes, proc.pid, tuple(args.think)))
            r = result["concurrent"]
            log.info("  ice visible p50 %.2f s, p95 %.2f s (light clients: the page, and the picture's file "
                     "when not in it; browsers: painted)",
                     r["ice_visible_s"]["p50"], r["ice_visible_s"]["p95"])
            log.info("  weight change p50 %.2f s, p95 %.2f s; interactive map p95 %.1f s; lost/crossed %d, "
                     "timeouts %d; server CPU %.0f ms per weight change (%.0f %% of one core; machine %.0f %% busy)",
                     r["weight_change_s"]["p50"], r["weight_change_s"]["p95"], r["first_map_s"]["p95"],
                     r["lost_or_crossed"], r["timeouts"], r["server_cpu_ms_per_weight_change"],
                     100 * r["server_cpu_utilisation"], 100 * r["cpu_changes"]["machine_busy_frac"])
    if args.library:
        result["library"] = [library_resolve(p) for p in ("small", args.preset)]
    if args.fresh_starts:
        result["fresh_start"] = time_to_first_map(args.fresh_starts, args.preset)
    result["meta"]["machine_after"] = machine()
    met = {}
    if "contexts" in result:
        vis = result["contexts"]["seconds_from_goto"].get("visible", {"p50": None, "p95": None})
        met["ice_visible_p50_s"] = (vis["p50"] or 1e9) <= TARGETS["ice_visible_p50_s"]
        met["ice_visible_p95_s"] = (vis["p95"] or 1e9) <= TARGETS["ice_visible_p95_s"]
        met["no_outside_requests"] = not result["contexts"]["outside_requests"]
    if "single" in result:
        met["single_p50_ms"] = result["single"]["route_drawn_ms"]["p50"] <= TARGETS["single_p50_ms"]
    if "idle" in result:
        met["idle_map_raf_per_s"] = result["idle"]["map_raf_per_s"] <= TARGETS["idle_map_raf_per_s"]
    if "concurrent" in result:
        c = result["concurrent"]
        met["concurrent_p95_s"] = (c["weight_change_s"]["p95"] or 1e9) <= TARGETS["concurrent_p95_s"]
        met["first_map_p95_s"] = (c["first_map_s"]["p95"] or 1e9) <= TARGETS["first_map_p95_s"]
        met["sessions_ice_visible_p95_s"] = (c["ice_visible_s"]["p95"] or 1e9) <= TARGETS["sessions_ice_visible_p95_s"]
        met["no_lost_input_no_crosstalk"] = c["lost_or_crossed"] == 0 and c["timeouts"] == 0 and not c["session_errors"]
    result["targets_met"] = met
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=1, default=str) + "\n")
    log.info("targets met: %s; wrote %s", met, args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
