"""Speed of the sea-cell graph build, stage by stage: neighbours, centroids, turns/geometry (prints a table).

    .venv/bin/python benchmarks/bench_graph.py                      # nsr corridor, res 5 6 7, 3 runs each
    .venv/bin/python benchmarks/bench_graph.py --res 7 --repeat 5 --skip-old

"old" is the per-cell h3 path (one ``grid_disk`` and one ``cell_to_latlng`` call per cell,
as ``build_graph`` had it); "new" is :mod:`arctic_core.grid.neighbors`, timed cold (its
learned lattice and fitted face maps are cleared before every run, as in a fresh process).
"turns+geom" is ``graph_from_arcs`` (turn pairs, angles, arc geometry); "projected" is
new neighbours + new centroids + turns+geom; "build_graph" times the function as it is
wired now. Every time is the median of ``--repeat`` runs. With the old path the arcs are
checked for equality and the centroids for their largest difference from h3's.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from collections.abc import Callable
from typing import Any

import h3.api.basic_int as h3i
import numpy as np


def timed(fn: Callable[[], Any], repeat: int, before: Callable[[], None] | None = None) -> tuple[Any, float]:
    """(last result, median seconds) of ``repeat`` runs; ``before`` runs untimed ahead of each."""
    times, out = [], None
    for _ in range(repeat):
        if before is not None:
            before()
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return out, statistics.median(times)


def old_neighbours(c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The per-cell grid_disk arcs (the reference definition)."""
    rings = [h3i.grid_disk(int(x), 1) for x in c]
    counts = np.fromiter((len(r) for r in rings), dtype=np.int64, count=len(c))
    nb = np.fromiter((y for r in rings for y in r), dtype=np.uint64, count=int(counts.sum()))
    src = np.repeat(np.arange(len(c), dtype=np.int64), counts)
    pos = np.clip(np.searchsorted(c, nb), 0, len(c) - 1)
    keep = (c[pos] == nb) & (pos != src)
    arc_u, arc_v = src[keep], pos[keep].astype(np.int64)
    order = np.lexsort((arc_v, arc_u))
    return arc_u[order], arc_v[order]


def old_centroids(c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One cell_to_latlng per cell."""
    ll = np.array([h3i.cell_to_latlng(int(x)) for x in c], dtype=np.float64)
    return ll[:, 0], ll[:, 1]


def clear_caches() -> None:
    """Forget what neighbors.py learned, so each run pays the first-time cost."""
    from arctic_core.grid import neighbors

    for fn in (neighbors._lattice, neighbors._face_maps, neighbors._icosahedron_faces):
        fn.cache_clear()


def run(res: int, repeat: int, preset: str, skip_old: bool) -> dict[str, Any]:
    """One table row."""
    from arctic_core import geo
    from arctic_core.grid import cells as gc
    from arctic_core.grid import graph, neighbors
    from arctic_core.grid.aoi import get_preset

    c = np.unique(np.asarray(gc.sea_cells(get_preset(preset), res), dtype=np.uint64))
    row: dict[str, Any] = {"res": res, "cells": len(c)}
    (u, v), row["new nbrs"] = timed(lambda: neighbors.neighbor_arcs(c), repeat, clear_caches)
    (lat, lng), row["new cent"] = timed(lambda: neighbors.cell_centroids_fast(c), repeat, clear_caches)
    lng = geo.wrap_lng(lng)
    G, row["turns+geom"] = timed(lambda: graph.graph_from_arcs(c, lat, lng, u, v), repeat)
    row["arcs"], row["turns"] = len(u), len(G.turn_a)
    row["projected"] = row["new nbrs"] + row["new cent"] + row["turns+geom"]
    if not skip_old:
        (ou, ov), row["old nbrs"] = timed(lambda: old_neighbours(c), repeat)
        (olat, olng), row["old cent"] = timed(lambda: old_centroids(c), repeat)
        row["same arcs"] = "yes" if np.array_equal(u, ou) and np.array_equal(v, ov) else "NO"
        a, b = neighbors._unit_xyz(lat, lng), neighbors._unit_xyz(olat, olng)
        row["cent err"] = float(np.degrees(np.linalg.norm(np.cross(a, b), axis=1).max()))
        _, row["build_graph"] = timed(lambda: graph.build_graph(c), repeat)
    return row


COLUMNS = (
    ("res", "{:>3}"),
    ("cells", "{:>9,}"),
    ("arcs", "{:>10,}"),
    ("turns", "{:>11,}"),
    ("old nbrs", "{:>9.3f}"),
    ("new nbrs", "{:>9.3f}"),
    ("old cent", "{:>9.3f}"),
    ("new cent", "{:>9.3f}"),
    ("turns+geom", "{:>10.3f}"),
    ("projected", "{:>9.3f}"),
    ("build_graph", "{:>11.3f}"),
    ("same arcs", "{:>9}"),
    ("cent err", "{:>9.1e}"),
)


def main() -> None:
    """Print the table."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--res", type=int, nargs="+", default=[5, 6, 7])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--preset", default="nsr")
    ap.add_argument("--skip-old", action="store_true", help="skip the per-cell h3 path and build_graph (slow at res 7)")
    args = ap.parse_args()
    py, h3v = platform.python_version(), h3i.versions()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {py}, h3 {h3v['python']} (C {h3v['c']})")
    print(
        f"preset {args.preset}; median of {args.repeat} runs in seconds; cent err: largest centroid difference, degrees"
    )
    width = [max(len(name), len(fmt.format(0) if "," in fmt or "." in fmt else "")) for name, fmt in COLUMNS]
    print(" ".join(f"{name:>{w}}" for (name, _), w in zip(COLUMNS, width, strict=True)))
    for res in args.res:
        row = run(res, args.repeat, args.preset, args.skip_old)
        cells = [fmt.format(row[name]) if name in row else "-" for name, fmt in COLUMNS]
        print(" ".join(f"{s:>{w}}" for s, w in zip(cells, width, strict=True)), flush=True)


if __name__ == "__main__":
    main()
