"""Frozen, hashable configuration: the cost-model weights and their documented ranges."""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Mapping
from typing import Any

from arctic_core.errors import InvalidInputError, lookup


class ConcDirection(enum.Enum):
    """Which side of the concentration threshold is penalised."""

    HIGH = "high"  # physically natural: dense pack ice is the hazard (default)
    PAPER = "paper"  # as printed in the paper: *low* concentration is penalised

    @property
    def label(self) -> str:
        """Human-readable label for the UI."""
        return {
            ConcDirection.HIGH: "High concentration is the hazard (physical)",
            ConcDirection.PAPER: "Low concentration is penalised (as printed in the paper)",
        }[self]


@dataclasses.dataclass(frozen=True, slots=True)
class WeightSpec:
    """Documentation and range of one weight (drives CLI help and UI sliders)."""

    name: str
    default: float
    low: float
    high: float
    step: float
    unit: str
    group: str
    help: str


# The fields of WEIGHT_SPECS but the help text (in _WEIGHT_HELP), in display order.
_WEIGHT_TABLE: tuple[tuple[str, float, float, float, float, str, str], ...] = (
    # name, default, low, high, step, unit, group
    ("W_thick", 1.0, 0.0, 10.0, 0.1, "per unit penalty", "Ice"),
    ("W_age", 0.5, 0.0, 10.0, 0.1, "per unit penalty", "Ice"),
    ("W_conc", 0.5, 0.0, 10.0, 0.1, "per unit penalty", "Ice"),
    ("W_snow", 0.25, 0.0, 10.0, 0.05, "per unit penalty", "Ice"),
    ("K_safety", 10.0, 0.0, 100.0, 0.5, "cost per weighted penalty", "Ice"),
    ("W_drift", 0.0, 0.0, 100.0, 0.5, "cost per m/s", "Ice"),
    ("W_polaris", 10.0, 0.0, 100.0, 0.5, "cost per unit", "Ice"),
    ("W_dist", 1.0, 0.0, 10.0, 0.05, "cost per km", "Geometry"),
    ("W_side", 1.0, 0.0, 50.0, 0.5, "cost per unit", "Geometry"),
    ("W_lat", 1.0, 0.0, 50.0, 0.5, "cost per unit", "Geometry"),
    ("W_turn", 5.0, 0.0, 50.0, 0.5, "cost per unit", "Geometry"),
    ("H", 1.0, 0.01, 20.0, 0.01, "cost per arc", "Geometry"),
    ("W_len", 10.0, 0.0, 1000.0, 1.0, "cost per arc^2", "Length window"),
    ("L_min", 0, 0, 5000, 1, "arcs", "Length window"),
    ("L_max", 0, 0, 5000, 1, "arcs", "Length window"),
    ("warn_percentile", 75.0, 1.0, 99.0, 1.0, "percentile", "Calibration"),
)

_WEIGHT_HELP: dict[str, str] = {
    "W_thick": "Weight of the thickness penalty p_thick (0..1).",
    "W_age": "Weight of the ice-age penalty p_age (0..1).",
    "W_conc": "Weight of the concentration penalty p_conc (0..1).",
    "W_snow": "Weight of the snow-depth penalty p_snow (0..1).",
    "K_safety": "Scales the whole ice-risk term against distance.",
    "W_drift": "Weight of ice drift against the direction of travel (m/s, >= 0). 0 = the paper's equation.",
    "W_polaris": "With an ice class: weight of POLARIS elevated risk, max(0, -RIO)/10 of an arc's worst cell (0..1+).",
    "W_dist": "Cost per great-circle km of an arc.",
    "W_side": (
        "Side deviation sigma: the arc midpoint's distance from the start-goal great circle, "
        "as a fraction of the start-goal distance."
    ),
    "W_lat": "Lateral deviation lambda = 1 - cos(heading - axis heading): 0 along the axis, 2 backwards.",
    "W_turn": "Turn penalty omega = W_turn (1 - cos theta) between consecutive arcs.",
    "H": "Small constant added to every arc (keeps every arc cost > 0).",
    "W_len": "Weight of the soft length window Phi_len.",
    "L_min": "Fewest arcs before Phi_len applies (0 = no lower bound).",
    "L_max": "Most arcs before Phi_len applies (0 = no upper bound).",
    "warn_percentile": "Warning thresholds s_warn are this percentile of the corridor's ice-covered cells.",
}

#: Every numeric weight, its default, its slider range and its meaning. The paper
#: gives no numbers; these defaults put one res-5 arc (~17 km) at a cost of ~20,
#: the scale of the paper's objective per arc (1,608 / 82 nodes on `small`).
WEIGHT_SPECS: tuple[WeightSpec, ...] = tuple(WeightSpec(*row, help=_WEIGHT_HELP[row[0]]) for row in _WEIGHT_TABLE)

_SPEC_BY_NAME = {s.name: s for s in WEIGHT_SPECS}

#: Largest accepted ``max_thick_m`` (m): no sea ice is thicker (30 m is the readers' plausibility bound).
MAX_THICK_LIMIT_M = 30.0


@dataclasses.dataclass(frozen=True, slots=True, kw_only=True)
class Weights:
    """All weights of the paper's cost model (SPEC.md "Edge costs" and "Objective").

    Frozen and hashable so it can key caches. ``L_max == 0`` means no upper bound.
    See :data:`WEIGHT_SPECS` for units, ranges and meaning.
    """

    W_thick: float = 1.0
    W_age: float = 0.5
    W_conc: float = 0.5
    W_snow: float = 0.25
    K_safety: float = 10.0
    W_polaris: float = 10.0
    max_thick_m: float = 0.0
    W_drift: float = 0.0
    W_dist: float = 1.0
    W_side: float = 1.0
    W_lat: float = 1.0
    W_turn: float = 5.0
    H: float = 1.0
    W_len: float = 10.0
    L_min: int = 0
    L_max: int = 0
    warn_percentile: float = 75.0
    conc_direction: ConcDirection = ConcDirection.HIGH

    def __post_init__(self) -> None:
        for spec in WEIGHT_SPECS:
            value = getattr(self, spec.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                msg = f"weight `{spec.name}` must be a number, got {value!r}"
                raise InvalidInputError(msg)
            if not math.isfinite(value):
                msg = f"weight `{spec.name}` must be finite, got {value!r}"
                raise InvalidInputError(msg)
            if not spec.low <= value <= spec.high:
                msg = (f"weight `{spec.name}` = {value!r} is outside its range {spec.low:g}..{spec.high:g} "
                       f"[{spec.unit}]; see `arctic-route weights` for every range")
                raise InvalidInputError(msg)
        if isinstance(self.max_thick_m, bool) or not isinstance(self.max_thick_m, (int, float)) or not (
                math.isfinite(self.max_thick_m) and 0 <= self.max_thick_m <= MAX_THICK_LIMIT_M):
            msg = (f"`max_thick_m` must be a thickness 0..{MAX_THICK_LIMIT_M:g} m (0 = no limit), "
                   f"got {self.max_thick_m!r}")
            raise InvalidInputError(msg)
        for name in ("L_min", "L_max"):
            value = getattr(self, name)
            if float(value) != int(value):
                msg = f"`{name}` counts arcs and must be a whole number, got {value!r}"
                raise InvalidInputError(msg)
            object.__setattr__(self, name, int(value))
        if self.L_max and self.L_min > self.L_max:
            msg = f"`L_min` ({self.L_min}) must not exceed `L_max` ({self.L_max}); set L_max = 0 for no upper bound"
            raise InvalidInputError(msg)
        if not isinstance(self.conc_direction, ConcDirection):
            try:
                object.__setattr__(self, "conc_direction", ConcDirection(self.conc_direction))
            except ValueError:
                allowed = ", ".join(d.value for d in ConcDirection)
                msg = f"`conc_direction` must be one of {allowed}, got {self.conc_direction!r}"
                raise InvalidInputError(msg) from None

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> Weights:
        """Build from a mapping, rejecting unknown keys with the list of valid ones."""
        valid = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - valid)
        if unknown:
            msg = f"unknown weight(s) {', '.join(map(repr, unknown))}; valid names: {', '.join(sorted(valid))}"
            raise InvalidInputError(msg)
        return cls(**dict(values))

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able dict (enum as its value)."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        out["conc_direction"] = self.conc_direction.value
        return out

    def replace(self, **changes: Any) -> Weights:
        """Copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)


def weight_spec(name: str) -> WeightSpec:
    """The :class:`WeightSpec` of weight ``name``."""
    return lookup(_SPEC_BY_NAME, name, "weight", "names")


#: Paper-style route metrics parameters (SPEC.md "Metrics").
EARTH_RADIUS_KM = 6371.0
CARGO_T = 50_000.0
CO2_G_PER_TKM = 10.0


#: Largest grid a build may have, in H3 cells of the AOI (estimated from its area before any grid work,
#: see :func:`arctic_core.grid.cells.estimate_cell_count`). The paper's corridor at res 7 is ~0.78 M by
#: that estimate (builds in ~15 s and ~1.3 GB); larger AOIs are refused with the estimate and a
#: suggestion. Override with the environment variable :data:`MAX_CELLS_ENV`.
DEFAULT_MAX_CELLS = 1_500_000
MAX_CELLS_ENV = "ARCTIC_ROUTE_MAX_CELLS"


def max_cells() -> int:
    """The cell limit of a build: ``$ARCTIC_ROUTE_MAX_CELLS`` if set (a whole number >= 1), else the default."""
    import os

    raw = os.environ.get(MAX_CELLS_ENV)
    if raw is None or not raw.strip():
        return DEFAULT_MAX_CELLS
    try:
        value = float(raw.strip().replace("_", ""))
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or value < 1 or value != int(value):
        msg = (f"environment variable {MAX_CELLS_ENV}={raw!r} is not a whole number of cells >= 1; "
               f"set it like {MAX_CELLS_ENV}=3000000 or unset it for the default {DEFAULT_MAX_CELLS:,}")
        raise InvalidInputError(msg)
    return int(value)
