"""The paper's routing model as a dimod ConstrainedQuadraticModel: one builder, one _add_* per constraint family.

Variables (labels are parseable, node indices of the problem):

- ``x[u,v]``  binary, arc (u, v) is on the route;
- ``f[u,v]``  flow on arc (u, v), ``0 <= f <= x`` (REAL by default; dimod's CQM supports
  real variables in linear constraints, which is all the flow needs; ``flow_vartype="BINARY"``
  gives an all-discrete model for converters such as ``dimod.cqm_to_bqm`` that reject reals —
  the flow of a feasible solution is 0/1 on the route anyway);
- ``len_short`` / ``len_over`` integer slacks of the soft length window (only when it is active);
- ``pos[v]``  integer visiting order for the optional cycle cuts (only when enabled).

Objective (SPEC "Objective and constraints")::

    sum c_a x_a + sum_{turn (a,b)} omega_ab x_a x_b + W_len (len_short^2 + len_over^2)

Constraint families (labels):

- ``flow[v]``   sum_out f - sum_in f == +1 at s, -1 at g, 0 elsewhere (paper eq. "condition");
- ``link[u,v]`` f[u,v] - x[u,v] <= 0;
- ``in[v]`` / ``out[v]`` degree in the SPEC's *intended* meaning of the paper's Phi_deg:
  in-degree <= 1 and out-degree <= 1 everywhere, out-degree == 1 at s, in-degree == 1 at g.
  (The paper prints Phi_deg as a soft penalty asking degree 2 of *every* non-terminal node,
  which would reward covering the graph; these are hard constraints giving degree 2 on
  the route and 0 elsewhere.) A ``<= 1`` row over a single variable is always true and is
  left out;
- ``len_lo`` / ``len_hi`` : sum x + len_short >= L_min, sum x - len_over <= L_max. Because
  the objective grows with each slack, at any optimum (and in :meth:`RoutingModel.route_sample`)
  ``len_short = max(0, L_min - sum x)`` and ``len_over = max(0, sum x - L_max)``, so
  ``W_len * (len_short^2 + len_over^2)`` is exactly the paper's soft
  Phi_len = W_len [max(0, L_min - sum x)^2 + max(0, sum x - L_max)^2];
- ``mtz[u,v]`` (optional) pos[v] - pos[u] - M x[u,v] >= 1 - M: Miller-Tucker-Zemlin cuts
  that forbid detached cycles. The paper's flow constraints allow x-cycles that carry no
  route flow; with positive arc costs they never pay off, *except* when L_min binds, where
  a cheap detached 2- or 3-cycle would lower Phi_len. ``cycle_cuts=None`` (default) turns
  the cuts on exactly then, so the model's optimum stays the certified optimum;
- ``noturn[a,b]`` (pruning only; a, b problem arc ids) x_a + x_b <= 1 for a forbidden sharp turn.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import numpy.typing as npt

from arctic_core import geo
from arctic_core._types import FloatArray, IntArray
from arctic_core.errors import InvalidInputError
from arctic_core.routing.problem import RoutingProblem

if TYPE_CHECKING:
    import dimod

#: The paper's reported sizes (SPEC "Paper figures"): nodes, quadratic terms.
PAPER_SIZES = {"small": (2045, 5596), "medium": (5130, 14234), "large": (7884, 21959)}


@dataclasses.dataclass(frozen=True, slots=True, kw_only=True)
class Pruning:
    """Optional model reductions (all off by default = the full paper model).

    Parameters
    ----------
    max_turn_deg
        Forbid turns sharper than this angle (degrees): their quadratic term is replaced by
        a linear ``noturn[a,b]`` row ``x_a + x_b <= 1``. Changes the optimum only if the
        certified route turns sharper (check with :meth:`RoutingModel.contains_route`). On an
        H3 grid the turning angles are ~0, ~60 and ~120 degrees, so ``max_turn_deg=90`` keeps
        3 of the 5 onward moves of an arc.
    min_turn_weight
        Drop quadratic terms with omega <= this (straight-on moves have omega ~ 0). The
        objective of any route changes by at most (number of arcs) * this; the model's
        number then *under*-states the route's true cost by that much, never over-states.
    max_backtrack_km
        Drop arcs whose progress along the start->goal great circle is below
        ``-max_backtrack_km`` (backward moves). Changes the optimum only if the certified
        route moves backward more than that on some arc.
    band_nodes, band_rings
        Keep only cells within ``band_rings`` H3 rings of ``band_nodes`` (e.g. the exact or
        a coarse route); see :mod:`arctic_core.routing.corridor`.
    """

    max_turn_deg: float | None = None
    min_turn_weight: float = 0.0
    max_backtrack_km: float | None = None
    band_nodes: tuple[int, ...] | None = None
    band_rings: int = 2

    def __post_init__(self) -> None:
        if self.max_turn_deg is not None and not 0.0 <= self.max_turn_deg <= 180.0:
            msg = f"`max_turn_deg` must lie in [0, 180] degrees, got {self.max_turn_deg!r}"
            raise InvalidInputError(msg)
        if self.min_turn_weight < 0:
            msg = f"`min_turn_weight` must be >= 0, got {self.min_turn_weight!r}"
            raise InvalidInputError(msg)
        if self.band_rings < 0:
            msg = f"`band_rings` must be >= 0, got {self.band_rings!r}"
            raise InvalidInputError(msg)


NO_PRUNING = Pruning()


@dataclasses.dataclass(frozen=True, slots=True)
class ModelSize:
    """Size of a built model, the paper's way (quadratic terms) and the usual way."""

    nodes: int
    arcs: int
    binary: int
    integer: int
    real: int
    variables: int
    constraints: int
    quadratic_terms: int  # x_a x_b products in the objective (the paper's count)
    slack_squares: int  # W_len * slack^2 self-terms of Phi_len
    constraints_by_family: dict[str, int]

    @property
    def terms_per_node(self) -> float:
        """Quadratic terms per node (paper ~2.7, full model ~28)."""
        return self.quadratic_terms / max(self.nodes, 1)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able dict."""
        d = dataclasses.asdict(self)
        d["terms_per_node"] = round(self.terms_per_node, 3)
        return d


@dataclasses.dataclass(frozen=True, eq=False)
class RoutingModel:
    """A built CQM and the index maps between its variables and the problem.

    ``arcs`` are the problem's arc ids kept as ``x`` variables (position i <-> ``x_labels[i]``);
    ``turns`` the problem's turn ids kept as quadratic terms; ``forbidden_turns`` those made
    into ``noturn`` rows; ``nodes`` the problem's nodes still touched by a kept arc.
    """

    problem: RoutingProblem
    cqm: dimod.ConstrainedQuadraticModel
    arcs: IntArray
    turns: IntArray
    forbidden_turns: IntArray
    nodes: IntArray
    x_labels: list[str]
    f_labels: list[str]
    flow_vartype: str
    cycle_cuts: bool
    length_slacks: tuple[str, ...]
    pruning: Pruning
    size: ModelSize
    build_seconds: float
    notes: tuple[str, ...] = ()

    # ---------------------------------------------------------------- route <-> sample
    def route_arcs(self, nodes: npt.ArrayLike) -> IntArray:
        """Positions in :attr:`arcs` of the arcs of a route; -1 where the arc is not in the model."""
        v = np.asarray(nodes, dtype=np.int64)
        ids = self.problem.arc_index(v[:-1], v[1:])
        pos = np.searchsorted(self.arcs, ids)
        pos = np.clip(pos, 0, max(len(self.arcs) - 1, 0))
        ok = (ids >= 0) & (self.arcs[pos] == ids) if len(self.arcs) else np.zeros(len(ids), dtype=bool)
        return np.where(ok, pos, -1).astype(np.int64)

    def contains_route(self, nodes: npt.ArrayLike) -> bool:
        """True if every arc and turn of the route survives pruning (then its cost is unchanged)."""
        pos = self.route_arcs(nodes)
        if np.any(pos < 0):
            return False
        if len(self.forbidden_turns) and len(pos) > 1:
            a = self.arcs[pos]
            t = self.problem.turn_index(a[:-1], a[1:])
            if np.any(np.isin(t, self.forbidden_turns)):
                return False
        return True

    def route_sample(self, nodes: npt.ArrayLike) -> dict[str, float]:
        """The model sample of a route: x = f = 1 on its arcs, 0 elsewhere, slacks/orders at their optimum.

        Raises
        ------
        InvalidInputError
            If the route uses an arc the (pruned) model does not have.
        """
        v = np.asarray(nodes, dtype=np.int64)
        pos = self.route_arcs(v)
        if np.any(pos < 0):
            msg = "the route uses an arc that is not in this (pruned) model"
            raise InvalidInputError(msg)
        xs = np.zeros(len(self.arcs))
        xs[pos] = 1.0
        sample: dict[str, float] = dict(zip(self.x_labels, xs.tolist(), strict=True))
        if self.flow_vartype != "NONE":
            sample.update(zip(self.f_labels, xs.tolist(), strict=True))
        n = len(pos)
        P = self.problem
        if "len_short" in self.length_slacks:
            sample["len_short"] = float(max(0, P.L_min - n))
        if "len_over" in self.length_slacks:
            sample["len_over"] = float(max(0, n - P.L_max))
        if self.cycle_cuts:
            order = {int(u): k for k, u in enumerate(v)}
            for u in self.nodes:
                sample[f"pos[{u}]"] = float(order.get(int(u), 0))
        return sample

    def x_values(self, sample: dict[Any, float]) -> FloatArray:
        """x of every kept arc from a sample (missing labels read as 0)."""
        return np.array([float(sample.get(lab, 0.0)) for lab in self.x_labels])

    def f_values(self, sample: dict[Any, float]) -> FloatArray:
        """Flow of every kept arc from a sample (missing labels read as 0)."""
        return np.array([float(sample.get(lab, 0.0)) for lab in self.f_labels])

    def energy(self, sample: dict[Any, float]) -> float:
        """Objective energy of a sample (no constraint penalties)."""
        return float(self.cqm.objective.energy(sample))

    def is_feasible(self, sample: dict[Any, float], *, atol: float = 1e-6) -> bool:
        """All constraints satisfied."""
        return bool(self.cqm.check_feasible(sample, atol=atol))


def build_cqm(
    problem: RoutingProblem,
    *,
    pruning: Pruning = NO_PRUNING,
    flow_vartype: Literal["REAL", "BINARY", "NONE"] = "REAL",
    cycle_cuts: bool | None = None,
) -> RoutingModel:
    """Build the paper's CQM of ``problem`` (see the module docstring for every family).

    Parameters
    ----------
    problem
        The instance.
    pruning
        Optional reductions (:class:`Pruning`); default none.
    flow_vartype
        ``"REAL"`` (paper: continuous flow), ``"BINARY"``, or ``"NONE"``: no f variables,
        conservation written on x itself (``flow[v]``: sum_out x - sum_in x = b_v) and only
        ``in[v] <= 1`` (out-degree then follows). With in/out-degree <= 1 the paper's flow is
        0/1 and equal to x on the route, so both have the same routes and the same optimum;
        the x-only form is what :mod:`arctic_core.solvers.cqm_local` turns into BQMs
        (half the binaries, no link rows).
    cycle_cuts
        Add MTZ cuts against detached cycles; ``None`` = only when the L_min term is active.
    """
    import dimod
    t0 = time.perf_counter()
    P = problem
    if flow_vartype not in ("REAL", "BINARY", "NONE"):
        msg = f"`flow_vartype` must be 'REAL', 'BINARY' or 'NONE', got {flow_vartype!r}"
        raise InvalidInputError(msg)
    arcs, turns, forbidden, notes = _select(P, pruning)
    u, v = P.arc_u[arcs], P.arc_v[arcs]
    x_labels = [f"x[{a},{b}]" for a, b in zip(u.tolist(), v.tolist(), strict=True)]
    f_labels = [f"f[{a},{b}]" for a, b in zip(u.tolist(), v.tolist(), strict=True)]
    if flow_vartype == "NONE":
        f_labels = x_labels  # the flow is carried by x itself
    nodes = np.unique(np.concatenate([u, v, [P.start, P.goal]])).astype(np.int64)
    use_cuts = (P.L_min > 0 and P.W_len > 0) if cycle_cuts is None else bool(cycle_cuts)

    cqm = dimod.ConstrainedQuadraticModel()
    fam: dict[str, int] = {}
    slacks = _add_objective(cqm, P, arcs, turns, x_labels)
    if flow_vartype != "NONE":
        _add_flow_variables(cqm, f_labels, flow_vartype)
    fam["flow"] = _add_flow_conservation(cqm, P, arcs, nodes, f_labels)
    fam["link"] = _add_flow_links(cqm, x_labels, f_labels) if flow_vartype != "NONE" else 0
    fam["in"], fam["out"] = _add_degree(cqm, P, arcs, nodes, x_labels, out_rows=flow_vartype != "NONE")
    fam["len"] = _add_length_window(cqm, P, x_labels, slacks)
    fam["mtz"] = _add_cycle_cuts(cqm, P, arcs, nodes, x_labels) if use_cuts else 0
    fam["noturn"] = _add_forbidden_turns(cqm, P, arcs, forbidden, x_labels)

    vt = [cqm.vartype(x) for x in cqm.variables]
    size = ModelSize(
        nodes=len(nodes), arcs=len(arcs),
        binary=sum(t is dimod.BINARY for t in vt), integer=sum(t is dimod.INTEGER for t in vt),
        real=sum(t is dimod.REAL for t in vt),
        variables=len(cqm.variables), constraints=len(cqm.constraints), constraints_by_family=fam,
        quadratic_terms=len(turns), slack_squares=len(slacks),
    )
    return RoutingModel(
        problem=P, cqm=cqm,
        arcs=arcs, turns=turns, forbidden_turns=forbidden, nodes=nodes,
        x_labels=x_labels, f_labels=f_labels, flow_vartype=flow_vartype,
        cycle_cuts=use_cuts, length_slacks=tuple(slacks), pruning=pruning,
        size=size, build_seconds=time.perf_counter() - t0, notes=tuple(notes),
    )


# ---------------------------------------------------------------------------- pruning
def _select(P: RoutingProblem, pr: Pruning) -> tuple[IntArray, IntArray, IntArray, list[str]]:
    """Kept arcs, kept quadratic turns, forbidden turns (all as problem ids), and notes."""
    notes: list[str] = []
    keep_arc = np.ones(P.n_arcs, dtype=bool)
    if pr.band_nodes is not None:
        from arctic_core.routing.corridor import ring_mask

        mask = ring_mask(P, np.asarray([*pr.band_nodes, P.start, P.goal], dtype=np.int64), pr.band_rings)
        keep_arc &= mask[P.arc_u] & mask[P.arc_v]
        notes.append(f"band: {int(mask.sum())} of {P.n_nodes} cells within {pr.band_rings} rings of the reference")
    if pr.max_backtrack_km is not None:
        along = _along_track_km(P)
        prog = along[P.arc_v] - along[P.arc_u]
        keep_arc &= prog >= -pr.max_backtrack_km
        notes.append(f"backward arcs (progress < -{pr.max_backtrack_km:g} km) dropped")
    arcs = np.flatnonzero(keep_arc).astype(np.int64)
    tk = keep_arc[P.turn_a] & keep_arc[P.turn_b]
    forbid = np.zeros(P.n_turns, dtype=bool)
    if pr.max_turn_deg is not None and P.n_turns:
        i, j, k = P.arc_u[P.turn_a], P.arc_v[P.turn_a], P.arc_v[P.turn_b]
        c = geo.turn_cos(P.lat[i], P.lng[i], P.lat[j], P.lng[j], P.lat[k], P.lng[k])
        forbid = tk & (c < math.cos(math.radians(pr.max_turn_deg)))
        notes.append(f"turns sharper than {pr.max_turn_deg:g} deg forbidden ({int(forbid.sum())} rows)")
    quad = tk & ~forbid
    if pr.min_turn_weight > 0:
        small = quad & (P.turn_w <= pr.min_turn_weight)
        quad &= ~small
        notes.append(f"{int(small.sum())} quadratic terms with omega <= {pr.min_turn_weight:g} dropped")
    return arcs, np.flatnonzero(quad).astype(np.int64), np.flatnonzero(forbid).astype(np.int64), notes


def _along_track_km(P: RoutingProblem) -> FloatArray:
    """Signed distance of every node along the start->goal great circle, measured from the start."""
    a = geo.to_xyz(P.lat[P.start], P.lng[P.start])
    b = geo.to_xyz(P.lat[P.goal], P.lng[P.goal])
    n = np.cross(a, b)
    if np.linalg.norm(n) < 1e-15:
        return np.zeros(P.n_nodes)
    n /= np.linalg.norm(n)
    t = np.cross(n, a)  # tangent at a towards b
    p = geo.to_xyz(P.lat, P.lng)
    from arctic_core.config import EARTH_RADIUS_KM

    return np.arctan2(p @ t, p @ a) * EARTH_RADIUS_KM


# ---------------------------------------------------------------------------- families
def _local(arcs: IntArray, ids: IntArray) -> IntArray:
    return np.searchsorted(arcs, ids).astype(np.int64)


def _add_objective(
    cqm: dimod.ConstrainedQuadraticModel, P: RoutingProblem, arcs: IntArray, turns: IntArray, x_labels: list[str]
) -> list[str]:
    """sum c x + sum omega x_a x_b (+ W_len slack^2 terms); returns the slack labels created."""
    import dimod
    row = _local(arcs, P.turn_a[turns])
    col = _local(arcs, P.turn_b[turns])
    bqm = dimod.BinaryQuadraticModel.from_numpy_vectors(
        P.arc_cost[arcs], (row, col, P.turn_w[turns]), 0.0, dimod.BINARY, variable_order=x_labels
    )
    qm = dimod.QuadraticModel.from_bqm(bqm)
    slacks: list[str] = []
    if P.W_len > 0 and P.L_min > 0:
        qm.add_variable(dimod.INTEGER, "len_short", lower_bound=0, upper_bound=P.L_min)
        qm.add_quadratic("len_short", "len_short", P.W_len)
        slacks.append("len_short")
    if P.W_len > 0 and P.L_max > 0 and len(arcs) > P.L_max:
        qm.add_variable(dimod.INTEGER, "len_over", lower_bound=0, upper_bound=len(arcs) - P.L_max)
        qm.add_quadratic("len_over", "len_over", P.W_len)
        slacks.append("len_over")
    cqm.set_objective(qm)
    return slacks


def _add_flow_variables(cqm: dimod.ConstrainedQuadraticModel, f_labels: list[str], vartype: str) -> None:
    import dimod
    if vartype == "REAL":
        cqm.add_variables(dimod.REAL, f_labels, lower_bound=0.0, upper_bound=1.0)
    else:
        cqm.add_variables(dimod.BINARY, f_labels)


def _incidence(P: RoutingProblem, arcs: IntArray, nodes: IntArray) -> tuple[list[list[int]], list[list[int]]]:
    """For each node of ``nodes``: positions (in ``arcs``) of its out-arcs and in-arcs."""
    where = {int(n): k for k, n in enumerate(nodes)}
    outs: list[list[int]] = [[] for _ in nodes]
    ins: list[list[int]] = [[] for _ in nodes]
    for k, (a, b) in enumerate(zip(P.arc_u[arcs].tolist(), P.arc_v[arcs].tolist(), strict=True)):
        outs[where[a]].append(k)
        ins[where[b]].append(k)
    return outs, ins


def _add_flow_conservation(
    cqm: dimod.ConstrainedQuadraticModel, P: RoutingProblem, arcs: IntArray, nodes: IntArray, f_labels: list[str]
) -> int:
    """flow[v]: sum_out f - sum_in f == +1 (s), -1 (g), 0 (else)."""
    outs, ins = _incidence(P, arcs, nodes)
    for k, n in enumerate(nodes.tolist()):
        rhs = 1 if n == P.start else (-1 if n == P.goal else 0)
        terms = [(f_labels[a], 1.0) for a in outs[k]] + [(f_labels[a], -1.0) for a in ins[k]]
        cqm.add_constraint_from_iterable(terms, "==", rhs, label=f"flow[{n}]")
    return len(nodes)


def _add_flow_links(cqm: dimod.ConstrainedQuadraticModel, x_labels: list[str], f_labels: list[str]) -> int:
    """link[u,v]: f - x <= 0."""
    for xl, fl in zip(x_labels, f_labels, strict=True):
        cqm.add_constraint_from_iterable([(fl, 1.0), (xl, -1.0)], "<=", 0.0, label="link" + xl[1:])
    return len(x_labels)


def _add_degree(
    cqm: dimod.ConstrainedQuadraticModel,
    P: RoutingProblem,
    arcs: IntArray,
    nodes: IntArray,
    x_labels: list[str],
    *,
    out_rows: bool = True,
) -> tuple[int, int]:
    """in[v] <= 1 (== 1 at g), out[v] <= 1 (== 1 at s); single-variable <= 1 rows omitted.

    ``out_rows=False`` (x-only flow) keeps only the in-rows: conservation on x implies the rest.
    """
    outs, ins = _incidence(P, arcs, nodes)
    n_in = n_out = 0
    for k, n in enumerate(nodes.tolist()):
        for name, lst, must in (("in", ins[k], n == P.goal), ("out", outs[k], n == P.start)):
            if name == "out" and not out_rows and not must:
                continue
            if not must and len(lst) <= 1:
                continue
            cqm.add_constraint_from_iterable(
                [(x_labels[a], 1.0) for a in lst], "==" if must else "<=", 1.0, label=f"{name}[{n}]"
            )
            if name == "in":
                n_in += 1
            else:
                n_out += 1
    return n_in, n_out


def _add_length_window(
    cqm: dimod.ConstrainedQuadraticModel, P: RoutingProblem, x_labels: list[str], slacks: list[str]
) -> int:
    """len_lo: sum x + len_short >= L_min; len_hi: sum x - len_over <= L_max (soft via the slack^2 terms)."""
    n = 0
    if "len_short" in slacks:
        cqm.add_constraint_from_iterable(
            [(x, 1.0) for x in x_labels] + [("len_short", 1.0)], ">=", float(P.L_min), label="len_lo"
        )
        n += 1
    if "len_over" in slacks:
        cqm.add_constraint_from_iterable(
            [(x, 1.0) for x in x_labels] + [("len_over", -1.0)], "<=", float(P.L_max), label="len_hi"
        )
        n += 1
    return n


def _add_cycle_cuts(
    cqm: dimod.ConstrainedQuadraticModel, P: RoutingProblem, arcs: IntArray, nodes: IntArray, x_labels: list[str]
) -> int:
    """mtz[u,v]: pos[v] - pos[u] - M x >= 1 - M for arcs not entering s (M = number of nodes)."""
    import dimod
    M = float(len(nodes))
    for n in nodes.tolist():
        cqm.add_variable(dimod.INTEGER, f"pos[{n}]", lower_bound=0, upper_bound=len(nodes) - 1)
    cnt = 0
    for k, (a, b) in enumerate(zip(P.arc_u[arcs].tolist(), P.arc_v[arcs].tolist(), strict=True)):
        if b == P.start:
            continue
        cqm.add_constraint_from_iterable(
            [(f"pos[{b}]", 1.0), (f"pos[{a}]", -1.0), (x_labels[k], -M)], ">=", 1.0 - M, label=f"mtz[{a},{b}]"
        )
        cnt += 1
    return cnt


def _add_forbidden_turns(
    cqm: dimod.ConstrainedQuadraticModel, P: RoutingProblem, arcs: IntArray, forbidden: IntArray, x_labels: list[str]
) -> int:
    """noturn[a,b]: x_a + x_b <= 1 for turns removed by ``Pruning.max_turn_deg``."""
    la, lb = _local(arcs, P.turn_a[forbidden]), _local(arcs, P.turn_b[forbidden])
    ta, tb = P.turn_a[forbidden].tolist(), P.turn_b[forbidden].tolist()
    for ia, ib, a, b in zip(ta, tb, la.tolist(), lb.tolist(), strict=True):
        terms = [(x_labels[a], 1.0), (x_labels[b], 1.0)]
        cqm.add_constraint_from_iterable(terms, "<=", 1.0, label=f"noturn[{ia},{ib}]")
    return len(forbidden)
