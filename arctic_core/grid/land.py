"""Land from GSHHG shorelines (roaring-landmask): cached pieces, land-touching H3 cells, the map's land layer.

The full-resolution GSHHG polygons shipped inside the roaring-landmask wheel are
read once (about 10-40 s), clipped to the Arctic (>= :data:`LAND_MIN_LAT`) and split so
that no piece has more than :data:`MAX_PIECE_VERTICES` vertices (LAND_DATA.md: an
STRtree over the unsplit polygons never finishes). The pieces are cached as WKB in
:func:`cache_dir` and reload in well under a second.

A cell is land-touching when its hexagon *intersects* a land piece; this is computed
with h3's ``overlap`` polygon fill, never by sampling points. GSHHG cuts its polygons
at ±180° (Chukotka, Wrangel Island), and h3's fill is not reliable for hexagons that
straddle the antimeridian, so those hexagons are tested exactly with shapely in an
unwrapped frame (S(x) = x + 360 for x < 0).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import logging
import math
import time
from collections.abc import Callable, Iterable
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

import h3
import h3.api.numpy_int as h3n
import numpy as np
import numpy.typing as npt
import shapely
import shapely.affinity
import shapely.geometry

from arctic_core._paths import assets_dir, cache_dir
from arctic_core._types import CellArray
from arctic_core.errors import InvalidInputError
from arctic_core.grid.aoi import AOI, split_at_antimeridian

logger = logging.getLogger(__name__)

#: A progress callback ``progress(fraction 0..1, message)`` (as :data:`arctic_core.grid.cells.Progress`).
Progress = Callable[[float, str], None]

#: Pieces are clipped at this latitude; AOIs must stay north of :data:`AOI_MIN_LAT`.
LAND_MIN_LAT = 54.5
#: Southernmost latitude an AOI may reach (the land data stop half a degree further south).
AOI_MIN_LAT = 55.0
#: No cached land piece has more vertices than this (LAND_DATA.md).
MAX_PIECE_VERTICES = 1000
#: Simplification of the cached unsplit outlines used for map layers (degrees, ~100 m).
OUTLINE_TOLERANCE_DEG = 0.001
#: Bumped whenever the way pieces are derived changes; part of every cache key.
_BUILD_REVISION = 1



def _roaring_version() -> str:
    try:
        return version("roaring-landmask")
    except PackageNotFoundError:  # pragma: no cover - the package is a hard dependency
        return "unknown"


#: Identifies the land data and its derivation: keys the sea-cell caches and assets.
LAND_VERSION = f"gshhg-f-roaring{_roaring_version()}-n{LAND_MIN_LAT:g}-v{_BUILD_REVISION}"


def _pieces_path() -> Path:
    return cache_dir() / f"land_pieces_{LAND_VERSION}.wkb"


def _outlines_path() -> Path:
    return cache_dir() / f"land_outlines_{LAND_VERSION}.wkb"


# ---------------------------------------------------------------------------------------------
# building and loading the pieces


def _split_pieces(geoms: npt.NDArray[Any], max_vertices: int) -> npt.NDArray[Any]:
    """Bisect polygons (vectorised, along their longer side) until each has <= ``max_vertices``."""
    done: list[npt.NDArray[Any]] = []
    todo = geoms
    while len(todo):
        small = shapely.get_num_coordinates(todo) <= max_vertices
        done.append(todo[small])
        big = todo[~small]
        if not len(big):
            break
        b = shapely.bounds(big)
        x0, y0, x1, y1 = b.T
        xm, ym = (x0 + x1) / 2, (y0 + y1) / 2
        wide = (x1 - x0) * np.cos(np.radians(ym)) >= (y1 - y0)
        halves = []
        for g, a, b_, c, d, m, n, w in zip(big, x0, y0, x1, y1, xm, ym, wide, strict=True):
            if w:
                halves += [shapely.clip_by_rect(g, a, b_, m, d), shapely.clip_by_rect(g, m, b_, c, d)]
            else:
                halves += [shapely.clip_by_rect(g, a, b_, c, n), shapely.clip_by_rect(g, a, n, c, d)]
        todo = _polygons_only(np.asarray(halves, dtype=object))
    return np.concatenate(done) if done else np.empty(0, dtype=object)


def _polygons_only(geoms: npt.NDArray[Any]) -> npt.NDArray[Any]:
    """Single polygons of non-zero area out of a mix of (multi)polygons and collections."""
    parts = shapely.get_parts(geoms)
    parts = parts[shapely.get_type_id(parts) == shapely.GeometryType.POLYGON]
    return parts[shapely.area(parts) > 0]


def build_land_pieces() -> tuple[npt.NDArray[Any], npt.NDArray[Any]]:
    """Read GSHHG from roaring-landmask and derive the Arctic land (slow: 10-40 s, ~2 GB RAM).

    Returns
    -------
    pieces
        Polygons (lng in [-180, 180], lat >= :data:`LAND_MIN_LAT`), each with at most
        :data:`MAX_PIECE_VERTICES` vertices: the input of :func:`land_touching_cells`.
    outlines
        The same land unsplit, simplified at :data:`OUTLINE_TOLERANCE_DEG`: the input of
        the map layer (:func:`land_layer_geojson`), which must show no split seams.
    """
    from roaring_landmask import LandmaskProvider, RoaringLandmask

    t0 = time.perf_counter()
    logger.info("building the Arctic land pieces from GSHHG (one-off, 20-40 s) ...")
    mask = RoaringLandmask.new_with_provider(LandmaskProvider.Gshhg)
    world = shapely.from_wkb(bytes(mask.shapes.wkb(LandmaskProvider.Gshhg)))
    del mask
    parts = shapely.get_parts(world)
    del world
    parts = parts[shapely.bounds(parts)[:, 3] >= LAND_MIN_LAT]
    clipped = _polygons_only(shapely.clip_by_rect(parts, -180.0, LAND_MIN_LAT, 180.0, 90.0))
    pieces = _split_pieces(clipped, MAX_PIECE_VERTICES)
    bad = ~shapely.is_valid(pieces)
    if bad.any():
        pieces = np.concatenate([pieces[~bad], _polygons_only(shapely.make_valid(pieces[bad]))])
    outlines = _polygons_only(shapely.simplify(clipped, OUTLINE_TOLERANCE_DEG, preserve_topology=True))
    logger.info("built %d land pieces (%d vertices) in %.1f s", len(pieces),
                int(shapely.get_num_coordinates(pieces).sum()), time.perf_counter() - t0)
    return pieces, outlines


def _write_geoms(geoms: npt.NDArray[Any], path: Path) -> None:
    """Cache land polygons as WKB, atomically (a unique temporary file, then rename); a failure only logs."""
    from arctic_core.io.atomic import atomic_write_bytes

    blob = shapely.to_wkb(shapely.multipolygons(geoms))
    try:
        atomic_write_bytes(path, blob)
    except InvalidInputError as exc:  # a read-only or full cache only costs time on the next run
        logger.warning("could not cache the land data: %s", exc)


def _read_geoms(path: Path) -> npt.NDArray[Any] | None:
    if not path.exists():
        return None
    try:
        return shapely.get_parts(shapely.from_wkb(path.read_bytes()))
    except shapely.errors.GEOSException:
        logger.warning("land cache %s is unreadable; rebuilding it", path)
        return None


@dataclasses.dataclass(frozen=True)
class LandIndex:
    """Land polygons with their spatial index (one per process and kind, see :func:`land_pieces`)."""

    geoms: npt.NDArray[Any]
    tree: shapely.STRtree

    def query(self, region: shapely.Geometry) -> npt.NDArray[Any]:
        """Polygons whose bounding box meets ``region`` (a geometry in [-180, 180])."""
        return self.geoms[np.unique(self.tree.query(region))]


def _load(kind: str) -> LandIndex:
    paths = {"pieces": _pieces_path(), "outlines": _outlines_path()}
    t0 = time.perf_counter()
    geoms = _read_geoms(paths[kind])
    if geoms is None:
        pieces, outlines = build_land_pieces()
        _write_geoms(pieces, paths["pieces"])
        _write_geoms(outlines, paths["outlines"])
        logger.info("cached the land data in %s", cache_dir())
        geoms = pieces if kind == "pieces" else outlines
    else:
        logger.debug("loaded %d land %s in %.2f s", len(geoms), kind, time.perf_counter() - t0)
    return LandIndex(geoms, shapely.STRtree(geoms))


@functools.lru_cache(maxsize=1)
def land_pieces() -> LandIndex:
    """The Arctic land pieces (<= 1000 vertices each), from the cache or built once."""
    return _load("pieces")


@functools.lru_cache(maxsize=1)
def land_outlines() -> LandIndex:
    """The Arctic land, unsplit and lightly simplified, for map layers."""
    return _load("outlines")


# ---------------------------------------------------------------------------------------------
# land-touching cells


def _wrapped_parts(region: shapely.Geometry | AOI) -> list[shapely.Geometry]:
    """``region`` as polygons in [-180, 180] (an unwrapped polygon is cut at 180° and shifted)."""
    polygon = region.polygon if isinstance(region, AOI) else region
    if not isinstance(polygon, shapely.Polygon | shapely.MultiPolygon):
        msg = f"expected a shapely Polygon/MultiPolygon or an AOI, got {type(region).__name__}"
        raise InvalidInputError(msg)
    return split_at_antimeridian(polygon)


def _check_extent(parts: list[shapely.Geometry]) -> None:
    min_lat = min(shapely.bounds(p)[1] for p in parts)
    if min_lat < AOI_MIN_LAT:
        msg = (f"the area reaches {min_lat:.2f}°N but the land data cover only >= {AOI_MIN_LAT:g}°N "
               f"(this is an Arctic router); move the southern edge north of {AOI_MIN_LAT:g}°N")
        raise InvalidInputError(msg)


def _check_res(res: int) -> None:
    if isinstance(res, bool) or not isinstance(res, int | np.integer) or not 0 <= res <= 15:
        msg = f"`res` must be an H3 resolution 0..15, got {res!r}"
        raise InvalidInputError(msg)


def _piece_cells(pieces: Iterable[shapely.Geometry], res: int, progress: Progress | None = None) -> CellArray:
    """Cells whose hexagon overlaps any piece (h3 ``overlap`` fill), sorted and unique."""
    pieces = list(pieces)
    chunks = []
    step = max(1, len(pieces) // 100)
    for i, p in enumerate(pieces):
        chunks.append(h3n.h3shape_to_cells_experimental(h3.geo_to_h3shape(p), res, contain="overlap"))
        if progress is not None and ((i + 1) % step == 0 or i + 1 == len(pieces)):
            progress((i + 1) / len(pieces), f"land cells at res {res}: {i + 1:,}/{len(pieces):,} land pieces")
    if not chunks:
        return np.empty(0, dtype=np.uint64)
    return np.unique(np.concatenate(chunks).astype(np.uint64))


@functools.lru_cache(maxsize=16)
def antimeridian_cells(res: int) -> CellArray:
    """Every res-``res`` cell north of :data:`LAND_MIN_LAT` whose hexagon straddles the antimeridian."""
    _check_res(res)
    step = math.degrees(h3.average_hexagon_edge_length(res, unit="km") / 6371.0) / 4
    lats = np.arange(LAND_MIN_LAT - 1.0, 90.0, step)
    seeds = {h3n.latlng_to_cell(float(lat), 180.0, res) for lat in lats}
    seeds |= {h3n.latlng_to_cell(float(lat), -180.0, res) for lat in lats}
    near = np.unique(np.concatenate([h3n.grid_disk(c, 1) for c in seeds]).astype(np.uint64))
    spans = np.array([np.ptp([p[1] for p in h3n.cell_to_boundary(c)]) for c in near.tolist()])
    polar = np.array([h3n.cell_to_latlng(c)[0] > 88.0 for c in near.tolist()])  # no land; S(x) breaks there
    return near[(spans > 180.0) & ~polar]


def _unwrapped_hexagons(cells: CellArray) -> npt.NDArray[Any]:
    """Hexagons of cells as shapely polygons with longitudes in [0, 360) (S(x))."""
    hexes = []
    for c in cells.tolist():
        b = np.asarray(h3n.cell_to_boundary(c), dtype=np.float64)
        hexes.append(shapely.Polygon(np.column_stack([b[:, 1] % 360.0, b[:, 0]])))
    return np.asarray(hexes, dtype=object)


def _antimeridian_land(cells: CellArray, lp: LandIndex) -> CellArray:
    """Of antimeridian-straddling ``cells``, those whose hexagon intersects land (exact shapely test)."""
    if not len(cells):
        return cells
    hexes = _unwrapped_hexagons(cells)
    east = lp.query(shapely.box(170.0, LAND_MIN_LAT, 180.0, 90.0))
    west = lp.query(shapely.box(-180.0, LAND_MIN_LAT, -170.0, 90.0))
    near = np.concatenate([east, shapely.transform(west, lambda xy: xy + np.array([360.0, 0.0]))])
    if not len(near):
        return np.empty(0, dtype=np.uint64)
    hit_hex, _ = shapely.STRtree(near).query(hexes, predicate="intersects")
    return cells[np.unique(hit_hex)]


def land_touching_cells(region: shapely.Geometry | AOI, res: int, *, progress: Progress | None = None) -> CellArray:
    """Every res-``res`` H3 cell whose hexagon intersects land, over the land pieces meeting ``region``.

    Parameters
    ----------
    region
        An :class:`~arctic_core.grid.aoi.AOI` or a shapely (Multi)Polygon, lng unwrapped or in
        [-180, 180]; it must lie north of :data:`AOI_MIN_LAT`.
    res
        H3 resolution.
    progress
        ``progress(fraction, message)`` as the land pieces are filled (:func:`arctic_core.grid.cells.sea_cells`
        passes the callback of the enclosing :func:`arctic_core.grid.cells.progress_scope`).

    Returns
    -------
    Sorted unique uint64 cell ids. Cells just outside ``region`` may be included (all
    cells of every land piece that meets it); intersect with the region's cells as needed.
    """
    _check_res(res)
    parts = _wrapped_parts(region)
    _check_extent(parts)
    lp = land_pieces()
    margin_km = 2.5 * h3.average_hexagon_edge_length(res, unit="km")  # cells stick out of the region
    found = []
    for part in parts:
        max_lat = float(np.abs(shapely.bounds(part)[[1, 3]]).max())
        margin = min(10.0, math.degrees(margin_km / 6371.0) / max(math.cos(math.radians(max_lat)), 0.05))
        found.append(lp.tree.query(part.buffer(margin, join_style="mitre"), predicate="intersects"))
    pieces = lp.geoms[np.unique(np.concatenate(found))]
    cells = _piece_cells(pieces, res, progress)
    bounds = np.array([shapely.bounds(p) for p in parts])
    if bounds[:, 2].max() >= 178.0 or bounds[:, 0].min() <= -178.0:
        straddling = antimeridian_cells(res)
        cells = np.union1d(np.setdiff1d(cells, straddling, assume_unique=True), _antimeridian_land(straddling, lp))
    return cells


# ---------------------------------------------------------------------------------------------
# the dashboard's land layer


def _region_box(region: tuple[float, float, float, float] | AOI | shapely.Geometry) -> shapely.Polygon:
    """The bounding box of ``region`` in its own longitude frame (may extend past 180°)."""
    if isinstance(region, AOI):
        region = region.polygon
    if isinstance(region, shapely.Geometry):
        x0, y0, x1, y1 = shapely.bounds(region)
    else:
        try:
            x0, y0, x1, y1 = (float(v) for v in region)
        except (TypeError, ValueError):
            msg = f"`region` must be an AOI, a polygon or a bbox (min_lng, min_lat, max_lng, max_lat), got {region!r}"
            raise InvalidInputError(msg) from None
    if x1 < x0:  # a bbox written across the antimeridian, e.g. (160, 60, -160, 75)
        x1 += 360.0
    return shapely.box(x0, y0, x1, y1)


def land_layer_geojson(region: tuple[float, float, float, float] | AOI | shapely.Geometry,
                       tolerance_deg: float = 0.02, *, min_area_deg2: float | None = None) -> dict[str, Any]:
    """Simplified land polygons in ``region`` as a GeoJSON FeatureCollection for a map layer.

    Longitudes are given in the region's own frame: for an antimeridian-crossing AOI (lng
    unwrapped past 180°) land east of 180° comes as lng > 180, so deck.gl/pydeck draws one
    continuous map with no seam; any other region gets [-180, 180]. No polygon crosses a
    seam of its frame, because GSHHG is cut at ±180°.

    Parameters
    ----------
    region
        AOI, (Multi)Polygon or bbox ``(min_lng, min_lat, max_lng, max_lat)``.
    tolerance_deg
        Douglas-Peucker tolerance (degrees).
    min_area_deg2
        Islands smaller than this (square degrees) are dropped; default ``tolerance_deg**2``.
    """
    if not tolerance_deg >= 0:
        msg = f"`tolerance_deg` must be >= 0, got {tolerance_deg!r}"
        raise InvalidInputError(msg)
    box = _region_box(region)
    min_area = tolerance_deg**2 if min_area_deg2 is None else min_area_deg2
    index = land_outlines()
    found: list[npt.NDArray[Any]] = []
    for offset in (0.0, 360.0, -360.0):  # the region's frame = wrapped frame + offset
        window = shapely.affinity.translate(box, xoff=-offset)
        x0, _, x1, _ = shapely.bounds(window)
        if x1 < -180.0 or x0 > 180.0:
            continue
        geoms = index.query(window)
        if len(geoms):
            geoms = shapely.clip_by_rect(geoms, *shapely.bounds(window))
            found.append(shapely.transform(geoms, lambda xy, o=offset: xy + np.array([o, 0.0])))
    geoms = _polygons_only(np.concatenate(found)) if found else np.empty(0, dtype=object)
    simple = _polygons_only(shapely.simplify(geoms, tolerance_deg, preserve_topology=True))
    simple = simple[shapely.area(simple) >= min_area]
    simple = _polygons_only(shapely.set_precision(simple, 0.001))
    features = [{"type": "Feature", "properties": {}, "geometry": shapely.geometry.mapping(g)} for g in simple]
    return {"type": "FeatureCollection", "features": features}


def write_land_asset(path: Path | str | None = None, *, tolerance_deg: float = 0.05,
                     min_area_deg2: float = 0.02) -> Path:
    """Write the offline land layer ``assets/land_arctic.geojson`` (land >= 55°N, simplified).

    Returns the path written. The defaults keep the file well under 1 MB.
    """
    target = Path(path) if path is not None else assets_dir() / "land_arctic.geojson"
    fc = land_layer_geojson((-180.0, AOI_MIN_LAT, 180.0, 90.0), tolerance_deg, min_area_deg2=min_area_deg2)
    fc["properties"] = {"source": "GSHHG full resolution via roaring-landmask", "land_version": LAND_VERSION,
                        "tolerance_deg": tolerance_deg, "min_area_deg2": min_area_deg2}
    text = json.dumps(fc, separators=(",", ":"))
    target.parent.mkdir(parents=True, exist_ok=True)
    from arctic_core.io.atomic import atomic_write_text

    atomic_write_text(target, text)
    logger.info("wrote %s (%d features, %.0f kB, sha1 %s)", target, len(fc["features"]), len(text) / 1024,
                hashlib.sha1(text.encode()).hexdigest()[:8])
    return target


#: File name of the offline land layer inside the package data (``arctic_core/assets``).
LAND_LAYER_ASSET = "land_arctic.geojson"


def offline_land_geojson() -> dict[str, Any]:
    """The shipped offline land layer (simplified GSHHG land >= 55°N) as a GeoJSON FeatureCollection.

    Read from the package data, so it needs neither the landmask nor a network; raises
    :class:`InvalidInputError` naming the file if the installation lacks it.
    """
    path = assets_dir() / LAND_LAYER_ASSET
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        msg = f"the offline land layer {path} is missing or unreadable ({exc}); reinstall the package"
        raise InvalidInputError(msg) from exc
