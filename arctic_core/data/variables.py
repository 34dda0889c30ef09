"""The canonical names of the per-cell ice variables every stage after the readers uses (one definition)."""

from __future__ import annotations

THICK, AGE, CONC, SNOW, DRIFT_U, DRIFT_V = "thickness_m", "age_yr", "conc_frac", "snow_m", "drift_u_ms", "drift_v_ms"

#: Canonical variables in feature order: thickness (m), age (years), concentration (0..1), snow (m), drift (m/s).
CANONICAL: tuple[str, ...] = (THICK, AGE, CONC, SNOW, DRIFT_U, DRIFT_V)

#: Version of what the readers make of a file: part of the features cache key, so a reader change rebuilds it.
READER_VERSION = 2
