"""Dashboard speed: time from `streamlit run app.py` to a drawn ice map in headless Chromium, and slider re-solves.

Usage::

    .venv/bin/python -m benchmarks.bench_dashboard [--runs 3] [--presets small,nsr] [--no-browser]

Time to first map: a fresh ``streamlit run app.py`` process per run (the browser is
already open, as a planner's would be); the clock starts at the spawn and stops when
the deck canvas shows ice hexagons (pixel check on screenshots). Slider re-solve: what
moving a weight slider costs on a warm dashboard — ``pipeline.build_problem`` (cached
grid/features, new costs) + the exact solve + the certified reference, via
``ui.runs.execute``, median over weight changes. Prints tables; needs /usr/bin/chromium
for the browser part.
"""

from __future__ import annotations

import argparse
import logging
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

log = logging.getLogger("bench_dashboard")


def time_to_first_map(runs: int) -> list[dict[str, float]]:
    """Per run: seconds from spawn to health, to page shell, to ice map drawn."""
    from playwright.sync_api import sync_playwright

    from tests.browser_support import CHROMIUM, launch_chromium, running_app, wait_healthy, wait_map_drawn

    if not CHROMIUM.exists():
        log.error("no %s: install Debian's chromium (apt-get install chromium)", CHROMIUM)
        return []
    out = []
    with sync_playwright() as p:
        browser = launch_chromium(p)
        for _ in range(runs):
            page = browser.new_page(viewport={"width": 1440, "height": 900})
            with running_app() as (base, proc, t0):
                t_health = wait_healthy(base, proc)
                page.goto(base)
                page.get_by_text("Corridor (AOI)").wait_for(timeout=60_000)
                t_shell = time.perf_counter()
                t_map = wait_map_drawn(page, timeout_s=120)
            page.close()
            out.append({"health_s": t_health - t0, "shell_s": t_shell - t0, "map_s": t_map - t0})
        browser.close()
    return out


def slider_resolve(preset: str, n: int = 10) -> dict[str, float]:
    """Median / max ms of a weight change on a warm cache (build costs + exact solve + reference)."""
    from arctic_core import pipeline
    from arctic_core.config import Weights
    from ui import runs

    base = pipeline.RouteRequest(preset=preset, res=5)
    t = time.perf_counter()
    runs.execute(base, "exact", 60.0, run_id=0, color=(0, 0, 0))  # warms grid + features (cold build)
    cold = time.perf_counter() - t
    times, build = [], []
    for i in range(n):
        req = pipeline.RouteRequest(preset=preset, res=5, weights=Weights(W_thick=1.0 + 0.37 * (i + 1)))
        t = time.perf_counter()
        pipeline.build_problem(req)
        build.append(time.perf_counter() - t)
        t = time.perf_counter()
        runs.execute(req, "exact", 60.0, run_id=i + 1, color=(0, 0, 0))
        times.append(time.perf_counter() - t)
    G = pipeline.sea_graph(pipeline.load_aoi(preset, None, None), 5)
    return {
        "cells": G.n_nodes,
        "cold_s": cold,
        "build_ms": 1000 * statistics.median(build),
        "median_ms": 1000 * statistics.median(times),
        "max_ms": 1000 * max(times),
    }


def main(argv: list[str] | None = None) -> int:
    """Run the benchmarks and print the tables."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=3, help="fresh server starts for time-to-first-map")
    ap.add_argument("--presets", default="small,medium,large,nsr", help="presets for the slider re-solve")
    ap.add_argument("--no-browser", action="store_true", help="skip the time-to-first-map part")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    lines = [
        "| preset | cells | cold build+solve s | costs rebuild ms (median) | re-solve ms (median) | max ms |",
        "|---|---|---|---|---|---|",
    ]
    for preset in [p for p in args.presets.split(",") if p]:
        r = slider_resolve(preset)
        lines.append(
            f"| {preset} | {r['cells']:,} | {r['cold_s']:.2f} | {r['build_ms']:.0f} | "
            f"{r['median_ms']:.0f} | {r['max_ms']:.0f} |"
        )
    sys.stdout.write("Slider re-solve at res 5 (exact solver, warm grid/features)\n" + "\n".join(lines) + "\n\n")
    if not args.no_browser:
        rows = time_to_first_map(args.runs)
        if rows:
            out = ["| run | health s | page shell s | ice map drawn s |", "|---|---|---|---|"]
            out += [
                f"| {i + 1} | {r['health_s']:.2f} | {r['shell_s']:.2f} | {r['map_s']:.2f} |" for i, r in enumerate(rows)
            ]
            med = statistics.median(r["map_s"] for r in rows)
            out.append(f"| median | | | **{med:.2f}** |")
            sys.stdout.write(
                "Time to first ice map from `streamlit run app.py` (headless Chromium, SwiftShader)\n"
                + "\n".join(out)
                + "\n"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
