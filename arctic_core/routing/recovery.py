"""Path recovery (paper "path recovery"): active arcs -> ordered s->g route, with honest repair counting."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from arctic_core._types import FloatArray, IntArray
from arctic_core.errors import InfeasibleModelError
from arctic_core.routing.model import RoutingModel
from arctic_core.routing.problem import RoutingProblem


@dataclasses.dataclass(frozen=True)
class Recovery:
    """A recovered route and how it was obtained.

    ``method`` is ``"flow"`` (followed the solver's positive flow from s to g),
    ``"active_subgraph"`` (shortest path inside the solver's active arcs) or ``"relinked"``
    (pieces joined by cheapest connections through arcs the solver did *not* select).
    ``repaired_cells`` counts route cells touched by no active arc (inserted by repair);
    ``unused_active_arcs`` counts active arcs left off the route (detached cycles/branches).
    """

    nodes: IntArray
    method: str
    repaired_cells: int
    inserted_arcs: int
    unused_active_arcs: int
    notes: tuple[str, ...]

    @property
    def is_solver_route(self) -> bool:
        """True when every arc of the route was selected by the solver."""
        return self.inserted_arcs == 0


def recover_route(model: RoutingModel, sample: Mapping[Any, float]) -> Recovery:
    """Recover an ordered route from a model sample (x and, if present, f values)."""
    x = model.x_values(dict(sample))
    f = model.f_values(dict(sample))
    return recover_from_arcs(model.problem, model.arcs[x > 0.5], flow=f[x > 0.5])


def recover_from_arcs(problem: RoutingProblem, active: npt.ArrayLike, *, flow: npt.ArrayLike | None = None) -> Recovery:
    """Recover a route from the problem arc ids the solver activated.

    Steps, as in the paper: (1) follow positive flow from s; (2) else the cheapest s->g
    path using only active arcs (weights c_ij); (3) else minimal-cost relinking: the cheapest
    s->g path where active arcs cost nothing extra and any other arc costs its c_ij, so the
    inserted connections are the cheapest that join the solver's pieces.

    Raises
    ------
    InfeasibleModelError
        If no route exists at all (cannot happen on a connected problem).
    """
    P = problem
    act = np.unique(np.asarray(active, dtype=np.int64))
    fl = None if flow is None else np.asarray(flow, dtype=np.float64)
    if fl is not None and len(fl) == len(np.asarray(active)):
        order = np.argsort(np.asarray(active, dtype=np.int64))
        fl = fl[order]
    notes: list[str] = []
    if len(act):
        route = _follow_flow(P, act, fl)
        if route is not None:
            return _finish(P, route, act, "flow", notes)
        route = _shortest(P, act, only_active=True)
        if route is not None:
            notes.append("flow did not trace a simple s->g path; ordered by the shortest path through active arcs")
            return _finish(P, route, act, "active_subgraph", notes)
    route = _shortest(P, act, only_active=False)
    if route is None:
        msg = "no s->g route exists in this problem even after relinking"
        raise InfeasibleModelError(msg)
    rec = _finish(P, route, act, "relinked", notes)
    extra = (
        f"the solver's active arcs do not connect start to goal; relinking inserted {rec.inserted_arcs} arcs "
        f"({rec.repaired_cells} cells the solver never touched): this route is a repair, not the solver's own"
    )
    return dataclasses.replace(rec, notes=(*rec.notes, extra))


def _follow_flow(P: RoutingProblem, act: IntArray, fl: FloatArray | None) -> IntArray | None:
    """Walk from s along active out-arcs, preferring the largest flow; None unless it is a simple s->g path."""
    by_tail: dict[int, list[int]] = {}
    for a in act.tolist():
        by_tail.setdefault(int(P.arc_u[a]), []).append(a)
    score = {int(a): (float(fl[k]) if fl is not None else 1.0) for k, a in enumerate(act.tolist())}
    cur, seen, nodes = P.start, {P.start}, [P.start]
    while cur != P.goal:
        outs = by_tail.get(cur, [])
        if not outs:
            return None
        a = max(outs, key=lambda t: score[t])
        if fl is not None and score[a] <= 0.5:
            return None
        cur = int(P.arc_v[a])
        if cur in seen:
            return None
        seen.add(cur)
        nodes.append(cur)
    return np.asarray(nodes, dtype=np.int64)


def _shortest(P: RoutingProblem, act: IntArray, *, only_active: bool) -> IntArray | None:
    """Cheapest s->g node path: over active arcs only, or over all arcs with active ones nearly free."""
    if only_active:
        arcs = act
        w = P.arc_cost[arcs]
    else:
        arcs = np.arange(P.n_arcs)
        w = P.arc_cost.copy()
        w[act] = 1e-9 * w[act]  # use the solver's arcs wherever they help; cost only inserted ones
    if not len(arcs):
        return None
    M = csr_matrix((w, (P.arc_u[arcs], P.arc_v[arcs])), shape=(P.n_nodes, P.n_nodes))
    dist, pred = dijkstra(M, directed=True, indices=P.start, return_predecessors=True)
    if not np.isfinite(dist[P.goal]):
        return None
    out = [P.goal]
    while out[-1] != P.start:
        out.append(int(pred[out[-1]]))
    return np.asarray(out[::-1], dtype=np.int64)


def _finish(P: RoutingProblem, route: IntArray, act: IntArray, method: str, notes: list[str]) -> Recovery:
    arcs = P.arc_index(route[:-1], route[1:])
    inserted = int(np.sum(~np.isin(arcs, act)))
    touched = np.zeros(P.n_nodes, dtype=bool)
    touched[P.arc_u[act]] = True
    touched[P.arc_v[act]] = True
    repaired = int(np.sum(~touched[route]))
    unused = int(np.sum(~np.isin(act, arcs)))
    if unused:
        notes.append(f"{unused} active arcs are off the route (detached cycles or branches) and were dropped")
    return Recovery(route, method, repaired, inserted, unused, tuple(notes))


def route_rows_feasible(model: RoutingModel, sample: dict[str, float], route: IntArray) -> bool:
    """``model.is_feasible(sample)`` for a route's sample, checking only the rows it can violate.

    In the builder's rows every other row has all its variables at 0 in a route sample and
    holds there (flow 0 == 0 off the terminals, degree/link/noturn rows 0 <= rhs), so the
    rows of the route's nodes and arcs, the terminals and the length window decide. With
    cycle cuts, ``mtz[u,v]`` (pos[v] - pos[u] - M x >= 1 - M) holds for any in-bounds orders
    when x = 0, so the route's arcs' rows and the bounds of the nonzero orders decide (0 is in bounds).
    """
    P = model.problem
    if model.cycle_cuts:
        cqm = model.cqm
        for n in model.nodes.tolist():
            lab = f"pos[{n}]"
            val = float(sample.get(lab, 0.0))
            if val and not cqm.lower_bound(lab) - 1e-9 <= val <= cqm.upper_bound(lab) + 1e-9:
                return False
    v = np.asarray(route, dtype=np.int64)
    labels = [f"{fam}[{n}]" for n in {*v.tolist(), P.start, P.goal} for fam in ("flow", "in", "out")]
    labels += [f"link[{a},{b}]" for a, b in zip(v[:-1].tolist(), v[1:].tolist(), strict=True)]
    arcs = P.arc_index(v[:-1], v[1:])
    labels += [f"noturn[{a},{b}]" for a, b in zip(arcs[:-1].tolist(), arcs[1:].tolist(), strict=True)]
    labels += ["len_lo", "len_hi"]
    if model.cycle_cuts:
        labels += [f"mtz[{a},{b}]" for a, b in zip(v[:-1].tolist(), v[1:].tolist(), strict=True)]
    cons = model.cqm.constraints
    for lab in labels:
        c = cons.get(lab)
        if c is None:
            continue
        if not c.lhs.is_linear():  # pragma: no cover - the builder's rows are linear
            return model.is_feasible(sample)
        lhs = float(c.lhs.offset) + sum(float(b) * float(sample.get(x, 0.0)) for x, b in c.lhs.iter_linear())
        rhs = float(c.rhs)
        sense = c.sense.value
        if (
            (sense == "==" and abs(lhs - rhs) > 1e-6)
            or (sense == "<=" and lhs > rhs + 1e-6)
            or (sense == ">=" and lhs < rhs - 1e-6)
        ):
            return False
    return True
