"""Pareto-optimal rows of a sweep table over chosen criteria (worst_rio maximised, the others minimised)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from arctic_core.errors import InvalidInputError

FAILED = ("error", "no_route")
DEFAULT_CRITERIA = ("km", "hours", "worst_rio")
#: Criteria where more is better (POLARIS RIO: higher is safer).
MAXIMISE = frozenset({"worst_rio", "save_km", "save_days", "save_fuel_t", "save_co2_t"})
CRITERIA = ("km", "legs_km", "hours", "days", "fuel_t", "co2_t", "worst_rio", "objective", "cells", "save_km",
            "save_days", "save_fuel_t", "save_co2_t")


def parse_criteria(text: Sequence[str] | str | None) -> tuple[str, ...]:
    """Criteria from 'a,b,c' (or a sequence); the default is km, hours, worst_rio."""
    if text is None:
        return DEFAULT_CRITERIA
    names = [t.strip() for t in (text.split(",") if isinstance(text, str) else text) if t.strip()]
    bad = [n for n in names if n not in CRITERIA]
    if bad or not names:
        msg = f"unknown Pareto criteria {', '.join(bad) or '(none given)'}; choose from {', '.join(CRITERIA)}"
        raise InvalidInputError(msg)
    return tuple(dict.fromkeys(names))


def pareto_mask(values: np.ndarray) -> np.ndarray:
    """Rows of ``values`` (n, k), all minimised, that no other row dominates (<= in all, < in one)."""
    v = np.asarray(values, dtype=np.float64)
    n = len(v)
    keep = np.ones(n, dtype=bool)
    for i in range(n):
        if not keep[i]:
            continue
        dominated = np.all(v <= v[i], axis=1) & np.any(v < v[i], axis=1)
        if dominated.any():
            keep[i] = False
            continue
        worse = np.all(v[i] <= v, axis=1) & np.any(v[i] < v, axis=1)
        keep &= ~worse
    return keep


def pareto_column(table: Any, criteria: Sequence[str], notes: list[str]) -> tuple[list[bool], tuple[str, ...]]:
    """The `pareto` flag of every row and the criteria used.

    A criterion missing for every row (worst_rio without an ice class) is dropped with a note; a
    row missing a remaining criterion (a failed run) is never Pareto-optimal.
    """
    used = tuple(c for c in criteria if c in table and np.isfinite(table[c].to_numpy(dtype=float)).any())
    dropped = [c for c in criteria if c not in used]
    if dropped:
        notes.append(f"Pareto criteria without values dropped: {', '.join(dropped)} "
                     "(worst_rio needs an ice class or a named vessel)")
    flag = np.zeros(len(table), dtype=bool)
    if not used:
        return flag.tolist(), used
    sign = np.array([-1.0 if c in MAXIMISE else 1.0 for c in used])
    vals = table[list(used)].to_numpy(dtype=float) * sign
    ok = np.isfinite(vals).all(axis=1)
    if "status" in table:
        ok &= ~table["status"].isin(FAILED).to_numpy()
    idx = np.flatnonzero(ok)
    flag[idx[pareto_mask(vals[idx])]] = True
    return flag.tolist(), used
