"""The planner's first picture in the page itself, before Streamlit's page has loaded.

Opening the planner, a browser first loads Streamlit's own page (about a second of JavaScript), then
the script runs and the page draws its widgets; the map frame is created only after them, 3-7 s after
the page was opened on this box. The ice does not have to wait for that: the first picture of the ice
(``arctic_core.viz.preview``, the same file the map frame draws first) is known as soon as one session
has opened the same link.

* The planner's first map in a session opened on the planner's link (:func:`note_first_picture`, called
  by ``ui.deckmap``) records which preview file and view that link showed, keyed by the link's query
  (:func:`page_key`; the first picture of a fresh session depends on its link only).
* :class:`PlannerShell` (ASGI middleware, ``dashboard.py``) adds a small overlay to Streamlit's page for a
  link it has seen: a canvas where the map will be, drawn from that preview file by ``preview.js`` (the map
  frame's own drawing code, inlined) and removed once the map frame has painted its own first picture.
  For a link not seen yet the page is Streamlit's, unchanged. Nothing is guessed: the picture is the one
  that link produced, and it is only shown until the frame shows its own.

The overlay never takes clicks (``pointer-events: none``) and removes itself after 60 s, on another page,
or when the picture cannot be fetched.
"""

from __future__ import annotations

import base64
import html
import json
import re
import threading
from collections import OrderedDict
from collections.abc import Mapping
from typing import Any
from urllib.parse import parse_qsl

FIRST_PAGE = "shell.first_page"  # session state: (url path, query string) the session was opened on
_RECORDED = "shell.recorded"  # session state: this session's first map is recorded (or was not the planner's)
_PENDING = "?"  # the first run's page, before st.navigation has named it
MAX_LINKS = 64  # links remembered (least recently used dropped first)
MAX_INLINE = 400_000  # preview files up to this size go into the page itself (res 5 corridors: 80-230 kB)
COMPONENT_URL = "component/ui.deckmap.deckmap/"  # where Streamlit serves the map component's folder

_LOCK = threading.Lock()
_PICTURES: OrderedDict[str, dict[str, Any]] = OrderedDict()


def page_key(query: str) -> str:
    """A link's query as a key: its parameters sorted (``b=2&a=1`` and ``a=1&b=2`` are one link)."""
    pairs = sorted(parse_qsl(query.lstrip("?"), keep_blank_values=True))
    return "&".join(f"{k}={v}" for k, v in pairs)


def router_run_starts() -> None:
    """First thing on every run of the router (``app.py``): a session's first run records its query string (before
    anything writes the link's parameters); the page follows from :func:`opened_on`."""
    import streamlit as st
    from streamlit.runtime.scriptrunner import get_script_run_ctx

    if FIRST_PAGE not in st.session_state:
        ctx = get_script_run_ctx(suppress_warning=True)
        st.session_state[FIRST_PAGE] = (_PENDING, ctx.query_string if ctx is not None else None)


def page_run_starts() -> None:
    """Called by ``ui.page.setup`` outside the router: a session whose first run is a page script on its own
    (Streamlit's v1 multipage mode, a fresh server's first deep link) never records a first picture."""
    import streamlit as st

    if FIRST_PAGE not in st.session_state:
        st.session_state[FIRST_PAGE] = (None, None)


def opened_on(url_path: str) -> None:
    """The router's page of the session's first run (``""``: the planner, the default page)."""
    import streamlit as st

    first = st.session_state.get(FIRST_PAGE)
    if first is not None and first[0] == _PENDING:
        st.session_state[FIRST_PAGE] = (url_path, first[1])


def note_first_picture(preview_url: str, view: Mapping[str, Any], height: int, data: bytes | None = None) -> None:
    """Remember the preview file (and its bytes ``data``) and view of the session's first map, if the session was
    opened on the planner."""
    import streamlit as st

    if st.session_state.get(_RECORDED):
        return
    st.session_state[_RECORDED] = True
    path, query = st.session_state.get(FIRST_PAGE, (None, None))
    if path != "" or query is None:  # opened on another page: the planner's first map is not its link's
        return
    remember(page_key(query), preview_url, view, height, data)


def remember(key: str, preview_url: str, view: Mapping[str, Any], height: int, data: bytes | None = None) -> None:
    """Store the first picture of the planner's link ``key``: its file's URL and, when given and at most
    :data:`MAX_INLINE` bytes, the file itself (base64 in the page: drawn while the page is parsed, no fetch)."""
    pic: dict[str, Any] = {"preview": COMPONENT_URL + preview_url, "view": dict(view), "height": int(height)}
    if data is not None and len(data) <= MAX_INLINE:
        pic["data"] = base64.b64encode(data).decode("ascii")
    with _LOCK:
        _PICTURES[key] = pic
        _PICTURES.move_to_end(key)
        while len(_PICTURES) > MAX_LINKS:
            _PICTURES.popitem(last=False)


def picture_for(key: str) -> dict[str, Any] | None:
    """The first picture recorded for the planner's link ``key`` (None when no session has opened it)."""
    with _LOCK:
        got = _PICTURES.get(key)
        if got is not None:
            _PICTURES.move_to_end(key)
        return got


def forget_all() -> None:
    """Drop every recorded picture (tests)."""
    with _LOCK:
        _PICTURES.clear()


# ----------------------------------------------------------------------------- the overlay


def _frontend(name: str) -> str:
    from pathlib import Path

    return (Path(__file__).resolve().parent / "deckmap_frontend" / name).read_text(encoding="utf-8")


_SCRIPTS: list[str] = []


def _scripts() -> str:
    if not _SCRIPTS:
        _SCRIPTS.append(_frontend("preview.js") + "\n" + _frontend("shell.js"))
    return _SCRIPTS[0]


def overlay_html(picture: Mapping[str, Any]) -> str:
    """The overlay added to Streamlit's page: the picture's settings as JSON, the drawing and hand-over scripts."""
    cfg = json.dumps(dict(picture), separators=(",", ":")).replace("</", "<\\/")
    style = ("position:fixed;z-index:999990;pointer-events:none;border-radius:6px;overflow:hidden;"
             "background:rgb(233,241,247);transition:opacity .25s;")
    label = html.escape("First picture of the ice map; the interactive planner is loading")
    return (
        f'<div id="arctic-shell" hidden role="img" aria-label="{label}" style="{style}">'
        '<canvas style="position:absolute;left:0;top:0;width:100%;height:100%"></canvas>'
        '<div style="position:absolute;left:12px;top:10px;font:13px sans-serif;color:#1b2631;'
        'background:rgba(255,255,255,.85);padding:4px 8px;border-radius:4px">Loading the planner…</div></div>'
        f'<script id="arctic-shell-config" type="application/json">{cfg}</script>'
        f"<script>{_scripts()}</script>"
    )


_CONFIG = re.compile(r'<script id="arctic-shell-config" type="application/json">(.*?)</script>', re.S)


def config_in(page: str) -> dict[str, Any] | None:
    """The picture's settings in a page :func:`inject` changed (None for Streamlit's page unchanged)."""
    got = _CONFIG.search(page)
    return json.loads(got.group(1)) if got else None


def inject(page: bytes, picture: Mapping[str, Any]) -> bytes:
    """Streamlit's page with the picture's file preloaded first in ``<head>`` (before Streamlit's own scripts
    take the connections) and the overlay first in ``<body>``; the page unchanged when it has neither."""
    head, body = page.find(b"<head>"), page.find(b"<body>")
    if head < 0 or body < 0:
        return page
    preload = b"" if picture.get("data") else (
        f'<link rel="preload" href="{html.escape(str(picture["preview"]))}" as="fetch" '
        'crossorigin="anonymous" />').encode()
    head += len(b"<head>")
    body += len(b"<body>")
    return page[:head] + preload + page[head:body] + overlay_html(picture).encode("utf-8") + page[body:]


class PlannerShell:
    """ASGI middleware: Streamlit's page for the planner's link, with its first picture when the link is known.

    Only ``GET`` of the app's root (the planner is the default page) is touched; every other request passes
    through unchanged. ``base_path`` is Streamlit's ``server.baseUrlPath`` (read from Streamlit's config when
    None).
    """

    def __init__(self, app: Any, base_path: str | None = None) -> None:
        self.app = app
        self._base = base_path

    def _root(self) -> str:
        if self._base is None:
            from streamlit import config

            self._base = str(config.get_option("server.baseUrlPath") or "")
        base = self._base.strip("/")
        return f"/{base}/" if base else "/"

    async def __call__(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        root = self._root()
        if (scope.get("type") != "http" or scope.get("method") != "GET"
                or scope.get("path") not in (root, root.rstrip("/") or "/")):
            await self.app(scope, receive, send)
            return
        picture = picture_for(page_key(scope.get("query_string", b"").decode("latin-1")))
        if picture is None:
            await self.app(scope, receive, send)
            return
        # the page uncompressed (it is ~3 kB), so the overlay can be added
        inner = {**scope, "headers": [(k, v) for k, v in scope.get("headers", []) if k.lower() != b"accept-encoding"]}
        start: dict[str, Any] = {}
        chunks: list[bytes] = []

        async def capture(message: dict[str, Any]) -> None:
            if message["type"] == "http.response.start":
                start.update(message)
                return
            if message["type"] != "http.response.body":
                await send(message)
                return
            chunks.append(message.get("body", b""))
            if message.get("more_body"):
                return
            body = b"".join(chunks)
            headers = [(k, v) for k, v in start.get("headers", []) if k.lower() not in (b"content-length", b"etag")]
            ctype = next((v for k, v in headers if k.lower() == b"content-type"), b"")
            if start.get("status") == 200 and ctype.startswith(b"text/html"):
                body = inject(body, picture)
                headers = [(k, v) for k, v in headers if k.lower() != b"cache-control"]
                headers.append((b"cache-control", b"no-cache"))
            headers.append((b"content-length", str(len(body)).encode()))
            await send({**start, "headers": headers})
            await send({"type": "http.response.body", "body": body})

        await self.app(inner, receive, capture)


# ----------------------------------------------------------------------------- the default link, at start


def warm_default_link(base_url: str, query: str = "", timeout_s: float = 300.0) -> bool:
    """Open the planner's link ``?query`` once as a browser's session would, right after the server starts.

    Streamlit's websocket protocol, one page run, no widgets: the run builds the link's corridor, its features and
    its map (the caches every later session shares) and records the link's first picture, so the first visitor
    already gets the picture in the page. Meant for a daemon thread (``dashboard.py``); waits for the server's
    health check, logs and returns False on any failure (the dashboard works as before without it).
    """
    import logging
    import time
    import urllib.request

    log = logging.getLogger(__name__)
    deadline = time.monotonic() + timeout_s
    try:
        while True:
            try:
                with urllib.request.urlopen(f"{base_url}/_stcore/health", timeout=5) as r:
                    if r.status == 200:
                        break
            except OSError:
                pass
            if time.monotonic() > deadline:
                msg = "the server did not become healthy"
                raise TimeoutError(msg)
            time.sleep(0.5)
        _one_run(base_url, query, deadline)
    except Exception as exc:  # a warm-up must never take the server down
        log.warning("warming the planner's link %r failed (%s); its first visitor waits for the map frame",
                    query, exc)
        return False
    log.info("warmed the planner's link %r: its first picture is in the page", query)
    return True


def _one_run(base_url: str, query: str, deadline: float) -> None:
    import time

    from streamlit.proto.BackMsg_pb2 import BackMsg
    from streamlit.proto.ForwardMsg_pb2 import ForwardMsg
    from websockets.sync.client import connect

    url = base_url.replace("http://", "ws://", 1).replace("https://", "wss://", 1) + "/_stcore/stream"
    with connect(url, subprotocols=["streamlit"], origin=base_url, max_size=None, compression=None,
                 open_timeout=30) as ws:
        msg = BackMsg()
        msg.rerun_script.query_string = query
        ws.send(msg.SerializeToString())
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                msg_t = "the page run did not finish in time"
                raise TimeoutError(msg_t)
            fm = ForwardMsg()
            fm.ParseFromString(ws.recv(timeout=left))
            if fm.WhichOneof("type") == "script_finished":
                return
