"""H3 sea cells of an AOI: the AOI's cells minus land-touching cells, cached, and the shipped preset sets.

Lookup order of :func:`sea_cells`: the shipped preset file ``assets/sea_cells/{preset}_r{res}.npz``
(if the AOI is a preset and the file matches its geometry key and the land version), then
the user cache (:func:`arctic_core._paths.cache_dir`), then a computation from the land
pieces. A newcomer routing on a preset therefore never loads the landmask.
"""

from __future__ import annotations

import contextlib
import contextvars
import itertools
import logging
import math
import time
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

import h3
import h3.api.numpy_int as h3n
import numpy as np
import numpy.typing as npt
import shapely

from arctic_core import config
from arctic_core._paths import assets_dir, cache_dir, write_npz
from arctic_core.errors import InvalidInputError
from arctic_core.grid import aoi as aoi_mod
from arctic_core.grid import land
from arctic_core.grid.aoi import AOI, PRESETS, get_preset, split_at_antimeridian
from arctic_core.grid.land import LAND_VERSION, CellArray

logger = logging.getLogger(__name__)

#: Supported H3 resolutions (res 5 is the paper's, ~253 km² a cell).
MIN_RES, MAX_RES = 3, 7
#: Resolutions of the shipped preset sets.
ASSET_RES = (5, 6)
_FORMAT = 1


#: A progress callback: ``progress(fraction 0..1 of the current stage, what is being done)``.
Progress = Callable[[float, str], None]

_PROGRESS: contextvars.ContextVar[Progress | None] = contextvars.ContextVar("arctic_core_progress", default=None)


@contextlib.contextmanager
def progress_scope(progress: Progress | None) -> Iterator[None]:
    """Make ``progress`` the callback of every long build started inside the block (CLI, dashboard).

    The long functions (:func:`sea_cells`, :func:`aoi_cells`, the land and graph stages of the
    pipeline) take ``progress=`` explicitly too; an explicit callback wins over the scope's.
    """
    token = _PROGRESS.set(progress)
    try:
        yield
    finally:
        _PROGRESS.reset(token)


def report(progress: Progress | None, fraction: float, message: str) -> None:
    """Call ``progress`` (else the scope's callback, else nothing) with ``fraction`` clipped to 0..1."""
    fn = progress if progress is not None else _PROGRESS.get()
    if fn is not None:
        fn(min(1.0, max(0.0, float(fraction))), message)


def current_progress(progress: Progress | None = None) -> Progress | None:
    """``progress`` if given, else the callback of the enclosing :func:`progress_scope` (or None)."""
    return progress if progress is not None else _PROGRESS.get()


def _check_res(res: Any) -> int:
    if isinstance(res, bool) or not isinstance(res, int | np.integer) or not MIN_RES <= res <= MAX_RES:
        msg = f"`res` must be an H3 resolution from {MIN_RES} to {MAX_RES} (the paper uses 5), got {res!r}"
        raise InvalidInputError(msg)
    return int(res)


# ---------------------------------------------------------------------------------------------
# conversions


def cells_to_str(cells: npt.ArrayLike) -> list[str]:
    """uint64 cell ids to H3 strings (the form used in JSON, GeoJSON and the UI)."""
    return [h3.int_to_str(int(c)) for c in np.asarray(cells, dtype=np.uint64).ravel()]


def cells_from_str(cells: Iterable[str]) -> CellArray:
    """H3 strings to a uint64 array (order kept); an invalid id raises InvalidInputError."""
    out = []
    for c in cells:
        if not (isinstance(c, str) and h3.is_valid_cell(c)):
            msg = f"{c!r} is not a valid H3 cell id"
            raise InvalidInputError(msg)
        out.append(h3.str_to_int(c))
    return np.asarray(out, dtype=np.uint64)


def cell_centroids(cells: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """(lat, lng) arrays of cell centres, lng in [-180, 180)."""
    ids = np.asarray(cells, dtype=np.uint64).ravel()
    ll = np.array([h3n.cell_to_latlng(c) for c in ids.tolist()], dtype=np.float64).reshape(-1, 2)
    lng = (ll[:, 1] + 180.0) % 360.0 - 180.0
    return ll[:, 0], lng


# ---------------------------------------------------------------------------------------------
# AOI cells and sea cells


def estimate_cell_count(aoi: AOI, res: int) -> int:
    """Cells of ``aoi`` at ``res`` estimated before any grid work: its area / h3's average cell area.

    Arctic cells are larger than the global average, so this overestimates by ~15 % there
    (the presets hold 0.85-0.88 of the estimate).
    """
    res = _check_res(res)
    return math.ceil(aoi.area_km2 / h3.average_hexagon_area(res, unit="km^2"))


def check_cell_budget(aoi: AOI, res: int, max_cells: int | None = None) -> int:
    """The estimated cell count of ``aoi`` at ``res``; InvalidInputError when it is above the limit.

    The limit is ``max_cells``, else :func:`arctic_core.config.max_cells` (default
    :data:`~arctic_core.config.DEFAULT_MAX_CELLS`, environment ``ARCTIC_ROUTE_MAX_CELLS``).
    """
    res = _check_res(res)
    limit = config.max_cells() if max_cells is None else int(max_cells)
    n = estimate_cell_count(aoi, res)
    if n > limit:
        coarser = [r for r in range(res - 1, MIN_RES - 1, -1) if estimate_cell_count(aoi, r) <= limit]
        fixes = [f"use --res {coarser[0]} (~{estimate_cell_count(aoi, coarser[0]):,} cells)"] if coarser else []
        fixes += ["draw a smaller AOI", f"raise the limit with {config.MAX_CELLS_ENV}=N"]
        msg = (f"AOI {aoi.name!r} at res {res} would hold ~{n:,} H3 cells ({aoi.area_km2:,.0f} km², "
               f"{aoi.lng_span_deg:.0f}° of longitude), above the limit of {limit:,} cells; "
               f"{', '.join(fixes[:-1])} or {fixes[-1]}")
        raise InvalidInputError(msg)
    return n


#: Polygon parts wider than this (degrees of longitude) are filled in strips: h3 reads an edge
#: or a bounding box wider than 180° as crossing the antimeridian.
_STRIP_MAX_DEG = 150.0
#: Parts whose estimated cell count is above this are filled in strips too, to report progress.
_STRIP_MIN_CELLS = 150_000
#: Target estimated cells per strip of a large part.
_STRIP_CELLS = 100_000


def _fill_pieces(part: shapely.Geometry, res: int) -> list[shapely.Geometry]:
    """``part`` as is, or cut into longitude strips (wide or large parts, see :data:`_STRIP_MAX_DEG`)."""
    x0, _, x1, _ = shapely.bounds(part)
    n_cells = aoi_mod.polygon_area_km2(part) / h3.average_hexagon_area(res, unit="km^2")
    n = max(math.ceil((x1 - x0) / _STRIP_MAX_DEG), math.ceil(n_cells / _STRIP_CELLS) if n_cells > _STRIP_MIN_CELLS
            else 1)
    if n <= 1:
        return [part]
    edges = np.linspace(x0, x1, n + 1)
    strips = [aoi_mod.polygonal_part(shapely.intersection(part, shapely.box(a, -90.0, b, 90.0)))
              for a, b in itertools.pairwise(edges)]
    return [p for p in strips if p is not None]


def aoi_cells(aoi: AOI, res: int, *, progress: Progress | None = None) -> CellArray:
    """Sorted cells whose centre lies in the AOI (the polygon is cut at 180°, each part filled).

    The AOI's size is checked first (:func:`check_cell_budget`). Parts wider than
    :data:`_STRIP_MAX_DEG` or with many cells are filled strip by strip, calling
    ``progress(fraction, message)`` after each (see :func:`progress_scope`).
    """
    res = _check_res(res)
    check_cell_budget(aoi, res)
    pieces = [q for part in split_at_antimeridian(aoi.polygon) for q in _fill_pieces(part, res)]
    chunks = []
    for i, piece in enumerate(pieces):
        chunks.append(h3n.h3shape_to_cells_experimental(h3.geo_to_h3shape(piece), res, contain="center"))
        if len(pieces) > 1:
            report(progress, (i + 1) / len(pieces), f"AOI cells at res {res}: part {i + 1}/{len(pieces)}")
    return np.unique(np.concatenate(chunks).astype(np.uint64)) if chunks else np.empty(0, dtype=np.uint64)


def compute_sea_cells(aoi: AOI, res: int, *, progress: Progress | None = None) -> CellArray:
    """Sea cells computed from the land pieces (no caches read or written)."""
    res = _check_res(res)
    cells = aoi_cells(aoi, res, progress=progress)
    if not len(cells):
        msg = (f"AOI {aoi.name!r} holds no H3 cell centre at res {res}; draw a larger area "
               "or use a finer resolution")
        raise InvalidInputError(msg)
    sea = np.setdiff1d(cells, land.land_touching_cells(aoi, res, progress=current_progress(progress)),
                       assume_unique=True)
    if not len(sea):
        msg = (f"AOI lies on land only: all {len(cells)} res-{res} cells of {aoi.name!r} touch land; "
               "move or widen it to include open water")
        raise InvalidInputError(msg)
    return sea


def sea_cells(aoi: AOI, res: int, *, cache: bool = True, progress: Progress | None = None) -> CellArray:
    """Sorted uint64 H3 cells of ``aoi`` at ``res`` that touch no land.

    Parameters
    ----------
    aoi
        The area of interest.
    res
        H3 resolution, 3..7.
    cache
        Read and write the on-disk caches (shipped preset sets, then the user cache keyed
        by AOI key, res and land version). ``False`` always recomputes.
    progress
        ``progress(fraction, message)`` during a computation (else the enclosing
        :func:`progress_scope`'s callback).

    Raises
    ------
    InvalidInputError
        ``res`` out of range, the AOI above the cell limit (:func:`check_cell_budget`, checked
        before anything else), the AOI holds no cell, or every cell touches land.
    """
    res = _check_res(res)
    n_est = check_cell_budget(aoi, res)
    if cache:
        found = _shipped(aoi, res)
        if found is not None:
            return found
        path = _cache_path(aoi, res)
        found = _read_checked(path, aoi, res)
        if found is not None:
            return found
    t0 = time.perf_counter()
    if n_est >= _STRIP_MIN_CELLS:  # a build of many seconds: announce it at once
        report(progress, 0.0, f"grid of {aoi.name!r} at res {res}: ~{n_est:,} cells, sea cells from the land data")
    sea = compute_sea_cells(aoi, res, progress=progress)
    logger.info("computed %d sea cells of %r at res %d in %.2f s", len(sea), aoi.name, res, time.perf_counter() - t0)
    if cache:
        try:
            save_cells(_cache_path(aoi, res), sea, key=aoi.key, res=res)
        except OSError as exc:  # a read-only or full cache only costs time
            logger.warning("could not cache the sea cells in %s: %s", _cache_path(aoi, res), exc)
    return sea


def _cache_path(aoi: AOI, res: int) -> Path:
    return cache_dir() / f"sea_{aoi.key}_r{res}_{LAND_VERSION}.npz"


def preset_asset_path(name: str, res: int) -> Path:
    """Where the shipped sea cells of preset ``name`` at ``res`` live."""
    return assets_dir() / "sea_cells" / f"{name}_r{res}.npz"


def _shipped(aoi: AOI, res: int) -> CellArray | None:
    for name in PRESETS:
        if get_preset(name).key == aoi.key:
            return _read_checked(preset_asset_path(name, res), aoi, res)
    return None


# ---------------------------------------------------------------------------------------------
# file format: compacted, sorted, delta-encoded uint64 in a compressed npz


def save_cells(path: Path, cells: npt.ArrayLike, *, key: str, res: int) -> Path:
    """Write a cell set compactly (h3 compaction, then sorted deltas, ``np.savez_compressed``)."""
    ids = np.unique(np.asarray(cells, dtype=np.uint64))
    packed = np.sort(h3n.compact_cells(ids).astype(np.uint64))
    deltas = np.diff(packed, prepend=np.uint64(0))
    return write_npz(path, deltas=deltas, key=np.array(key), res=np.array(res), n=np.array(len(ids)),
                     land_version=np.array(LAND_VERSION), format=np.array(_FORMAT))


def load_cells(path: Path) -> tuple[CellArray, dict[str, Any]]:
    """Read a file written by :func:`save_cells`: (sorted cells, metadata)."""
    with np.load(path, allow_pickle=False) as z:
        packed = np.cumsum(z["deltas"], dtype=np.uint64)
        meta = {k: z[k].item() for k in ("key", "res", "n", "land_version", "format")}
    cells = np.sort(h3n.uncompact_cells(packed, int(meta["res"])).astype(np.uint64)) if len(packed) else packed
    return cells, meta


def _read_checked(path: Path, aoi: AOI, res: int) -> CellArray | None:
    if not path.exists():
        return None
    try:
        cells, meta = load_cells(path)
    except (OSError, ValueError, KeyError) as exc:
        logger.warning("ignoring unreadable sea-cell file %s (%s)", path, exc)
        return None
    expected = {"key": aoi.key, "res": res, "land_version": LAND_VERSION, "format": _FORMAT, "n": len(cells)}
    if any(meta[k] != v for k, v in expected.items()):
        logger.warning("ignoring stale sea-cell file %s (%s != %s)", path, meta, expected)
        return None
    return cells


def write_preset_assets(res: Iterable[int] = ASSET_RES, names: Iterable[str] | None = None) -> list[Path]:
    """Compute and write ``assets/sea_cells/{preset}_r{res}.npz`` for the presets (loads the land)."""
    written = []
    for name in names if names is not None else PRESETS:
        aoi = get_preset(name)
        for r in res:
            sea = compute_sea_cells(aoi, r)
            written.append(save_cells(preset_asset_path(name, r), sea, key=aoi.key, res=r))
            logger.info("wrote %s (%d cells, %d bytes)", written[-1], len(sea), written[-1].stat().st_size)
    return written
