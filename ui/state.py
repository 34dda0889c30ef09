"""Session-state keys of the dashboard (one constant each), their defaults, and keeping widget values across pages.

Everything a user makes (start/goal, runs, uploaded data choice) lives in
``st.session_state`` and therefore per browser session; nothing per-user goes in a cache.
"""

from __future__ import annotations

from typing import Any

import streamlit as st

from arctic_core.config import WEIGHT_SPECS, ConcDirection
from ui import constants

# scenario
PRESET = "scenario.preset"
AOI_PATH = "scenario.aoi_path"
RES = "scenario.res"
DATA_PATH = "data.path"  # None: the embedded default scenario
DATA_LABEL = "data.label"
VAR_MAP = "data.var_map"
DATE = "data.date"  # ISO date string or None (first day)
DATA_PATH_INPUT = "data.path_input"
VAR_MAP_INPUT = "data.var_map_input"
# start / goal
START = "route.start"  # (lat, lng) or None (the AOI's default)
GOAL = "route.goal"
CLICK_TARGET = "route.click_target"  # which endpoint the next map click sets: "start" | "goal"
MAP_NONCE = "map.nonce"  # bumped to reset the map widget's selection
MAP_MESSAGE = "map.message"  # (level, text) left by the click callback for the next run
PORT_PICK = "route.port_pick"
COORD_INPUT = "route.coord_input"
# map
LAYER = "map.layer"
VIEW = "map.view"
BASEMAP = "map.basemap"
# solving
SOLVER = "solve.solver"
TIME_LIMIT = "solve.time_limit_s"
AUTO_SOLVE = "solve.auto"
RUN_BUTTON = "solve.run_button"
LIVE = "solve.live"  # the auto re-solved exact route of the current settings
RUNS = "runs.list"
RUN_COUNTER = "runs.counter"
LAST_ERROR = "runs.last_error"
CONC_DIR = "w.conc_direction"


def weight_key(name: str) -> str:
    """Widget key of a weight slider."""
    return f"w.{name}"


WEIGHT_KEYS = tuple(weight_key(s.name) for s in WEIGHT_SPECS)

#: Widget keys whose values must survive switching pages (Streamlit drops the state of
#: widgets that are not drawn on a run unless they are re-assigned).
PERSISTENT_WIDGETS = (
    *WEIGHT_KEYS,
    CONC_DIR,
    LAYER,
    VIEW,
    BASEMAP,
    SOLVER,
    TIME_LIMIT,
    AUTO_SOLVE,
    RES,
    DATA_PATH_INPUT,
    VAR_MAP_INPUT,
)


def defaults() -> dict[str, Any]:
    """Initial value of every key."""
    d: dict[str, Any] = {
        PRESET: "nsr",
        AOI_PATH: None,
        RES: constants.DEFAULT_RES,
        DATA_PATH: None,
        DATA_LABEL: "embedded default scenario",
        VAR_MAP: None,
        DATE: None,
        DATA_PATH_INPUT: "",
        VAR_MAP_INPUT: "",
        START: None,
        GOAL: None,
        CLICK_TARGET: "start",
        MAP_NONCE: 0,
        MAP_MESSAGE: None,
        LAYER: "thickness",
        VIEW: constants.DEFAULT_VIEW,
        BASEMAP: False,
        SOLVER: "exact",
        TIME_LIMIT: constants.TIME_LIMIT_S["value"],
        AUTO_SOLVE: True,
        LIVE: None,
        RUNS: [],
        RUN_COUNTER: 0,
        LAST_ERROR: None,
        CONC_DIR: ConcDirection.HIGH.value,
    }
    for spec in WEIGHT_SPECS:
        d[weight_key(spec.name)] = spec.default
    return d


def init() -> None:
    """Set every key that is not set yet (call first on every run)."""
    ss = st.session_state
    for k, v in defaults().items():
        ss.setdefault(k, list(v) if isinstance(v, list) else v)
    for k in PERSISTENT_WIDGETS:  # keep widget values alive across page switches
        if k in ss:
            ss[k] = ss[k]


def get(key: str) -> Any:
    """Value of a key (after :func:`init`)."""
    return st.session_state[key]


def put(key: str, value: Any) -> None:
    """Set a key."""
    st.session_state[key] = value


#: Settings shared through the URL (?preset=small&res=5&layer=concentration&view=flat).
QUERY_PARAMS = {"preset": PRESET, "res": RES, "layer": LAYER, "view": VIEW}
_QP_LOADED = "qp.loaded"


def sync_query_params() -> None:
    """Read shareable settings from the URL once per session, then mirror them back into it."""
    ss = st.session_state
    qp = st.query_params
    if not ss.get(_QP_LOADED):
        ss[_QP_LOADED] = True
        for name, key in QUERY_PARAMS.items():
            raw = qp.get(name)
            if raw is not None and raw in _allowed(key):
                ss[key] = int(raw) if key == RES else raw
        return
    for name, key in QUERY_PARAMS.items():
        value = str(ss.get(key))
        if qp.get(name) != value:
            qp[name] = value


def _allowed(key: str) -> set[str]:
    from arctic_core import viz
    from arctic_core.grid import aoi

    return {
        PRESET: set(aoi.PRESETS),
        RES: {str(r) for r in constants.RESOLUTIONS},
        LAYER: set(viz.MAP_LAYERS),
        VIEW: set(constants.VIEWS),
    }[key]
