"""Small routing instances the tests build themselves (no files, no landmask)."""

from __future__ import annotations

import h3
import numpy as np

from arctic_core.config import Weights
from arctic_core.grid.graph import build_graph
from arctic_core.routing.assemble import graph_to_problem
from arctic_core.routing.costs import derive_thresholds
from arctic_core.routing.problem import RoutingProblem


def disk_cells(lat: float = 72.0, lng: float = 150.0, k: int = 3, res: int = 5) -> np.ndarray:
    """uint64 H3 ids of a k-ring disk."""
    c0 = h3.latlng_to_cell(lat, lng, res)
    return np.array(sorted(h3.str_to_int(c) for c in h3.grid_disk(c0, k)), dtype=np.uint64)


def make_problem(
    k: int = 3,
    *,
    seed: int = 0,
    weights: Weights | None = None,
    lat: float = 72.0,
    lng: float = 150.0,
    res: int = 5,
    drop: float = 0.0,
    start: int | None = None,
    goal: int | None = None,
) -> RoutingProblem:
    """A random-ice problem on a k-ring disk; ``drop`` removes that fraction of cells (islands)."""
    rng = np.random.default_rng(seed)
    cells = disk_cells(lat, lng, k, res)
    if drop:
        keep = rng.random(len(cells)) >= drop
        cells = cells[keep]
    G = build_graph(cells)
    n = G.n_nodes
    vals = {
        "thickness_m": rng.uniform(0.0, 1.2, n),
        "age_yr": rng.uniform(0.0, 3.0, n),
        "conc_frac": rng.uniform(0.0, 1.0, n),
        "snow_m": rng.uniform(0.0, 0.3, n),
        "drift_u_ms": rng.normal(0.0, 0.1, n),
        "drift_v_ms": rng.normal(0.0, 0.1, n),
    }
    w = weights or Weights(W_drift=2.0)
    th = derive_thresholds(vals, percentile=w.warn_percentile, conc_direction=w.conc_direction)
    s = int(np.argmin(G.lng)) if start is None else start
    g = int(np.argmax(G.lng)) if goal is None else goal
    return graph_to_problem(G, vals, start=s, goal=g, weights=w, thresholds=th)
