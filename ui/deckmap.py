"""The dashboard's map element: a small deck.gl component that keeps the heavy ice layer across reruns.

``st.pydeck_chart`` re-sends the whole deck JSON (a megabyte of hexagons at res 5) whenever any
layer changes, so every weight change would ship and re-tessellate the ice layer. This component
(``ui/deckmap_frontend``: a few hundred lines of JS around deck.gl) splits the map in two:

* the **base** (ocean, land, H3 ice cells, graticule) and its **first picture** (cell centres and
  colours for a 2D canvas, :func:`arctic_core.viz.preview_bytes`) are written once as files named by
  their content hash into the component's folder, which Streamlit serves over HTTP with
  ``Cache-Control: public``: the frame fetches them beside deck.js (never through the websocket,
  whose 1.3 MB message the page would have to decode before it even creates the frame), and the
  browser caches them;
* the **overlay** (routes, legs, waypoints, markers, labels), a few kB, sent on every run;
* the **ship** at the voyage's time (``ui.timeline``): a few bytes, placed by the frame over the decks, so a time
  step redraws neither deck (unless the ship enters another ice day: that day's base is another file).

The frame draws the first picture at once and deck.gl's interactive map over it once deck.js has
loaded and drawn (measured with ``benchmarks/bench_dashboard.py --contexts``).

deck.gl itself comes from the ``@deck.gl/jupyter-widget`` bundle that ships inside pydeck (the
same build pydeck's HTML export uses); it is copied next to the frontend into a temporary folder
at first use, as Streamlit serves a component from one folder. Without the bundle (or with the
web basemap on, which needs the tiles st.pydeck_chart brings) the map falls back to st.pydeck_chart.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import logging
import os
import shutil
import tempfile
import threading
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import streamlit as st

from arctic_core import viz
from ui import shell

log = logging.getLogger(__name__)

FRONTEND = Path(__file__).resolve().parent / "deckmap_frontend"
_HANDLED = "deckmap.handled_click."  # + key: id of the last click handled
_HANDLED_DRAG = "deckmap.handled_drag."  # + key: id of the last waypoint drag handled
FRONTEND_FILES = ("index.html", "main.js", "preview.js")  # preview.js is shared with ui/shell.py
MAPS_DIR = "maps"  # sub-folder of the component folder holding the base and preview files
MAX_MAP_FILES = 64  # base + preview files kept (oldest removed first)


def bundle_path() -> Path | None:
    """pydeck's deck.gl bundle, or None when this pydeck has none."""
    try:
        import pydeck
    except ImportError:  # pragma: no cover - pydeck is a dependency
        return None
    p = Path(pydeck.__file__).resolve().parent / "nbextension" / "static" / "index.js"
    return p if p.is_file() else None


_LOCK = threading.Lock()
_DECLARED: list[Callable[..., Any] | None] = []
_FOLDER: list[Path] = []  # the component folder once declared


def _component() -> Callable[..., Any] | None:
    """The declared component (None without a deck.gl bundle); its folder is built once per process."""
    if not _DECLARED:
        with _LOCK:  # sessions start in parallel threads: declare once
            if not _DECLARED:
                _DECLARED.append(_declare())
    return _DECLARED[0]


def _declare() -> Callable[..., Any] | None:
    bundle = bundle_path()
    if bundle is None:
        log.warning("pydeck has no deck.gl bundle: the map falls back to st.pydeck_chart")
        return None
    files = {name: (FRONTEND / name).read_bytes() for name in FRONTEND_FILES}
    h = hashlib.sha256()
    for name, data in sorted(files.items()):
        h.update(name.encode() + data)
    stat = bundle.stat()
    h.update(f"{bundle}:{stat.st_size}:{stat.st_mtime_ns}".encode())
    folder = Path(tempfile.gettempdir()) / f"arctic-deckmap-{h.hexdigest()[:16]}"
    if not (folder / "deck.js").is_file():
        tmp = Path(tempfile.mkdtemp(prefix="arctic-deckmap-", dir=folder.parent))
        for name, data in files.items():
            (tmp / name).write_bytes(data)
        shutil.copyfile(bundle, tmp / "deck.js")
        try:
            os.replace(tmp, folder)  # atomic; another process may have won the race
        except OSError:
            shutil.rmtree(tmp, ignore_errors=True)
    import streamlit.components.v1 as components

    _FOLDER.append(folder)
    return components.declare_component("deckmap", path=str(folder))


def available() -> bool:
    """Whether the component can be served here."""
    return _component() is not None


def publish(name: str, data: bytes) -> str:
    """Write ``data`` as ``maps/<name>`` in the component folder (once; atomically); its URL relative to the frame.

    Names carry a content hash, so a file never changes once written and the browser may cache it.
    """
    if _component() is None:  # pragma: no cover - needs a pydeck without its bundle
        msg = "the deck.gl component is not available"
        raise RuntimeError(msg)
    folder = _FOLDER[0] / MAPS_DIR
    target = folder / name
    if not target.is_file():
        folder.mkdir(exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".part-", dir=folder)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, target)
        _prune(folder)
    return f"{MAPS_DIR}/{name}"


def _prune(folder: Path) -> None:
    """Remove the oldest map files beyond :data:`MAX_MAP_FILES` (another process may remove them first)."""
    try:
        files = sorted((p for p in folder.iterdir() if not p.name.startswith(".")), key=lambda p: p.stat().st_mtime)
    except OSError:
        return
    for p in files[:-MAX_MAP_FILES]:
        with contextlib.suppress(OSError):
            p.unlink()


def _on_change(key: str, on_click: Callable[[Mapping[str, Any]], None] | None,
               on_drag: Callable[[Mapping[str, Any]], None] | None = None) -> None:
    value = st.session_state.get(key)
    drag = value.get("drag") if isinstance(value, Mapping) else None
    if isinstance(drag, Mapping) and drag.get("id"):
        if on_drag is not None and st.session_state.get(_HANDLED_DRAG + key) != drag["id"]:
            st.session_state[_HANDLED_DRAG + key] = drag["id"]
            on_drag(drag)
        return  # a drag is never a click
    click = value.get("click") if isinstance(value, Mapping) and on_click is not None else None
    if not isinstance(click, Mapping) or not click.get("id"):
        return
    if st.session_state.get(_HANDLED + key) == click["id"]:
        return  # an acknowledgement of a base, not a new click
    st.session_state[_HANDLED + key] = click["id"]
    on_click(click)


def deck_map(
    *,
    base_json: str,
    base_key: str,
    preview: bytes,
    places: Sequence[Mapping[str, Any]] = (),
    overlay_json: str,
    view: Mapping[str, Any],
    tooltip: str,
    height: int,
    key: str,
    on_click: Callable[[Mapping[str, Any]], None] | None = None,
    revision: str = "",
    ship: Mapping[str, Any] | None = None,
    draggable: Sequence[Sequence[float]] | None = None,
    on_drag: Callable[[Mapping[str, Any]], None] | None = None,
) -> None:
    """Draw the map: the base layers and the first picture go out as files (once), the overlay with the run.

    ``places`` are the labels and port markers (``{"n": name, "lat", "lng", "k": "port" | "strait" | "sea",
    "ok": a port inside this grid, "alt": the corridor that holds a port outside it}``; a click on a port
    reports ``{"layer": "port", "h": name}``).
    ``on_click`` gets ``{"layer": layer id, "h": the picked record's ``h`` field}`` once per click.
    ``revision`` names what the page shows (the frame reports the revision it has drawn).
    ``ship`` (``{"lat", "lng", "course", "t", "tip"}``, or None) is the ship at the voyage's time: a marker the
    frame places over the map without redrawing a deck (``window.__deckmap.shipPlaced`` says where it is drawn).
    ``draggable`` ([lng, lat] of a route's waypoints) with ``on_drag``: its interior waypoints can be dragged on the
    map; ``on_drag`` gets ``{"id", "wp": 0-based index, "lat", "lng"}`` once per drag (on release).
    """
    comp = _component()
    if comp is None:  # pragma: no cover - needs a pydeck without its bundle
        msg = "the deck.gl component is not available"
        raise RuntimeError(msg)
    base_url = publish(f"{base_key}.json", base_json.encode())
    preview_url = publish(f"{hashlib.blake2b(preview, digest_size=10).hexdigest()}.bin", preview)
    shell.note_first_picture(preview_url, view, height, preview)  # the planner's link shows it before Streamlit's page
    comp(
        base_url=base_url,
        base_key=base_key,
        preview_url=preview_url,
        places=list(places),
        places_key=viz.digest(repr(places)),
        overlay=overlay_json,
        overlay_key=viz.digest(overlay_json),
        view=dict(view),
        view_key=viz.digest(repr(sorted(view.items()))),
        tooltip=tooltip,
        height=height,
        selectable=on_click is not None,
        revision=revision,
        ship=dict(ship) if ship is not None else None,
        drag={"wps": [list(p) for p in draggable], "done": st.session_state.get(_HANDLED_DRAG + key)}
        if draggable and on_drag is not None else None,
        key=key,
        default=None,
        on_change=functools.partial(_on_change, key, on_click, on_drag) if on_click or on_drag else None,
    )
