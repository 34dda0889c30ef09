"""Built-in vessel profiles and loading a vessel by name or from a TOML profile file."""

from __future__ import annotations

import os
import tomllib
from pathlib import Path
from typing import Final

from arctic_core._paths import assets_dir
from arctic_core.errors import InvalidInputError
from arctic_core.voyage.vessel import Vessel

#: Folder of the sample vessel TOML files shipped with the package (``example.toml`` documents every key).
VESSEL_ASSETS_DIR: Final[Path] = assets_dir() / "vessels"


#: Fields set by the columns of :data:`_PROFILE_TABLE`, in order; None in a row = the :class:`Vessel` default.
_PROFILE_COLUMNS: Final[tuple[str, ...]] = (
    "name",
    "ice_class",
    "open_water_speed_kn",
    "design_max_thickness_m",
    "speed_at_max_thickness_kn",
    "max_conc_frac",
    "fuel_type",
    "hotel_fuel_t_per_day",
    "propulsion_fuel_t_per_day",
    "ice_fuel_factor",
    "ice_min_load_frac",
)

#: The built-in profiles, one row each (columns: :data:`_PROFILE_COLUMNS`; classes and fuels by name, as in a
#: TOML profile; descriptions in :data:`_DESCRIPTIONS`). Every number is an illustrative round figure, not
#: trial or class data.
_PROFILE_TABLE: Final[dict[str, tuple[str | float | None, ...]]] = {
    # key: name, class, v_ow kn, h_max m, v(h_max) kn, max conc, fuel, hotel t/d, propulsion t/d, k_ice, L_min
    "arc7-lng": ("Arc7 LNG carrier (Yamal LNG type)", "PC3", 19.5, 2.1, 2.0, None, "LNG", 12.0, 120.0, 2.0, 0.8),
    "ia-super-bulk": ("IA Super bulk carrier", "IA Super", 14.0, 0.8, 2.0, None, "HFO", 2.5, 30.0, 1.8, 0.5),
    "pc5-research": ("PC5 research vessel", "PC5", 15.0, 1.2, 3.0, None, "MGO", 6.0, 30.0, 2.0, 0.6),
    "open-water": ("Not ice-strengthened cargo ship", "none", 14.0, 0.1, 4.0, 0.3, "HFO", 2.0, 22.0, None, None),
}

_DESCRIPTIONS: Final[dict[str, str]] = {
    "arc7-lng": (
        "Illustrative. Russian Arc7 is commonly equated to PC3 (no official equivalence). "
        "~19.5 kn open water and ~2.1 m level ice at ~2 kn as publicised for the Yamal LNG carriers; "
        "fuel figures are round guesses for a ~45 MW LNG-fuelled ship."
    ),
    "ia-super-bulk": "Illustrative Finnish-Swedish IA Super bulk carrier; numbers are round guesses.",
    "pc5-research": "Illustrative PC5 research ship (~1.2 m level ice at ~3 kn); numbers are round guesses.",
    "open-water": "Illustrative open-water ship: only thin new ice in open drift; numbers are round guesses.",
}


def _builtin_profiles() -> dict[str, Vessel]:
    """The built-in profiles, built from :data:`_PROFILE_TABLE` and :data:`_DESCRIPTIONS`."""
    profiles = {}
    for key, row in _PROFILE_TABLE.items():
        fields = {col: value for col, value in zip(_PROFILE_COLUMNS, row, strict=True) if value is not None}
        profiles[key] = Vessel(**fields, description=_DESCRIPTIONS[key])
    return profiles


_BUILTINS: Final[dict[str, Vessel]] = _builtin_profiles()


def builtin_vessels() -> dict[str, Vessel]:
    """The built-in vessel profiles by name (a new dict; the profiles themselves are immutable).

    Returns
    -------
    dict of str to Vessel
        ``arc7-lng``, ``ia-super-bulk``, ``pc5-research`` and ``open-water``.
    """
    return dict(_BUILTINS)


def load_vessel(path_or_name: str | os.PathLike[str]) -> Vessel:
    """Load a vessel: a built-in profile name or a TOML file with the :class:`Vessel` fields as keys.

    The TOML file is flat (top-level ``key = value`` pairs); see ``assets/vessels/example.toml`` for
    every key, its unit and range.

    Parameters
    ----------
    path_or_name : str or os.PathLike
        A built-in name (case-insensitive, see :func:`builtin_vessels`) or the path of a TOML file.

    Returns
    -------
    Vessel

    Raises
    ------
    InvalidInputError
        If the name is neither built in nor an existing file, the file is not valid TOML, or a key
        is unknown, missing or out of range (the message names the file and the key).
    """
    if isinstance(path_or_name, str) and path_or_name.strip().lower() in _BUILTINS:
        return _BUILTINS[path_or_name.strip().lower()]
    if not isinstance(path_or_name, str | os.PathLike):
        msg = f"path_or_name must be a built-in vessel name or a TOML path; got {path_or_name!r}."
        raise InvalidInputError(msg)
    path = Path(path_or_name)
    names = ", ".join(_BUILTINS)
    if not path.is_file():
        msg = f"vessel {str(path_or_name)!r} is neither a built-in profile ({names}) nor an existing TOML file"
        msg += f" (looked for {path.resolve()})." if path.suffix else "."
        raise InvalidInputError(msg)
    try:
        with path.open("rb") as handle:
            data = tomllib.load(handle)
    except tomllib.TOMLDecodeError as exc:
        msg = f"{path}: not valid TOML: {exc}. See {VESSEL_ASSETS_DIR / 'example.toml'} for the format."
        raise InvalidInputError(msg) from exc
    except UnicodeDecodeError as exc:
        msg = f"{path}: not a UTF-8 text file ({exc}); a vessel file must be UTF-8 TOML."
        raise InvalidInputError(msg) from exc
    except OSError as exc:
        msg = f"{path}: cannot be read: {exc}"
        raise InvalidInputError(msg) from exc
    return Vessel.from_dict(data, source=str(path))
