"""Speed and memory of the core pipeline, stage by stage (not a test: prints a table).

    .venv/bin/python benchmarks/bench_core.py                 # nsr corridor at res 5 and 7
    .venv/bin/python benchmarks/bench_core.py --res 5 --repeat 15

Every stage runs from the previous stage's cached result, the way the dashboard and
CLI reuse them: sea cells come from the shipped asset or the on-disk cache (first run at
a new resolution computes them once, shown as "sea cells (first)"), the graph is built
from those cells, features are mapped from the embedded scenario, then costs and the
exact solve (at res 5 both search paths: SciPy's Dijkstra, which a fresh CLI process
uses, and the compiled numba kernel, which large problems and the dashboard use). Peak
MiB is the process's resident set size, sampled every 2 ms while the stage runs.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import threading
import time
from collections.abc import Callable
from typing import Any


class PeakRSS:
    """Samples the resident set size of this process while a block runs."""

    def __init__(self) -> None:
        self.peak = 0
        self._stop = threading.Event()
        self._page = os.sysconf("SC_PAGE_SIZE")

    def _rss(self) -> int:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[1]) * self._page

    def _run(self) -> None:
        while not self._stop.is_set():
            self.peak = max(self.peak, self._rss())
            time.sleep(0.002)

    def __enter__(self) -> PeakRSS:
        self.peak = self._rss()
        self._t = threading.Thread(target=self._run, daemon=True)
        self._t.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._t.join()
        self.peak = max(self.peak, self._rss())


def timed(fn: Callable[[], Any], repeat: int) -> tuple[Any, float, float]:
    """(last result, median seconds, peak MiB) of ``repeat`` runs."""
    times, peak, out = [], 0, None
    for _ in range(repeat):
        with PeakRSS() as rss:
            t0 = time.perf_counter()
            out = fn()
            times.append(time.perf_counter() - t0)
        peak = max(peak, rss.peak)
    return out, statistics.median(times), peak / 2**20


def run(res: int, repeat: int, preset: str) -> list[tuple[str, int, int, float, float, int]]:
    """Benchmark rows for one resolution."""
    from arctic_core import pipeline
    from arctic_core.data import features
    from arctic_core.grid import cells as grid
    from arctic_core.grid import graph
    from arctic_core.routing import assemble
    from arctic_core.routing.costs import derive_thresholds
    from arctic_core.solvers.exact import solve_exact

    big = res >= 7
    rep = 1 if big else repeat
    aoi = pipeline.load_aoi(preset, None, None)
    rows = []
    cells, t, mib = timed(lambda: grid.sea_cells(aoi, res), 1)
    rows.append(("sea cells (first)", len(cells), 0, t, mib, 1))
    cells, t, mib = timed(lambda: grid.sea_cells(aoi, res), rep)
    rows.append(("sea cells (cached)", len(cells), 0, t, mib, rep))
    G, t, mib = timed(lambda: graph.build_graph(cells), rep)
    rows.append(("graph (arcs+turns)", G.n_nodes, len(G.arc_u), t, mib, rep))
    if len(cells) >= pipeline.GRAPH_CACHE_MIN_CELLS:  # what a later process pays: arcs from the disk cache

        def from_disk() -> Any:
            pipeline.sea_graph.cache_clear()
            return pipeline.sea_graph(aoi, res)

        from_disk()  # writes the cache on the first run
        G, t, mib = timed(from_disk, rep)
        rows.append(("graph (arcs from disk cache)", G.n_nodes, len(G.arc_u), t, mib, rep))
    ice = pipeline.ice_data(None, None, None, pipeline.aoi_bbox(aoi))
    F, t, mib = timed(lambda: features.map_features(ice, G.cells), rep)
    rows.append(("features F[cell,var,day]", G.n_nodes, len(G.arc_u), t, mib, rep))
    vals = F.day(0)
    s = pipeline.snap_point(G, aoi, aoi.start, "start", 50.0).node
    g = pipeline.snap_point(G, aoi, aoi.goal, "goal", 50.0).node
    w = pipeline.Weights()

    def make() -> Any:
        th = derive_thresholds(vals, percentile=w.warn_percentile, missing=frozenset(F.missing))
        return assemble.graph_to_problem(G, vals, start=s, goal=g, weights=w, thresholds=th)

    P, t, mib = timed(make, rep)
    rows.append(("costs -> problem", P.n_nodes, P.n_arcs, t, mib, rep))
    from arctic_core.solvers import _astar_kernel

    solve_exact(P)  # warm the problem's cached matrices once, as a UI re-solve would
    n = repeat if not big else 5
    path = "compiled kernel" if _astar_kernel.loaded() or big else "SciPy"
    r, t, mib = timed(lambda: solve_exact(P), n)
    rows.append((f"exact solve, {path} ({r.status})", P.n_nodes, P.n_turns, t, mib, n))
    if path == "SciPy" and _astar_kernel.warm_up():  # the dashboard's path once it has loaded the kernel
        r, t, mib = timed(lambda: solve_exact(P), n)
        rows.append((f"exact solve, compiled kernel ({r.status})", P.n_nodes, P.n_turns, t, mib, n))
    return rows


def main() -> None:
    """Print the table."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--res", type=int, nargs="+", default=[5, 7])
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--preset", default="nsr")
    args = ap.parse_args()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print(f"{'res':>3} {'stage':40} {'cells':>9} {'arcs/turns':>11} {'median s':>10} {'peak MiB':>9} {'runs':>4}")
    for res in args.res:
        for stage, cells, arcs, t, mib, n in run(res, args.repeat, args.preset):
            print(f"{res:>3} {stage:40} {cells:>9,} {arcs:>11,} {t:>10.4f} {mib:>9.0f} {n:>4}")


if __name__ == "__main__":
    main()
