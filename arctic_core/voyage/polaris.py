"""POLARIS (IMO MSC.1/Circ.1519) per cell: ice types, risk index values, RIO, operating levels, speed limits."""

from __future__ import annotations

import dataclasses
from typing import Any, TypedDict, Unpack

import numpy as np
import numpy.typing as npt

from arctic_core.errors import InvalidInputError
from arctic_core.voyage._checks import float_array, ice_free_below, reject_first
from arctic_core.voyage.ice_classes import (
    ELEVATED_RISK_SPEED_LIMIT_KN,
    FIRST_YEAR_EDGES_M,
    HEAVY_MULTI_YEAR_MIN_M,
    ICE_FREE_CONC_FRAC,
    ICE_TYPE_NO_DATA,
    MULTI_YEAR_MIN_AGE_YR,
    RIO_ELEVATED_FLOOR,
    RIV_TABLE,
    RIV_TABLE_COLUMNS,
    RIV_TABLE_ROWS,
    SECOND_YEAR_MIN_AGE_YR,
    IceClass,
    IceType,
    OperatingLevel,
)

__all__ = [
    "ELEVATED_RISK_SPEED_LIMIT_KN",
    "ICE_FREE_CONC_FRAC",
    "ICE_TYPE_NO_DATA",
    "RIV_TABLE",
    "RIV_TABLE_COLUMNS",
    "RIV_TABLE_ROWS",
    "IceClass",
    "IceType",
    "OperatingLevel",
    "PolarisCells",
    "assess_cells",
    "ice_covered_thickness_m",
    "ice_type",
    "operating_level",
    "rio",
    "risk_values",
    "speed_limit_kn",
]


def _check_non_negative(arr: np.ndarray, name: str, unit: str) -> None:
    hint = f" Clip small negative interpolation artefacts with np.clip({name}, 0, None)."
    reject_first(arr, arr < 0, f"{name} must be >= 0 {unit}", hint)


def _check_conc(conc: np.ndarray) -> None:
    reject_first(conc, (conc < 0) | (conc > 1), "conc_frac must be a fraction in [0, 1]", percent_hint=True)


def _check_ice_free_below(value: float) -> float:
    return ice_free_below(value, f" The default is {ICE_FREE_CONC_FRAC}.")


class _Options(TypedDict, total=False):
    """Keyword options of :func:`rio` and :func:`assess_cells` (documented, with defaults, in :func:`rio`)."""

    thickness_is_cell_mean: bool
    round_tenths: bool
    ice_free_below_frac: float


def ice_type(thickness_m: npt.ArrayLike, age_yr: npt.ArrayLike | None = None) -> np.ndarray:
    """Classify ice-covered thickness (and optional age) into POLARIS ice types.

    First-year types come from the thickness alone, with half-open WMO intervals: new < 0.10 m,
    grey [0.10, 0.15), grey-white [0.15, 0.30), thin FY 1st stage [0.30, 0.50), 2nd stage [0.50, 0.70),
    medium FY < 1 m [0.70, 1.00), medium FY [1.00, 1.20), thick FY >= 1.20 m. Old ice needs the age:
    age >= 1 yr is second-year, age >= 2 yr multi-year (light below 2.5 m, heavy from 2.5 m). The type
    is the more severe of the thickness and age types, so thin ice flagged as old counts as old.

    Without age (``age_yr`` None, or NaN in a cell) the type is from thickness only and is at most
    thick first-year ice: thick old ice is then under-rated, which matters for PC4 and weaker ships.

    Parameters
    ----------
    thickness_m : array_like
        Ice-covered (floe) thickness, m, >= 0. Zero means no ice; NaN means no data.
    age_yr : array_like or None
        Ice age, years, >= 0, broadcastable with ``thickness_m``; None or NaN means unknown.

    Returns
    -------
    numpy.ndarray of int8
        :class:`IceType` codes, shape of the broadcast inputs; :data:`ICE_TYPE_NO_DATA` (-1) where the
        thickness is NaN.

    Raises
    ------
    InvalidInputError
        If a thickness or an age is negative or not numeric.
    """
    h = float_array(thickness_m, "thickness_m")
    _check_non_negative(h, "thickness_m", "m")
    types = 1 + np.searchsorted(FIRST_YEAR_EDGES_M, h, side="right")
    if age_yr is not None:
        age = float_array(age_yr, "age_yr")
        _check_non_negative(age, "age_yr", "years")
        h, age = np.broadcast_arrays(h, age)
        types = np.broadcast_to(types, h.shape)
        old_type = np.where(
            age >= MULTI_YEAR_MIN_AGE_YR,
            np.where(h >= HEAVY_MULTI_YEAR_MIN_M, IceType.HEAVY_MULTI_YEAR, IceType.LIGHT_MULTI_YEAR),
            np.where(age >= SECOND_YEAR_MIN_AGE_YR, IceType.SECOND_YEAR, IceType.ICE_FREE),
        )
        types = np.maximum(types, old_type)
    types = np.where(h > 0, types, IceType.ICE_FREE)
    types = np.where(np.isnan(h), ICE_TYPE_NO_DATA, types)
    return types.astype(np.int8)


def risk_values(ice_class: IceClass | str, types: npt.ArrayLike) -> np.ndarray:
    """Look up the POLARIS risk index value of each ice type for one ship class.

    Parameters
    ----------
    ice_class : IceClass or str
        The ship's class (see :meth:`IceClass.parse`).
    types : array_like of int
        :class:`IceType` codes 0..11.

    Returns
    -------
    numpy.ndarray of int8
        RIVs from :data:`RIV_TABLE`, same shape as ``types``.

    Raises
    ------
    InvalidInputError
        If a code is outside 0..11 (mask :data:`ICE_TYPE_NO_DATA` first: it has no risk value).
    """
    cls = IceClass.parse(ice_class)
    codes = np.asarray(types)
    if codes.dtype.kind not in "iub" and not (codes.dtype.kind == "f" and np.all(codes == np.round(codes))):
        msg = f"types must be integer IceType codes 0..{len(IceType) - 1}; got dtype {codes.dtype} ({types!r})."
        raise InvalidInputError(msg)
    codes = codes.astype(np.int64)
    bad = (codes < 0) | (codes >= len(IceType))
    if np.any(bad):
        first = int(np.flatnonzero(bad.ravel())[0])
        msg = (
            f"types must be IceType codes 0..{len(IceType) - 1}; got {codes.ravel()[first]} at flat index {first}. "
            f"ICE_TYPE_NO_DATA ({ICE_TYPE_NO_DATA}) marks unknown thickness and has no risk value: mask it first."
        )
        raise InvalidInputError(msg)
    return RIV_TABLE[cls.row][codes]


def ice_covered_thickness_m(
    thickness_m: npt.ArrayLike, conc_frac: npt.ArrayLike, *, ice_free_below_frac: float = ICE_FREE_CONC_FRAC
) -> np.ndarray:
    """Convert grid-cell mean ice thickness to the thickness of the ice-covered part, h / c.

    CMEMS ``sithick`` (and most model output) is the ice volume per unit area of the whole grid cell,
    so the floes themselves are h / c thick. Cells with c below ``ice_free_below_frac`` are open water
    and get 0 m, which also keeps h / c from blowing up.

    Parameters
    ----------
    thickness_m : array_like
        Grid-cell mean thickness, m, >= 0 (NaN = no data).
    conc_frac : array_like
        Ice concentration, fraction 0..1 (NaN = no data).
    ice_free_below_frac : float
        Concentration below which a cell is open water.

    Returns
    -------
    numpy.ndarray of float64
        Ice-covered thickness, m, broadcast shape; NaN where either input is NaN and the cell has ice.

    Raises
    ------
    InvalidInputError
        If a thickness is negative or a concentration is outside [0, 1].
    """
    h = float_array(thickness_m, "thickness_m")
    c = float_array(conc_frac, "conc_frac")
    _check_non_negative(h, "thickness_m", "m")
    _check_conc(c)
    floor = _check_ice_free_below(ice_free_below_frac)
    h, c = np.broadcast_arrays(h, c)
    has_ice = c >= floor
    out = np.divide(h, c, out=np.zeros(h.shape), where=has_ice)
    return np.where(np.isnan(c), np.nan, out)


@dataclasses.dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class _Classified:
    """Intermediate per-cell result shared by :func:`rio` and :func:`assess_cells`."""

    types: np.ndarray
    rio: np.ndarray


def _classify(
    conc_frac: npt.ArrayLike,
    thickness_m: npt.ArrayLike,
    age_yr: npt.ArrayLike | None,
    ice_class: IceClass | str,
    *,
    thickness_is_cell_mean: bool = True,
    round_tenths: bool = False,
    ice_free_below_frac: float = ICE_FREE_CONC_FRAC,
) -> _Classified:
    cls = IceClass.parse(ice_class)
    c = float_array(conc_frac, "conc_frac")
    h = float_array(thickness_m, "thickness_m")
    _check_conc(c)
    _check_non_negative(h, "thickness_m", "m")
    floor = _check_ice_free_below(ice_free_below_frac)
    c, h = np.broadcast_arrays(c, h)
    ice_free = c < floor  # NaN concentration is not ice free: it stays NaN below
    if thickness_is_cell_mean:
        h_ice = np.divide(h, c, out=np.zeros(h.shape), where=~ice_free & ~np.isnan(c))
    else:
        h_ice = h
    h_ice = np.where(ice_free, 0.0, h_ice)  # open water: thickness (even NaN) is irrelevant
    types = ice_type(h_ice, age_yr)
    c, types = np.broadcast_arrays(c, types)
    types = np.where(np.isnan(c), ICE_TYPE_NO_DATA, types)
    c_used = np.where(ice_free, 0.0, c)
    tenths = np.floor(c_used * 10.0 + 0.5) if round_tenths else c_used * 10.0
    row = RIV_TABLE[cls.row].astype(np.float64)
    riv = row[np.clip(types, 0, None)]
    # (10 - C) * RIV_IF + C * RIV written as 10 * RIV_IF + C * (RIV - RIV_IF): exact 30 when RIV == RIV_IF
    out = 10.0 * row[IceType.ICE_FREE] + tenths * (riv - row[IceType.ICE_FREE])
    out = np.where(np.isnan(c) | (types == ICE_TYPE_NO_DATA), np.nan, out)
    return _Classified(types=types.astype(np.int8), rio=out)


def rio(
    conc_frac: npt.ArrayLike,
    thickness_m: npt.ArrayLike,
    age_yr: npt.ArrayLike | None,
    ice_class: IceClass | str,
    **options: Unpack[_Options],
) -> np.ndarray:
    """Risk Index Outcome of each cell for one ship class, single-category ice.

    POLARIS defines RIO = sum_i C_i * RIV_i with C_i the concentration of ice type i in tenths,
    open water included, so the C_i sum to 10. A gridded product gives one ice category per cell,
    hence RIO = (10 - C) * RIV_ice_free + C * RIV_type(h, age) with C = 10 * conc. The range is
    -80 .. +30.

    Modelling choices: concentration is used unrounded (C = 10 c) by default, which keeps RIO
    continuous for routing; ``round_tenths=True`` rounds C half-up to whole tenths as an ice chart
    would. Cells with c < ``ice_free_below_frac`` are open water (RIO 30 whatever the thickness).
    With ``thickness_is_cell_mean`` (default, right for CMEMS ``sithick``) the type is classified
    from the ice-covered thickness h / c, computed from the unrounded concentration.

    Parameters
    ----------
    conc_frac : array_like
        Ice concentration, fraction 0..1; NaN = no data.
    thickness_m : array_like
        Ice thickness, m (cell mean or ice-covered, see ``thickness_is_cell_mean``); NaN = no data.
    age_yr : array_like or None
        Ice age, years; None / NaN = unknown (thickness-only typing, see :func:`ice_type`).
    ice_class : IceClass or str
        The ship's class.
    thickness_is_cell_mean : bool, keyword only, default True
        True if ``thickness_m`` is the grid-cell mean (volume per cell area); False if it is the floe
        thickness already.
    round_tenths : bool, keyword only, default False
        Round the concentration to whole tenths before weighting.
    ice_free_below_frac : float, keyword only, default :data:`ICE_FREE_CONC_FRAC`
        Concentration below which a cell is open water, in (0, 1].

    Returns
    -------
    numpy.ndarray of float64
        RIO per cell, broadcast shape; NaN where the concentration is NaN, or the cell has ice of
        unknown (NaN) thickness.

    Raises
    ------
    InvalidInputError
        For an unknown class, a concentration outside [0, 1], a negative thickness or age.
    """
    return _classify(conc_frac, thickness_m, age_yr, ice_class, **options).rio


def operating_level(rio_values: npt.ArrayLike, ice_class: IceClass | str) -> np.ndarray:
    """POLARIS operation level of each cell from its RIO.

    RIO criteria of MSC.1/Circ.1519: Polar Classes PC1-PC7 operate normally at RIO >= 0, at elevated
    risk for -10 <= RIO < 0 and are subject to special consideration below -10. Ships below PC7
    (IA Super, IA, IB, IC, not ice-strengthened) have no elevated level: RIO < 0 is special
    consideration. A NaN RIO (unknown ice) is reported as special consideration, the safe side.

    Parameters
    ----------
    rio_values : array_like
        RIO per cell (see :func:`rio`).
    ice_class : IceClass or str
        The ship's class.

    Returns
    -------
    numpy.ndarray of int8
        :class:`OperatingLevel` codes, shape of ``rio_values``.
    """
    cls = IceClass.parse(ice_class)
    r = float_array(rio_values, "rio_values")
    elevated = OperatingLevel.ELEVATED if cls.is_polar else OperatingLevel.SPECIAL
    level = np.where(
        r >= 0, OperatingLevel.NORMAL, np.where(r >= RIO_ELEVATED_FLOOR, elevated, OperatingLevel.SPECIAL)
    )
    return level.astype(np.int8)


def speed_limit_kn(ice_class: IceClass | str, level: npt.ArrayLike) -> np.ndarray:
    """POLARIS speed limit of each cell from its operation level.

    Normal operation has no POLARIS limit (``inf``). Elevated risk gets the circular's recommended
    limit (PC1 11 kn, PC2 8 kn, PC3-PC5 5 kn, PC6-PC7 3 kn). Special consideration is not a speed but
    a decision that needs more than the ice chart; this product treats it as closed and returns 0 kn,
    so ``min(ship speed, limit)`` makes the cell impassable.

    Parameters
    ----------
    ice_class : IceClass or str
        The ship's class.
    level : array_like of int
        :class:`OperatingLevel` codes (see :func:`operating_level`).

    Returns
    -------
    numpy.ndarray of float64
        Speed limit, knots, shape of ``level``.

    Raises
    ------
    InvalidInputError
        If a level is not 0, 1 or 2.
    """
    cls = IceClass.parse(ice_class)
    lv = np.asarray(level)
    valid = np.isin(lv, [int(v) for v in OperatingLevel])
    if not np.all(valid):
        first = int(np.flatnonzero(~valid.ravel())[0])
        allowed = ", ".join(f"{int(v)} ({v.name})" for v in OperatingLevel)
        msg = f"level must hold OperatingLevel codes {allowed}; got {lv.ravel()[first]!r} at flat index {first}."
        raise InvalidInputError(msg)
    limit = ELEVATED_RISK_SPEED_LIMIT_KN[cls]
    return np.where(lv == OperatingLevel.NORMAL, np.inf, np.where(lv == OperatingLevel.ELEVATED, limit, 0.0))


@dataclasses.dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class PolarisCells:
    """POLARIS assessment of a set of cells for one ship class (arrays are read-only, same shape).

    ``eq=False``: equality of array fields is element-wise, so instances compare by identity.

    Attributes
    ----------
    ice_class : IceClass
        The class assessed.
    ice_type : numpy.ndarray of int8
        :class:`IceType` of the ice in each cell (``ICE_TYPE_NO_DATA`` where unknown).
    rio : numpy.ndarray of float64
        Risk Index Outcome (NaN where unknown).
    level : numpy.ndarray of int8
        :class:`OperatingLevel` (unknown cells are ``SPECIAL``).
    speed_limit_kn : numpy.ndarray of float64
        POLARIS speed limit, knots: ``inf`` = none, 0 = closed.
    """

    ice_class: IceClass
    ice_type: np.ndarray
    rio: np.ndarray
    level: np.ndarray
    speed_limit_kn: np.ndarray

    def __post_init__(self) -> None:
        if not isinstance(self.ice_class, IceClass):
            msg = f"ice_class must be an IceClass; got {self.ice_class!r}. Use IceClass.parse(text)."
            raise InvalidInputError(msg)
        shapes = {name: np.shape(getattr(self, name)) for name in ("ice_type", "rio", "level", "speed_limit_kn")}
        if len(set(shapes.values())) != 1:
            msg = f"PolarisCells arrays must share one shape; got {shapes}."
            raise InvalidInputError(msg)
        for name in shapes:
            arr = np.array(getattr(self, name), copy=True)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def closed(self) -> np.ndarray:
        """Boolean mask of cells subject to special consideration (treated as impassable)."""
        return self.level == OperatingLevel.SPECIAL

    @property
    def worst_rio(self) -> float:
        """Lowest known RIO over the cells (NaN if none is known)."""
        finite = self.rio[~np.isnan(self.rio)]
        return float(finite.min()) if finite.size else float("nan")

    @property
    def worst_level(self) -> OperatingLevel:
        """Most severe operation level over the cells (NORMAL for an empty set)."""
        return OperatingLevel(int(self.level.max())) if self.level.size else OperatingLevel.NORMAL

    def level_counts(self) -> dict[str, int]:
        """Number of cells at each operation level, keyed by level name (NORMAL, ELEVATED, SPECIAL)."""
        counts = np.bincount(self.level.ravel().astype(np.int64), minlength=len(OperatingLevel))
        return {lv.name: int(counts[lv]) for lv in OperatingLevel}

    def summary(self) -> dict[str, Any]:
        """JSON-able summary: class, cell count, worst RIO and level, cells per level."""
        worst = self.worst_rio
        return {
            "ice_class": self.ice_class.value,
            "n_cells": int(self.rio.size),
            "worst_rio": None if np.isnan(worst) else worst,
            "worst_level": self.worst_level.name,
            "level_counts": self.level_counts(),
        }


def assess_cells(
    conc_frac: npt.ArrayLike,
    thickness_m: npt.ArrayLike,
    age_yr: npt.ArrayLike | None,
    ice_class: IceClass | str,
    **options: Unpack[_Options],
) -> PolarisCells:
    """Full POLARIS assessment of each cell: ice type, RIO, operation level and speed limit.

    Parameters are those of :func:`rio`.

    Returns
    -------
    PolarisCells
    """
    cls = IceClass.parse(ice_class)
    classified = _classify(conc_frac, thickness_m, age_yr, cls, **options)
    level = operating_level(classified.rio, cls)
    return PolarisCells(
        ice_class=cls,
        ice_type=classified.types,
        rio=classified.rio,
        level=level,
        speed_limit_kn=speed_limit_kn(cls, level),
    )
