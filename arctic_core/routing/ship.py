"""The ship on the grid: per-cell POLARIS assessment, attainable speed, closed cells (with buffer rings), arc hours."""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Mapping
from typing import Any

import numpy as np

from arctic_core._types import BoolArray, FloatArray, IntArray
from arctic_core.data.variables import AGE, CONC, THICK
from arctic_core.errors import InvalidInputError
from arctic_core.grid.graph import CellGraph
from arctic_core.voyage.ice_classes import IceClass, OperatingLevel
from arctic_core.voyage.polaris import PolarisCells, assess_cells
from arctic_core.voyage.profiles import load_vessel
from arctic_core.voyage.vessel import Vessel

#: Vessel used for sailing times when the request names none: the paper's corridor ends at Sabetta, served by
#: Arc7 LNG carriers. Without ``--vessel``/``--ice-class`` it only times the route; it closes nothing.
DEFAULT_VESSEL = "arc7-lng"
KN_TO_KMH = 1.852
#: Speed (kn) used to time a cell the default vessel cannot break (the paper's model keeps such cells open).
CRAWL_KN = 1.0
MAX_BUFFER_RINGS = 10


class Objective(enum.Enum):
    """What the route minimises."""

    PAPER = "paper"  # the paper's environmental and distance cost (default)
    TIME = "time"  # sailing hours of the vessel
    FUEL = "fuel"  # tonnes of fuel of the vessel

    @property
    def label(self) -> str:
        """Human-readable label for the UI."""
        return {
            Objective.PAPER: "Paper's cost (ice penalties, distance, turns)",
            Objective.TIME: "Sailing time (vessel speed in ice)",
            Objective.FUEL: "Fuel burnt (vessel fuel model)",
        }[self]

    @classmethod
    def parse(cls, text: str | Objective) -> Objective:
        """An Objective from its value; a clear error listing the choices otherwise."""
        if isinstance(text, Objective):
            return text
        try:
            return cls(str(text).strip().lower())
        except ValueError:
            msg = f"unknown objective {text!r}; choose one of {', '.join(o.value for o in cls)}"
            raise InvalidInputError(msg) from None


@dataclasses.dataclass(frozen=True, eq=False)
class CellShip:
    """The vessel's view of every cell of a graph on one day.

    ``speed_kn`` is the attainable speed (POLARIS elevated-risk limits applied; 0 where closed).
    ``closed`` cells are never entered: POLARIS special consideration for the ice class, ice the
    vessel cannot break (when the vessel was chosen explicitly) and ``buffer_rings`` around them.
    """

    vessel: Vessel
    vessel_is_default: bool
    ice_class: IceClass | None
    polaris: PolarisCells | None
    speed_kn: FloatArray
    closed: BoolArray
    closed_counts: dict[str, int]
    buffer_rings: int

    def summary(self) -> dict[str, Any]:
        """JSON-able description for reports."""
        return {
            "vessel": self.vessel.name + (" (default)" if self.vessel_is_default else ""),
            "ice_class": None if self.ice_class is None else self.ice_class.value,
            "buffer_rings": self.buffer_rings,
            "closed_cells": dict(self.closed_counts),
        }

    def closed_reason(self) -> str:
        """Why cells are closed, for an unreachable-goal message."""
        parts = [f"{n:,} {why}" for why, n in self.closed_counts.items() if n]
        return "; ".join(parts) if parts else "no cell is closed"


def resolve_vessel(vessel: str | None, ice_class: str | None) -> tuple[Vessel, bool, IceClass | None]:
    """(vessel, is_default, ice class in force): the explicit class, else the explicit vessel's, else None."""
    v = load_vessel(vessel or DEFAULT_VESSEL)
    cls = IceClass.parse(ice_class) if ice_class else (v.ice_class if vessel else None)
    if cls is not None and cls is not v.ice_class:
        v = dataclasses.replace(v, ice_class=cls)
    return v, vessel is None, cls


def assess_ship(
    G: CellGraph,
    values: Mapping[str, FloatArray],
    *,
    vessel: str | None = None,
    ice_class: str | None = None,
    buffer_rings: int = 0,
    missing: frozenset[str] = frozenset(),
) -> CellShip:
    """POLARIS, speed and closures of every cell of ``G`` for one day's ``values``."""
    if isinstance(buffer_rings, bool) or not isinstance(buffer_rings, int) or not 0 <= buffer_rings <= MAX_BUFFER_RINGS:
        msg = f"`buffer_rings` must be a whole number 0..{MAX_BUFFER_RINGS}, got {buffer_rings!r}"
        raise InvalidInputError(msg)
    v, is_default, cls = resolve_vessel(vessel, ice_class)
    n = G.n_nodes
    thick = np.clip(np.nan_to_num(np.asarray(values.get(THICK, np.zeros(n)), dtype=np.float64)), 0.0, None)
    conc = np.clip(np.nan_to_num(np.asarray(values.get(CONC, np.zeros(n)), dtype=np.float64)), 0.0, 1.0)
    age = None if AGE in missing or AGE not in values else np.nan_to_num(np.asarray(values[AGE], dtype=np.float64))
    pol = assess_cells(conc, thick, age, cls) if cls is not None else None
    speed = np.nan_to_num(v.speed_kn(thick, conc), nan=0.0)
    counts: dict[str, int] = {}
    closed = np.zeros(n, dtype=bool)
    if pol is not None:
        speed = np.minimum(speed, pol.speed_limit_kn)
        special = pol.level == OperatingLevel.SPECIAL
        counts[f"cells needing special consideration under POLARIS for {cls.label}"] = int(special.sum())
        closed |= special
    if not is_default:
        beyond = (speed <= 0) & ~closed
        counts[f"cells of ice {v.name} cannot break"] = int(beyond.sum())
        closed |= beyond
    else:  # the default vessel only times the paper's route
        speed = np.where(speed <= 0, CRAWL_KN, speed)
    if buffer_rings and closed.any():
        grown = buffer_closed(G, closed, buffer_rings)
        counts[f"cells within {buffer_rings} ring(s) of them (buffer)"] = int((grown & ~closed).sum())
        closed = grown
    speed = np.where(closed, 0.0, speed)
    return CellShip(v, is_default, cls, pol, speed, closed, counts, buffer_rings)


def buffer_closed(G: CellGraph, closed: BoolArray, rings: int) -> BoolArray:
    """``closed`` grown by ``rings`` rings of graph neighbours (vectorised over the arc arrays)."""
    out = np.asarray(closed, dtype=bool).copy()
    for _ in range(rings):
        hit = np.zeros_like(out)
        hit[G.arc_v[out[G.arc_u]]] = True
        if not (hit & ~out).any():
            break
        out |= hit
    return out


def arc_hours(arc_u: IntArray, arc_v: IntArray, arc_km: FloatArray, speed_kn: FloatArray) -> FloatArray:
    """Hours to sail each arc: half its length at the tail cell's speed, half at the head cell's (inf if closed)."""
    with np.errstate(divide="ignore"):
        inv = np.where(speed_kn > 0, 1.0 / (np.maximum(speed_kn, 1e-12) * KN_TO_KMH), np.inf)
    return 0.5 * arc_km * (inv[arc_u] + inv[arc_v])


def arc_fuel_t(
    arc_u: IntArray, arc_v: IntArray, arc_km: FloatArray, speed_kn: FloatArray, conc: FloatArray, vessel: Vessel
) -> FloatArray:
    """Tonnes of fuel to sail each arc (each half at its cell's speed and ice share)."""
    out = np.zeros(len(arc_u))
    for end in (arc_u, arc_v):
        v = speed_kn[end]
        with np.errstate(divide="ignore"):
            hours = np.where(v > 0, 0.5 * arc_km / (np.maximum(v, 1e-12) * KN_TO_KMH), np.inf)
        rate = vessel.fuel_t_per_day(np.maximum(v, 0.0), np.clip(conc[end], 0.0, 1.0))
        out += np.where(np.isfinite(hours), hours / 24.0 * rate, np.inf)
    return out
