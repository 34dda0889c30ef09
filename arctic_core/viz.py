"""Pure map and chart builders for the dashboard: pydeck decks (H3 ice map, land, routes) and plotly figures.

Nothing here imports Streamlit. Every builder takes plain arrays / dicts and returns a
``pydeck.Deck``, a list of records or a ``plotly`` figure, so the UI layer only caches
and renders them. Coordinates leave this module as ``[lng, lat]`` (deck.gl order).
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from arctic_core import geo
from arctic_core._types import FloatArray
from arctic_core.errors import InvalidInputError
from arctic_core.io import export

#: deck.gl layer ids (picking and selection state need stable ids).
HEX_LAYER_ID = "ice-cells"
LAND_LAYER_ID = "land"
ROUTE_LAYER_ID = "routes"
MARKER_LAYER_ID = "endpoints"
GRATICULE_LAYER_ID = "graticule"
OCEAN_LAYER_ID = "ocean"

#: Distinct route colours (RGB), in the order runs are made (colour-blind-safe first picks).
ROUTE_COLORS: tuple[tuple[int, int, int], ...] = (
    (230, 25, 75),
    (255, 150, 0),
    (60, 180, 75),
    (145, 30, 180),
    (0, 130, 200),
    (240, 50, 230),
    (128, 0, 0),
    (0, 0, 128),
    (170, 110, 40),
    (128, 128, 0),
)
LIVE_ROUTE_COLOR = (25, 25, 25)
START_COLOR = (0, 200, 83)
GOAL_COLOR = (213, 0, 0)
LAND_FILL = (214, 205, 186)
LAND_LINE = (120, 110, 95)
OCEAN_FILL = (233, 241, 247)

# colour ramps: (position 0..1, RGB)
_ICE_RAMP = (
    (0.0, (8, 48, 107)),
    (0.25, (33, 113, 181)),
    (0.5, (107, 174, 214)),
    (0.75, (198, 219, 239)),
    (1.0, (250, 250, 255)),
)
_AGE_RAMP = ((0.0, (255, 247, 236)), (0.5, (252, 141, 89)), (1.0, (127, 0, 0)))
_SNOW_RAMP = ((0.0, (247, 252, 253)), (0.5, (140, 150, 198)), (1.0, (77, 0, 75)))
_DRIFT_RAMP = ((0.0, (255, 255, 204)), (0.5, (65, 182, 196)), (1.0, (37, 52, 148)))
_RISK_RAMP = ((0.0, (26, 152, 80)), (0.5, (254, 224, 139)), (1.0, (215, 48, 39)))


@dataclasses.dataclass(frozen=True, slots=True)
class MapLayerSpec:
    """One choice of what colours the hexagons."""

    key: str
    label: str
    unit: str
    ramp: tuple[tuple[float, tuple[int, int, int]], ...]
    compute: Callable[[Mapping[str, FloatArray]], FloatArray | None]
    fixed_range: tuple[float, float] | None = None  # None: the day's 2nd..98th percentile
    note: str = ""


def _var(name: str) -> Callable[[Mapping[str, FloatArray]], FloatArray | None]:
    def get(values: Mapping[str, FloatArray]) -> FloatArray | None:
        v = values.get(name)
        return None if v is None else np.asarray(v, dtype=np.float64)

    return get


def _drift_speed(values: Mapping[str, FloatArray]) -> FloatArray | None:
    u, v = values.get("drift_u_ms"), values.get("drift_v_ms")
    if u is None or v is None:
        return None
    return np.hypot(np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64))


def _polaris_risk(values: Mapping[str, FloatArray]) -> FloatArray | None:
    """POLARIS risk index outcome (RIO) per cell; the hook returns None until a POLARIS module exists."""
    try:
        from arctic_core import polaris  # type: ignore[attr-defined]  # lands with the POLARIS issue
    except ImportError:
        return None
    fn = getattr(polaris, "cell_rio", None)
    return None if fn is None else np.asarray(fn(values), dtype=np.float64)


#: What the hexagons can show (the dashboard's layer picker).
MAP_LAYERS: dict[str, MapLayerSpec] = {
    spec.key: spec
    for spec in (
        MapLayerSpec("thickness", "Ice thickness", "m", _ICE_RAMP, _var("thickness_m")),
        MapLayerSpec("concentration", "Ice concentration", "fraction", _ICE_RAMP, _var("conc_frac"), (0.0, 1.0)),
        MapLayerSpec("age", "Ice age", "years", _AGE_RAMP, _var("age_yr")),
        MapLayerSpec("snow", "Snow depth", "m", _SNOW_RAMP, _var("snow_m")),
        MapLayerSpec("drift", "Ice drift speed", "m/s", _DRIFT_RAMP, _drift_speed),
        MapLayerSpec(
            "polaris",
            "POLARIS risk (RIO)",
            "RIO",
            _RISK_RAMP,
            _polaris_risk,
            (-30.0, 30.0),
            note="POLARIS risk needs the POLARIS module (planned); not available yet.",
        ),
    )
}


def ramp_colors(x: npt.ArrayLike, ramp: Sequence[tuple[float, tuple[int, int, int]]]) -> npt.NDArray[np.uint8]:
    """RGB (n, 3) of values ``x`` in 0..1 on a piecewise-linear colour ramp (NaN -> grey)."""
    xs = np.asarray(x, dtype=np.float64)
    pos = np.array([p for p, _ in ramp])
    rgb = np.array([c for _, c in ramp], dtype=np.float64)
    out = np.column_stack([np.interp(np.clip(xs, 0, 1), pos, rgb[:, k]) for k in range(3)])
    out[~np.isfinite(xs)] = (160, 160, 160)
    return np.rint(out).astype(np.uint8)


def value_range(values: FloatArray, spec: MapLayerSpec) -> tuple[float, float]:
    """Colour range of a layer: its fixed range, else the 2nd..98th percentile of finite values."""
    if spec.fixed_range is not None:
        return spec.fixed_range
    v = values[np.isfinite(values)]
    if not v.size:
        return 0.0, 1.0
    lo, hi = (float(q) for q in np.percentile(v, [2, 98]))
    if not hi > lo:
        hi = lo + (abs(lo) * 0.1 or 1.0)
    return lo, hi


def legend_stops(spec: MapLayerSpec, vmin: float, vmax: float, n: int = 5) -> list[tuple[float, str]]:
    """(value, '#rrggbb') pairs for a legend of ``spec`` over [vmin, vmax]."""
    t = np.linspace(0.0, 1.0, n)
    rgb = ramp_colors(t, spec.ramp)
    return [
        (float(vmin + f * (vmax - vmin)), "#{:02x}{:02x}{:02x}".format(*map(int, c)))
        for f, c in zip(t, rgb, strict=True)
    ]


def _fmt(v: float, digits: int = 2) -> str:
    return "n/a" if not math.isfinite(v) else f"{v:.{digits}f}"


def hex_records(
    cells: Sequence[str], values: Mapping[str, FloatArray], layer: str, missing: frozenset[str] = frozenset()
) -> tuple[list[dict[str, Any]], tuple[float, float]]:
    """Records for the H3HexagonLayer and the colour range used.

    Each record is ``{"h": cell id, "c": [r, g, b], "t": thickness m, "k": concentration,
    "a": age yr, "s": snow m, "d": drift speed m/s}`` (short keys: the map JSON is resent on
    every rerun).

    ``values`` maps canonical variable names to per-cell arrays (one day of
    :class:`~arctic_core.data.features.CellFeatures`). Variables in ``missing`` show as "n/a".

    Raises
    ------
    InvalidInputError
        If ``layer`` is unknown or its values are not available.
    """
    spec = map_layer(layer)
    shown = spec.compute(values)
    if shown is None:
        msg = f"map layer {spec.label!r} is not available: {spec.note or 'the data have no such variable'}"
        raise InvalidInputError(msg)
    vmin, vmax = value_range(shown, spec)
    rgb = ramp_colors((shown - vmin) / (vmax - vmin), spec.ramp)
    n = len(cells)

    def col(name: str) -> FloatArray:
        v = values.get(name)
        return np.full(n, np.nan) if v is None or name in missing else np.asarray(v, dtype=np.float64)

    th, cc, ag, sn = col("thickness_m"), col("conc_frac"), col("age_yr"), col("snow_m")
    dr = _drift_speed(values)
    dr = np.full(n, np.nan) if dr is None or "drift_u_ms" in missing else dr
    # short keys keep the deck JSON small (it is sent on every rerun); see TOOLTIP_HTML
    cols = [_round_list(x, d) for x, d in ((th, 2), (cc, 2), (ag, 1), (sn, 2), (dr, 3))]
    rgb_l = rgb.tolist()
    recs = [
        {
            "h": cells[i],
            "c": rgb_l[i],
            "t": cols[0][i],
            "k": cols[1][i],
            "a": cols[2][i],
            "s": cols[3][i],
            "d": cols[4][i],
        }
        for i in range(n)
    ]
    return recs, (vmin, vmax)


def _round_list(x: FloatArray, digits: int) -> list[float | str]:
    return [round(v, digits) if math.isfinite(v) else "n/a" for v in np.asarray(x, dtype=np.float64).tolist()]


#: Tooltip of every pickable layer; hexagon records carry these fields, land and routes fill them with dashes.
TOOLTIP_HTML = "<b>{h}</b><br/>thickness {t} m · concentration {k}<br/>age {a} yr · snow {s} m · drift {d} m/s"
_NO_VALUES = {"t": "–", "k": "–", "a": "–", "s": "–", "d": "–"}


def map_layer(key: str) -> MapLayerSpec:
    """The :class:`MapLayerSpec` called ``key``."""
    try:
        return MAP_LAYERS[key]
    except KeyError:
        msg = f"unknown map layer {key!r}; valid layers: {', '.join(MAP_LAYERS)}"
        raise InvalidInputError(msg) from None


def layer_available(key: str, values: Mapping[str, FloatArray], missing: frozenset[str] = frozenset()) -> bool:
    """Whether the data can colour hexagons by layer ``key`` (never raises)."""
    spec = MAP_LAYERS.get(key)
    if spec is None:
        return False
    needed = {
        "thickness": "thickness_m",
        "concentration": "conc_frac",
        "age": "age_yr",
        "snow": "snow_m",
        "drift": "drift_u_ms",
    }.get(key)
    if needed is not None and needed in missing:
        return False
    try:
        return spec.compute(values) is not None
    except Exception:
        return False


def land_records(land_fc: Mapping[str, Any]) -> dict[str, Any]:
    """The land FeatureCollection with tooltip properties (picking a land polygon says "Land")."""
    feats = [
        {**f, "properties": {"h": "Land (click a sea hexagon)", **_NO_VALUES}} for f in land_fc.get("features", [])
    ]
    return {"type": "FeatureCollection", "features": feats}


def clip_land(
    land_fc: Mapping[str, Any], bbox: tuple[float, float, float, float], pad_deg: float = 6.0
) -> dict[str, Any]:
    """Land features whose bounding box meets ``bbox`` = (lat_min, lat_max, lng_min, lng_max) (lng may exceed 180)."""
    lat0, lat1, lng0, lng1 = bbox
    lat0, lat1 = lat0 - pad_deg, lat1 + pad_deg
    windows = [(lng0 - pad_deg, lng1 + pad_deg)]
    if lng1 + pad_deg > 180:
        windows.append((-180.0, lng1 + pad_deg - 360.0))
    if lng0 - pad_deg < -180:
        windows.append((lng0 - pad_deg + 360.0, 180.0))
    keep = []
    for f in land_fc.get("features", []):
        xs, ys = _coords_xy(f.get("geometry") or {})
        if not xs.size:
            continue
        if ys.max() < lat0 or ys.min() > lat1:
            continue
        if any(xs.max() >= w0 and xs.min() <= w1 for w0, w1 in windows):
            keep.append(f)
    return {"type": "FeatureCollection", "features": keep}


def _coords_xy(geom: Mapping[str, Any]) -> tuple[FloatArray, FloatArray]:
    gtype = geom.get("type")
    coords = geom.get("coordinates") or []
    if gtype == "Polygon":
        pts = [p for ring in coords for p in ring]
    elif gtype == "MultiPolygon":
        pts = [p for poly in coords for ring in poly for p in ring]
    else:
        pts = []
    if not pts:
        return np.empty(0), np.empty(0)
    a = np.asarray(pts, dtype=np.float64)
    return a[:, 0], a[:, 1]


def route_paths(
    lat: npt.ArrayLike, lng: npt.ArrayLike, *, name: str, color: Sequence[int], detail: str = ""
) -> list[dict[str, Any]]:
    """PathLayer records of one route, split at ±180° (one record per part)."""
    parts = export.split_antimeridian(lat, lng)
    return [
        {"path": p, "color": [*map(int, color[:3]), 255], "h": f"{name} {detail}".strip(), **_NO_VALUES} for p in parts
    ]


def graticule_paths(lat_step: float = 10.0, lng_step: float = 30.0, lat_min: float = 50.0) -> list[dict[str, Any]]:
    """Parallels and meridians north of ``lat_min`` as PathLayer records (with no basemap, they orient the eye)."""
    paths: list[dict[str, Any]] = []
    for lat in np.arange(math.ceil(lat_min / lat_step) * lat_step, 90.0, lat_step):
        for lo in (-180.0, 0.0):  # two halves so no segment spans 360°
            lngs = np.linspace(lo, lo + 180.0, 61)
            paths.append({"path": [[float(x), float(lat)] for x in lngs]})
    for lng in np.arange(-180.0, 180.0, lng_step):
        lats = np.linspace(lat_min, 89.5, 30)
        paths.append({"path": [[float(lng), float(y)] for y in lats]})
    return paths


@dataclasses.dataclass(frozen=True, slots=True)
class MapFrame:
    """Initial camera of the map: centre, zoom, projection."""

    lat: float
    lng: float
    zoom: float
    view: str  # "globe" or "flat"


def frame_for(
    lat: npt.ArrayLike, lng: npt.ArrayLike, *, view: str = "globe", width_px: int = 900, height_px: int = 560
) -> MapFrame:
    """A camera that shows the points ``lat``/``lng`` (centre on the circular mean longitude)."""
    la = np.asarray(lat, dtype=np.float64)
    lo = np.radians(np.asarray(lng, dtype=np.float64))
    if not la.size:
        return MapFrame(75.0, 100.0, 1.5, view)
    c_lng = math.degrees(math.atan2(float(np.sin(lo).mean()), float(np.cos(lo).mean())))
    un = geo.wrap_lng(np.degrees(lo) - c_lng)  # offsets in [-180, 180)
    c_lat = float((la.min() + la.max()) / 2)
    # Both deck.gl views scale like Web Mercator at the centre latitude (the globe view adjusts
    # its zoom by latitude): a degree of longitude spans the same pixels at any latitude, a
    # degree of latitude 1/cos(lat) more.
    span_lng = float(np.ptp(un))
    span_lat = float(np.ptp(la)) / max(math.cos(math.radians(min(85.0, abs(c_lat)))), 0.05)
    span_deg = max(span_lng, span_lat * width_px / max(height_px, 1), 1.0) * 1.1
    zoom = math.log2(360.0 / span_deg * width_px / 512.0)
    return MapFrame(c_lat, float(c_lng), float(np.clip(zoom, 0.5, 8.0)), view)


def records_json(records: Any) -> str:
    """Compact JSON of layer data, to be spliced into a deck by :func:`ice_deck` (serialise once, cache)."""
    return json.dumps(records, separators=(",", ":"))


def _prebuilt_token(layer_id: str) -> str:
    return f"@@prebuilt:{layer_id}@@"


def _fast_deck_class() -> type:
    import pydeck as pdk
    from pydeck.bindings.json_tools import serialize

    class FastDeck(pdk.Deck):  # type: ignore[misc]
        """A Deck whose big layer data arrive as ready JSON strings (compact output, no re-serialising)."""

        def to_json(self) -> str:
            pre = self.__dict__.pop("_prebuilt", {})
            try:
                text = serialize(self, compact=True)
            finally:
                self.__dict__["_prebuilt"] = pre
            for layer_id, blob in pre.items():
                text = text.replace(json.dumps(_prebuilt_token(layer_id)), blob, 1)
            return text

    return FastDeck


def ice_deck(
    hex_data: list[dict[str, Any]] | str,
    *,
    land: Mapping[str, Any] | None,
    frame: MapFrame,
    routes: Sequence[dict[str, Any]] = (),
    markers: Sequence[dict[str, Any]] = (),
    basemap: bool = False,
    graticule: bool = True,
) -> Any:
    """The dashboard map: ocean, land, H3 ice cells, graticule, routes and start/goal markers.

    Parameters
    ----------
    hex_data
        :func:`hex_records` output, or its
        :func:`records_json` string (spliced into the deck JSON as is: the fast path).
    land
        Land FeatureCollection (:func:`land_records`), drawn as its own layer (no tiles needed).
    frame
        Camera; ``frame.view == "globe"`` uses deck.gl's GlobeView (no Mercator stretch),
        ``"flat"`` a repeating MapView so cells either side of 180° meet.
    routes
        :func:`route_paths` records.
    markers
        ``{"position": [lng, lat], "color": [r, g, b], "name": ...}`` records.
    basemap
        Draw web tiles under the layers (needs the internet); off by default.
    """
    import pydeck as pdk

    globe = frame.view == "globe"
    layers = []
    if not basemap:
        layers.append(
            pdk.Layer(
                "SolidPolygonLayer",
                id=OCEAN_LAYER_ID,
                data=[{"polygon": [[-180, 40], [0, 40], [180, 40], [180, 89.9], [0, 89.9], [-180, 89.9]]}],
                get_polygon="polygon",
                get_fill_color=[*OCEAN_FILL, 255],
                pickable=False,
            )
        )
    if land is not None and not basemap:
        # No coastline stroke: in software WebGL (SwiftShader, no GPU) the outline paths make every
        # redraw so slow that deck.gl no longer sees a click as a click (measured: no selection
        # ever came back with stroked=True). Features as an array: Streamlit's selection code
        # only maps array data to objects.
        layers.append(
            pdk.Layer(
                "GeoJsonLayer",
                id=LAND_LAYER_ID,
                data=list(land.get("features", [])),
                filled=True,
                stroked=False,
                get_fill_color=[*LAND_FILL, 255],
                pickable=True,
            )
        )
    prebuilt = {HEX_LAYER_ID: hex_data} if isinstance(hex_data, str) else {}
    layers.append(
        pdk.Layer(
            "H3HexagonLayer",
            id=HEX_LAYER_ID,
            data=_prebuilt_token(HEX_LAYER_ID) if prebuilt else hex_data,
            get_hexagon="h",
            get_fill_color="c",
            extruded=False,
            stroked=False,
            filled=True,
            pickable=True,
            auto_highlight=True,
            high_precision=True if globe else "auto",
            highlight_color=[255, 220, 0, 200],
        )
    )
    if graticule:
        layers.append(
            pdk.Layer(
                "PathLayer",
                id=GRATICULE_LAYER_ID,
                data=graticule_paths(),
                get_path="path",
                get_color=[90, 110, 130, 90],
                width_min_pixels=1,
                pickable=False,
            )
        )
    if routes:
        layers.append(
            pdk.Layer(
                "PathLayer",
                id=ROUTE_LAYER_ID,
                data=list(routes),
                get_path="path",
                get_color="color",
                width_min_pixels=3,
                width_max_pixels=6,
                cap_rounded=True,
                joint_rounded=True,
                pickable=False,
            )
        )  # clicks go through a route to the hexagon under it
    if markers:
        layers.append(
            pdk.Layer(
                "ScatterplotLayer",
                id=MARKER_LAYER_ID,
                data=list(markers),
                get_position="position",
                get_fill_color="color",
                get_line_color=[255, 255, 255],
                line_width_min_pixels=2,
                stroked=True,
                radius_min_pixels=7,
                radius_max_pixels=12,
                get_radius=10000,
                pickable=False,
            )
        )
    if globe:
        view = pdk.View(type="_GlobeView", controller=True, resolution=5)
    else:
        view = pdk.View(type="MapView", controller=True, repeat=True)
    vs = pdk.ViewState(latitude=frame.lat, longitude=frame.lng, zoom=frame.zoom, pitch=0, bearing=0)
    tooltip = {"html": TOOLTIP_HTML, "style": {"fontSize": "12px", "backgroundColor": "#1f2a36", "color": "#fff"}}
    deck_cls = _fast_deck_class()
    if basemap:
        deck = deck_cls(
            layers=layers, views=[view], initial_view_state=vs, tooltip=tooltip, map_provider="carto", map_style="light"
        )
    else:
        deck = deck_cls(
            layers=layers, views=[view], initial_view_state=vs, tooltip=tooltip, map_provider=None, map_style=None
        )
    deck.__dict__["_prebuilt"] = prebuilt
    return deck


# --------------------------------------------------------------------------- route profiles and charts
def route_profile(
    lat: npt.ArrayLike, lng: npt.ArrayLike, values: Mapping[str, npt.ArrayLike]
) -> dict[str, list[float]]:
    """Cumulative distance (km) along a route and the per-cell ``values`` at each waypoint."""
    la, lo = np.asarray(lat, dtype=np.float64), np.asarray(lng, dtype=np.float64)
    step = geo.haversine_km(la[:-1], lo[:-1], la[1:], lo[1:]) if la.size > 1 else np.empty(0)
    out = {"km": [0.0, *np.cumsum(step).tolist()]}
    for k, v in values.items():
        out[k] = np.asarray(v, dtype=np.float64).tolist()
    return out


#: Metrics compared across runs: column -> (axis title, lower is better).
COMPARE_METRICS: dict[str, str] = {
    "objective": "Objective",
    "gap_pct": "Gap to optimum (%)",
    "selected_nodes": "Selected nodes",
    "km": "Distance (km)",
    "zigzag_pct": "Zigzag (%)",
    "co2_t": "CO2 (t)",
    "solve_s": "Solve time (s)",
}


def _hex(c: Sequence[int]) -> str:
    return "#{:02x}{:02x}{:02x}".format(*map(int, c[:3]))


def metric_bars_figure(rows: Sequence[Mapping[str, Any]]) -> Any:
    """One small bar chart per compared metric; ``rows`` carry ``label``, ``color`` and the metric columns."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    keys = list(COMPARE_METRICS)
    ncol = 4
    nrow = math.ceil(len(keys) / ncol)
    fig = make_subplots(
        rows=nrow,
        cols=ncol,
        subplot_titles=[COMPARE_METRICS[k] for k in keys],
        vertical_spacing=0.18,
        horizontal_spacing=0.06,
    )
    labels = [str(r["label"]) for r in rows]
    colors = [_hex(r["color"]) for r in rows]
    for i, k in enumerate(keys):
        ys = [r.get(k) for r in rows]
        ys = [float("nan") if y is None else float(y) for y in ys]
        fig.add_trace(
            go.Bar(
                x=labels, y=ys, marker_color=colors, showlegend=False, hovertemplate="%{x}: %{y:.4g}<extra></extra>"
            ),
            row=i // ncol + 1,
            col=i % ncol + 1,
        )
    fig.update_xaxes(showticklabels=False)
    fig.update_layout(height=260 * nrow, margin={"l": 30, "r": 10, "t": 40, "b": 10})
    return fig


def profile_figure(profiles: Sequence[Mapping[str, Any]]) -> Any:
    """Ice thickness and concentration along each route versus distance (one colour per run)."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    fig = make_subplots(
        rows=2,
        cols=1,
        shared_xaxes=True,
        vertical_spacing=0.08,
        subplot_titles=("Ice thickness along the route (m)", "Ice concentration along the route"),
    )
    for p in profiles:
        color = _hex(p["color"])
        prof = p["profile"]
        for row, var in ((1, "thickness_m"), (2, "conc_frac")):
            fig.add_trace(
                go.Scatter(
                    x=prof["km"],
                    y=prof.get(var, []),
                    mode="lines",
                    name=str(p["label"]),
                    line={"color": color, "width": 2, "shape": "hv"},
                    legendgroup=str(p["label"]),
                    showlegend=row == 1,
                    hovertemplate="%{x:.0f} km: %{y:.3g}<extra>" + str(p["label"]) + "</extra>",
                ),
                row=row,
                col=1,
            )
    fig.update_xaxes(title_text="distance along the route (km)", row=2, col=1)
    fig.update_layout(height=520, margin={"l": 40, "r": 10, "t": 40, "b": 40}, legend={"orientation": "h", "y": 1.08})
    return fig
