"""Grid points to H3 cells: the feature array F[cell, variable, day] (SPEC.md stage 2).

Each grid point of the normalised :class:`~arctic_core.data.icedata.IceData` goes to the H3
cell containing it (``latlng_to_cell`` at the cells' resolution, only for points inside
the cells' bounding box); a cell's value is the NaN-aware mean of its points; a cell with
no valid point takes the value of the nearest valid grid point (great-circle nearest, by
a KD-tree on 3-D unit vectors). Missing variables are all-zero columns listed in
``missing``: their cost terms are off.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import itertools
import logging
from pathlib import Path
from typing import TYPE_CHECKING, Any

import h3
import h3.api.basic_int as h3i
import numpy as np
import numpy.typing as npt

from arctic_core._types import FloatArray, IntArray
from arctic_core.config import EARTH_RADIUS_KM
from arctic_core.data.variables import CANONICAL
from arctic_core.errors import DataError, InvalidInputError
from arctic_core.geo import to_xyz

if TYPE_CHECKING:
    from arctic_core.data.icedata import IceData

log = logging.getLogger(__name__)


#: A cell with no grid point of its own takes the nearest valid point's value only within this many
#: grid spacings of the product; farther cells are counted and flagged as ``no_data`` (see
#: :func:`map_features`). A NaN inside the product's grid is the product's land / no-data mask.
FILL_SPACINGS = 2.0


@dataclasses.dataclass(frozen=True, eq=False)
class CellFeatures:
    """F[cell, variable, day] for a set of H3 cells.

    ``values[i, k, t]`` is variable ``variables[k]`` (canonical name) of cell ``cells[i]``
    on ``dates[t]``, float64, never NaN. ``n_points_per_cell[i]`` counts the grid points
    that fall inside cell ``i``; ``filled_from_nearest`` counts cells that had at least one
    value taken from the nearest valid grid point; ``max_fill_km`` is the largest such
    distance.
    """

    cells: npt.NDArray[np.uint64]
    variables: tuple[str, ...]
    values: FloatArray
    dates: tuple[dt.date, ...]
    missing: frozenset[str]
    warnings: tuple[str, ...]
    n_points_per_cell: IntArray
    filled_from_nearest: int
    max_fill_km: float = 0.0
    no_data: npt.NDArray[np.bool_] | None = None  # cells with no valid point within the fill radius
    fill_radius_km: float = 0.0

    @property
    def n_no_data(self) -> int:
        """Number of cells flagged as having no valid data point within the fill radius."""
        return 0 if self.no_data is None else int(self.no_data.sum())

    def day(self, i: int = 0) -> dict[str, FloatArray]:
        """Canonical name -> ``[n_cells]`` values of day ``i`` (negative indices allowed)."""
        n = len(self.dates)
        if not isinstance(i, (int, np.integer)) or not -n <= int(i) < n:
            msg = f"day index {i!r} out of range: the features have {n} day(s) ({', '.join(map(str, self.dates))})"
            raise InvalidInputError(msg)
        return {name: self.values[:, k, int(i)] for k, name in enumerate(self.variables)}


def _cells_array(cells: npt.ArrayLike) -> tuple[npt.NDArray[np.uint64], int]:
    arr = np.asarray(cells)
    if arr.ndim != 1 or arr.size == 0:
        msg = f"`cells` must be a non-empty 1-D array of H3 ids, got shape {arr.shape}"
        raise InvalidInputError(msg)
    if arr.dtype.kind in "OUS":
        try:
            arr = np.array([h3.str_to_int(str(c)) for c in arr], dtype=np.uint64)
        except (ValueError, TypeError, h3.H3BaseException):
            msg = "`cells` holds strings that are not H3 cell ids"
            raise InvalidInputError(msg) from None
    arr = arr.astype(np.uint64, copy=False)
    res = h3i.get_resolution(int(arr[0]))
    sample = arr[:: max(1, arr.size // 1000)]
    if not all(h3i.is_valid_cell(int(c)) for c in sample):
        msg = "`cells` holds values that are not valid H3 cell ids"
        raise InvalidInputError(msg)
    if any(h3i.get_resolution(int(c)) != res for c in sample):
        msg = "`cells` mixes H3 resolutions; pass cells of one resolution"
        raise InvalidInputError(msg)
    return arr, res


def _lng_window(lng: FloatArray) -> tuple[float, float]:
    """(west, span): the shortest longitude arc holding every ``lng`` (handles +-180)."""
    s = np.sort(np.mod(lng, 360.0))
    gaps = np.diff(np.concatenate([s, [s[0] + 360.0]]))
    k = int(np.argmax(gaps))
    west = s[(k + 1) % s.size]
    span = 360.0 - float(gaps[k])
    return float(west), span


def map_features(ice: IceData, cells: npt.ArrayLike) -> CellFeatures:
    """Aggregate the grid points of ``ice`` into H3 ``cells`` (mean, nearest fill for empty cells).

    Parameters
    ----------
    ice
        Normalised sea-ice data (:func:`arctic_core.data.icedata.open_ice_dataset`).
    cells
        H3 cells of one resolution, ``uint64`` (or H3 strings).
    """
    cells_u, res = _cells_array(cells)
    n_cells = cells_u.size
    ds = ice.ds
    n_days = len(ice.dates)
    present = [v for v in CANONICAL if v in ds.data_vars and v not in ice.missing]
    lat_all = np.asarray(ds["lat"].values, dtype=np.float64).ravel()
    lng_all = np.asarray(ds["lng"].values, dtype=np.float64).ravel()

    # the cells' bounding box (centroids + one cell radius), unwrapped across +-180
    cent = np.fromiter(itertools.chain.from_iterable(map(h3i.cell_to_latlng, cells_u.tolist())),
                       dtype=np.float64, count=2 * n_cells).reshape(n_cells, 2)
    margin = 2.0 * h3.average_hexagon_edge_length(res, unit="km") / 111.0 + 0.01
    lat_lo, lat_hi = cent[:, 0].min() - margin, cent[:, 0].max() + margin
    west, span = _lng_window(cent[:, 1])
    cos_max = np.cos(np.radians(min(89.0, max(abs(lat_lo), abs(lat_hi)))))
    lng_margin = min(180.0, margin / max(cos_max, 1e-3))
    if lat_hi >= 89.0 or span + 2 * lng_margin >= 360.0:
        lng_ok = np.ones(lng_all.shape, dtype=bool)
    else:
        lng_ok = np.mod(lng_all - (west - lng_margin), 360.0) <= span + 2 * lng_margin
    coord_ok = np.isfinite(lat_all) & np.isfinite(lng_all)
    near = np.flatnonzero(lng_ok & (lat_all >= lat_lo) & (lat_all <= lat_hi) & coord_ok)

    # grid point -> cell (h3 has no vectorised call: one tight comprehension)
    pt_cells = np.fromiter(map(h3i.latlng_to_cell, lat_all[near].tolist(), lng_all[near].tolist(),
                               itertools.repeat(res, near.size)), dtype=np.uint64, count=near.size)
    order = np.argsort(cells_u, kind="stable")
    sorted_cells = cells_u[order]
    pos = np.searchsorted(sorted_cells, pt_cells)
    pos = np.minimum(pos, n_cells - 1)
    hit = sorted_cells[pos] == pt_cells
    pt_idx = order[pos[hit]]  # cell index of each point that falls in a cell
    pts = near[hit]
    n_points = np.bincount(pt_idx, minlength=n_cells).astype(np.int64)

    values = np.zeros((n_cells, len(CANONICAL), n_days), dtype=np.float64)
    need_fill = np.zeros(n_cells, dtype=bool)
    warns = list(ice.warnings)
    if near.size and not hit.any():
        warns.append("no grid point of the data falls inside the cells: every value is the nearest grid point's")
    elif not near.size:
        warns.append("the data do not cover the cells' area: every value is the nearest grid point's")
    fill_jobs: list[tuple[int, int, npt.NDArray[np.bool_], FloatArray]] = []  # (k, t, cells to fill, day grid)
    for name in present:
        k = CANONICAL.index(name)
        arr = np.asarray(ds[name].values, dtype=np.float64).reshape(n_days, -1)
        for t in range(n_days):
            v = arr[t, pts]
            ok = np.isfinite(v)
            sums = np.bincount(pt_idx[ok], weights=v[ok], minlength=n_cells)
            cnt = np.bincount(pt_idx[ok], minlength=n_cells)
            with np.errstate(invalid="ignore", divide="ignore"):
                values[:, k, t] = np.where(cnt > 0, sums / np.maximum(cnt, 1), np.nan)
            empty = cnt == 0
            if empty.any():
                need_fill |= empty
                fill_jobs.append((k, t, empty, arr[t]))

    fill_km = np.zeros(n_cells, dtype=np.float64)
    radius_km = FILL_SPACINGS * grid_spacing_km(lat_all[near] if near.size else lat_all,
                                                 lng_all[near] if near.size else lng_all)
    if fill_jobs:
        fill_km = _fill_nearest(values, fill_jobs, cent, lat_all, lng_all, near, coord_ok)
        log.debug("filled %d cells from nearest points (max %.1f km)", need_fill.sum(), fill_km.max())
    no_data = fill_km > radius_km
    if no_data.any():
        warns.append(
            f"{int(no_data.sum()):,} sea cells have no valid data point within {radius_km:.0f} km "
            f"({FILL_SPACINGS:g} grid spacings; NaN in the product is its land/no-data mask): they take the "
            f"nearest valid value, up to {fill_km.max():.0f} km away (flagged no_data in `grid --features`)"
        )
    return CellFeatures(cells=cells_u, variables=CANONICAL, values=values, dates=tuple(ice.dates),
                        missing=frozenset(ice.missing), warnings=tuple(warns), n_points_per_cell=n_points,
                        filled_from_nearest=int(need_fill.sum()), max_fill_km=float(fill_km.max(initial=0.0)),
                        no_data=no_data, fill_radius_km=float(radius_km))


def grid_spacing_km(lat: FloatArray, lng: FloatArray, *, sample: int = 2000) -> float:
    """Typical spacing (km) of a product's grid: the median distance from a point to its nearest other point.

    Zero when there are fewer than two points. Computed on an evenly strided sample of the points
    (a regular or curvilinear grid has one spacing locally; the median is robust to the pole rows).
    """
    from scipy.spatial import cKDTree

    ok = np.isfinite(lat) & np.isfinite(lng)
    la, lo = lat[ok], lng[ok]
    if la.size < 2:  # no spacing to speak of: every fill from another point counts as far
        return 0.0
    xyz = to_xyz(la, lo)
    tree = cKDTree(xyz)
    probe = xyz[:: max(1, la.size // sample)]
    dist, _ = tree.query(probe, k=2)
    chord = float(np.median(dist[:, 1]))
    return 2.0 * EARTH_RADIUS_KM * float(np.arcsin(min(1.0, chord / 2.0)))


def _fill_nearest(values: FloatArray, jobs: list[tuple[int, int, npt.NDArray[np.bool_], FloatArray]],
                  cent: FloatArray, lat_all: FloatArray, lng_all: FloatArray, near: IntArray,
                  coord_ok: npt.NDArray[np.bool_]) -> FloatArray:
    """Fill ``values[empty, k, t]`` from the nearest valid grid point; return each cell's largest fill distance (km).

    One KD-tree per distinct validity mask (usually one: the land mask). Candidates are the
    points near the cells; if none of those is valid, every point of the grid.
    """
    from scipy.spatial import cKDTree

    trees: dict[bytes, tuple[Any, IntArray]] = {}
    answers: dict[tuple[bytes, bytes], IntArray] = {}
    chord = np.zeros(len(cent), dtype=np.float64)
    for k, t, empty, grid in jobs:
        for cand in (near, None):
            idx = np.flatnonzero(coord_ok) if cand is None else cand
            valid = idx[np.isfinite(grid[idx])]
            if valid.size:
                break
        else:
            msg = f"no valid grid point at all for variable {CANONICAL[k]!r} on day {t}: cannot fill empty cells"
            raise DataError(msg)
        key = (b"all" if cand is None else b"near") + np.packbits(np.isfinite(grid[idx])).tobytes()
        if key not in trees:
            trees[key] = (cKDTree(to_xyz(lat_all[valid], lng_all[valid])), valid)
        qkey = (key, np.packbits(empty).tobytes())
        if qkey not in answers:  # same validity and same empty cells: one query serves every variable/day
            tree, valid_idx = trees[key]
            dist, j = tree.query(to_xyz(cent[empty, 0], cent[empty, 1]))
            answers[qkey] = valid_idx[j]
            chord[empty] = np.maximum(chord[empty], dist)
        values[empty, k, t] = grid[answers[qkey]]
    return 2.0 * EARTH_RADIUS_KM * np.arcsin(np.minimum(1.0, chord / 2.0))


# ----------------------------------------------------------------------------- on-disk cache
#: Bump when map_features changes what it computes, so stale cached features are not reused.
FEATURES_CACHE_VERSION = 2


def save_features(F: CellFeatures, path: str | Path) -> Path:
    """Write features to a compressed .npz (values, cells, counts) with its metadata as JSON inside.

    Atomic: a uniquely named temporary file in the same folder, then ``os.replace`` (two processes
    building the same cache never share a temporary file; an existing file is never half-written).
    """
    import json

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    meta = {
        "version": FEATURES_CACHE_VERSION,
        "variables": list(F.variables),
        "dates": [d.isoformat() for d in F.dates],
        "missing": sorted(F.missing),
        "warnings": list(F.warnings),
        "filled_from_nearest": int(F.filled_from_nearest),
        "max_fill_km": float(F.max_fill_km),
        "fill_radius_km": float(F.fill_radius_km),
    }
    no_data = np.zeros(len(F.cells), dtype=bool) if F.no_data is None else F.no_data
    from arctic_core._paths import write_npz  # a unique temporary file, then os.replace

    return write_npz(p, cells=F.cells, values=F.values, n_points_per_cell=F.n_points_per_cell,
                     no_data=no_data, meta=np.array(json.dumps(meta)))


def load_features(path: str | Path, cells: npt.ArrayLike) -> CellFeatures | None:
    """Features saved by :func:`save_features` for exactly these ``cells``; None if absent or stale."""
    import json

    p = Path(path)
    if not p.is_file():
        return None
    try:
        with np.load(p, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            if meta.get("version") != FEATURES_CACHE_VERSION or not np.array_equal(z["cells"], cells):
                return None
            return CellFeatures(
                cells=z["cells"].astype(np.uint64),
                variables=tuple(meta["variables"]),
                values=z["values"].astype(np.float64),
                dates=tuple(dt.date.fromisoformat(d) for d in meta["dates"]),
                missing=frozenset(meta["missing"]),
                warnings=tuple(meta["warnings"]),
                n_points_per_cell=z["n_points_per_cell"].astype(np.int64),
                filled_from_nearest=int(meta["filled_from_nearest"]),
                max_fill_km=float(meta["max_fill_km"]),
                no_data=z["no_data"].astype(bool),
                fill_radius_km=float(meta["fill_radius_km"]),
            )
    except (OSError, ValueError, KeyError):  # a damaged cache file is recomputed, never fatal
        log.warning("ignoring unreadable features cache %s", p)
        return None
