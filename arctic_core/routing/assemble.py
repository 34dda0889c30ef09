"""Assembly of a routing instance: a weight-free cell graph plus cell values and weights -> RoutingProblem."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from arctic_core.config import Weights
from arctic_core.errors import InvalidInputError
from arctic_core.grid.graph import CellGraph, components
from arctic_core.routing import costs
from arctic_core.routing.problem import FloatArray, RoutingProblem


def graph_to_problem(
    G: CellGraph,
    cell_values: Mapping[str, FloatArray],
    *,
    start: int,
    goal: int,
    weights: Weights,
    thresholds: costs.Thresholds,
    meta: dict[str, Any] | None = None,
) -> RoutingProblem:
    """Attach the cost model (arc costs by term, turn weights, length window) to a graph."""
    if start == goal:
        msg = "start and goal snap to the same sea cell; choose points farther apart"
        raise InvalidInputError(msg)
    ac = costs.arc_costs(
        G.lat,
        G.lng,
        G.arc_u,
        G.arc_v,
        cell_values,
        start=start,
        goal=goal,
        weights=weights,
        thresholds=thresholds,
        arc_km=G.arc_km,
        geometry=G.geometry,
    )
    tw = costs.turn_weights(G.turn_cos, weights)
    info: dict[str, Any] = {"weights": weights.to_dict(), "thresholds": thresholds.to_dict(), "res": G.res}
    info.update(meta or {})
    arc_u, arc_v, arc_km, arc_cost, terms = G.arc_u, G.arc_v, G.arc_km, ac.total, dict(ac.terms)
    turn_a, turn_b = G.turn_a, G.turn_b
    if weights.max_thick_m > 0:  # the vessel's ice limit closes arcs through thicker ice
        thick = np.nan_to_num(np.asarray(cell_values.get(costs.THICK, np.zeros(G.n_nodes)), dtype=np.float64))
        keep = np.maximum(thick[G.arc_u], thick[G.arc_v]) <= weights.max_thick_m
        new_id = np.cumsum(keep) - 1
        tkeep = keep[G.turn_a] & keep[G.turn_b]
        arc_u, arc_v, arc_km, arc_cost = G.arc_u[keep], G.arc_v[keep], G.arc_km[keep], arc_cost[keep]
        terms = {k: v[keep] for k, v in terms.items()}
        turn_a, turn_b, tw = new_id[G.turn_a[tkeep]], new_id[G.turn_b[tkeep]], tw[tkeep]
        labels = components(G)
        info["ice_limit"] = {
            "max_thick_m": weights.max_thick_m,
            "closed_arcs": int((~keep).sum()),
            "connected_without_limit": bool(labels[start] == labels[goal]),
        }
    return RoutingProblem(
        cells=G.cells,
        lat=G.lat,
        lng=G.lng,
        arc_u=arc_u,
        arc_v=arc_v,
        arc_cost=arc_cost,
        arc_km=arc_km,
        turn_a=turn_a,
        turn_b=turn_b,
        turn_w=tw,
        start=int(start),
        goal=int(goal),
        L_min=weights.L_min,
        L_max=weights.L_max,
        W_len=weights.W_len,
        arc_terms=terms,
        meta=info,
    )
