"""Array input checks shared by the POLARIS and vessel models (one definition of each message shape)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from arctic_core.errors import InvalidInputError


def float_array(value: npt.ArrayLike, name: str) -> np.ndarray:
    """``value`` as a float64 array, or an InvalidInputError naming ``name``."""
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        msg = f"{name} must be numbers (a scalar or an array of floats); got {value!r}: {exc}"
        raise InvalidInputError(msg) from exc


def reject_first(arr: np.ndarray, bad: np.ndarray, rule: str, hint: str = "", *, percent_hint: bool = False) -> None:
    """Raise if any element of ``bad`` is set: ``rule`` (NaN means no data), the first bad value and its index.

    ``hint`` is appended after that sentence; with ``percent_hint`` (a fraction input) a note that values
    above 1 look like percent follows when the largest value is above 1.
    """
    if not np.any(bad):
        return
    first = int(np.flatnonzero(bad.ravel())[0])
    msg = f"{rule} (NaN means no data); got {arr.ravel()[first]!r} at flat index {first}.{hint}"
    if percent_hint and np.nanmax(arr) > 1:
        msg += " Values above 1 look like percent: divide by 100."
    raise InvalidInputError(msg)


def ice_free_below(value: float, hint: str = "") -> float:
    """``value`` as a float if it is a fraction in (0, 1] (not a bool), else an InvalidInputError (plus ``hint``)."""
    if isinstance(value, bool) or not (isinstance(value, int | float) and 0 < value <= 1):
        msg = f"ice_free_below_frac must be a fraction in (0, 1]; got {value!r}.{hint}"
        raise InvalidInputError(msg)
    return float(value)
