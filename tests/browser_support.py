"""Helpers for driving the dashboard in Debian's headless Chromium (browser test and dashboard benchmark),
and :class:`LightSession`, a browser-less client of Streamlit's websocket protocol for many concurrent sessions.

The light client does what the browser's frontend does for our pages: sends ``rerun_script`` with the
query string, the current page and every widget value it has set, keeps the elements of the last run by
delta path, resolves cached messages (``ref_hash``) and reports which it holds, and acknowledges the map
component's base layers (``ui.deckmap``) the way the map frame does.
"""

from __future__ import annotations

import asyncio
import contextlib
import io
import json
import logging
import math
import os
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = Path("/usr/bin/chromium")
#: Software WebGL (no GPU here): SwiftShader through ANGLE. No --disable-gpu: it would turn WebGL off.
CHROMIUM_ARGS = (
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
)
#: The planner's map: the ``ui.deckmap`` component frame (its deck.gl canvas fills it).
MAP_FRAME = "iframe[title='ui.deckmap.deckmap']"
DECK_CANVAS = MAP_FRAME  # what screenshots and clicks aim at

log = logging.getLogger(__name__)


def free_port() -> int:
    """A free localhost TCP port."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def poll_until(check: Callable[[], Any], timeout_s: float, failure: str, interval_s: float = 0.05) -> Any:
    """Call ``check`` until it returns something truthy (returned); TimeoutError ``failure`` after ``timeout_s``.

    An exception from ``check`` counts as not yet, except RuntimeError, which ends the wait.
    """
    deadline = time.perf_counter() + timeout_s
    while time.perf_counter() < deadline:
        try:
            value = check()
        except RuntimeError:
            raise
        except Exception:
            value = None
        if value:
            return value
        time.sleep(interval_s)
    msg = f"{failure} within {timeout_s} s"
    raise TimeoutError(msg)


def wait_healthy(base: str, proc: subprocess.Popen[bytes], timeout_s: float = 90.0) -> float:
    """Poll Streamlit's health endpoint until it answers ok; returns when it did (perf_counter)."""

    def healthy() -> float | None:
        if proc.poll() is not None:
            msg = f"streamlit exited early with code {proc.returncode}"
            raise RuntimeError(msg)
        with urllib.request.urlopen(f"{base}/_stcore/health", timeout=1) as r:
            return time.perf_counter() if r.status == 200 else None

    return poll_until(healthy, timeout_s, "streamlit did not become healthy")


@contextlib.contextmanager
def running_app(
    port: int | None = None, log_path: Path | None = None, *, warm_link: bool = False
) -> Iterator[tuple[str, subprocess.Popen[bytes], float]]:
    """Start ``streamlit run dashboard.py`` (what scripts/run.sh starts) on a free localhost port; yields (base URL,
    process, start time). ``warm_link``: keep dashboard.py's start-up visit of the default link (off otherwise)."""
    port = port or free_port()
    cmd = [
        sys.executable,
        "-m",
        "streamlit",
        "run",
        str(ROOT / "dashboard.py"),
        "--server.port",
        str(port),
        "--server.address",
        "127.0.0.1",
        "--server.headless",
        "true",
        "--browser.gatherUsageStats",
        "false",
    ]
    out = open(log_path, "wb") if log_path else subprocess.DEVNULL  # noqa: SIM115
    t0 = time.perf_counter()
    # the start-up visit of the default link (dashboard.py) only where a test asks for it: elsewhere it would build
    # the nsr corridor beside the test's own first page on a busy CI box
    env = {**os.environ, "ARCTIC_ROUTE_WARM_LINK": "1" if warm_link else "0"}
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=out, stderr=subprocess.STDOUT, env=env)
    try:
        yield f"http://127.0.0.1:{port}", proc, t0
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
        if log_path:
            out.close()  # type: ignore[union-attr]


@contextlib.contextmanager
def app_and_browser(log_path: Path) -> Iterator[tuple[str, Any]]:
    """A fresh dashboard server (:func:`running_app`, healthy) and a headless Chromium: yields (base URL, browser)."""
    from playwright.sync_api import sync_playwright

    with running_app(log_path=log_path) as (base, proc, _), sync_playwright() as p:
        wait_healthy(base, proc)
        browser = launch_chromium(p)
        try:
            yield base, browser
        finally:
            browser.close()


def launch_chromium(playwright: Any) -> Any:
    """Debian's Chromium through PyPI playwright (no browser download)."""
    return playwright.chromium.launch(executable_path=str(CHROMIUM), args=list(CHROMIUM_ARGS), headless=True)


def ice_pixel_fraction(png: bytes) -> float:
    """Share of pixels in a screenshot that are ice-map blue (the hexagon ramp), not ocean/land/white."""
    from PIL import Image

    img = Image.open(io.BytesIO(png)).convert("RGB").resize((160, 120))
    px = list(img.get_flattened_data() if hasattr(img, "get_flattened_data") else img.getdata())
    blue = sum(1 for r, g, b in px if b >= 120 and b - r >= 45 and not (r > 220 and g > 230))
    return blue / max(len(px), 1)


def map_frame(page: Any, timeout_s: float = 60.0) -> Any:
    """The map component's frame (waits until it is attached and its script has set ``window.__deckmap``)."""
    page.locator(MAP_FRAME).first.wait_for(state="attached", timeout=timeout_s * 1000)

    def ready() -> Any:
        for f in page.frames:
            if "/component/ui.deckmap.deckmap/" in f.url:
                with contextlib.suppress(Exception):
                    if f.evaluate("() => !!window.__deckmap"):
                        return f
        return None

    return poll_until(ready, timeout_s, "no map frame", interval_s=0.1)


def map_state(frame: Any) -> dict[str, Any]:
    """What the map frame reports: renders, base and overlay loads, the last drawn state (revision, time)."""
    return frame.evaluate(
        "() => { const s = window.__deckmap; return {renders: s.renders, baseLoads: s.baseLoads, "
        "overlayLoads: s.overlayLoads, lastDrawn: s.lastDrawn, errors: s.errors, have: [...s.bases.keys()]}; }"
    )


def wait_redrawn(frame: Any, previous_revision: str | None, timeout_s: float = 30.0) -> dict[str, Any]:
    """Wait until the map frame shows another request than ``previous_revision`` with its legs; its lastDrawn.

    The planner's revisions are ``<request hash>:route`` (the new route drawn) and then
    ``<request hash>:voyage`` (its legs and waypoints added by the second fragment run).
    """
    frame.wait_for_function(
        "(prev) => { const d = window.__deckmap.lastDrawn; return d && d.revision.split(':')[0] !== prev "
        "&& d.revision.endsWith(':voyage'); }",
        arg=(previous_revision or "").split(":")[0],
        timeout=timeout_s * 1000,
    )
    return map_state(frame)["lastDrawn"]


def wait_map_drawn(page: Any, timeout_s: float = 60.0, min_fraction: float = 0.03) -> float:
    """Wait until the deck canvas shows ice hexagons; returns when (perf_counter)."""
    canvas = page.locator(DECK_CANVAS).first
    canvas.wait_for(state="visible", timeout=timeout_s * 1000)

    def drawn() -> float | None:
        return time.perf_counter() if ice_pixel_fraction(canvas.screenshot(timeout=5000)) >= min_fraction else None

    return poll_until(drawn, timeout_s, "no ice hexagons drawn on the map", interval_s=0.1)


def mercator_px(
    lat: float, lng: float, *, c_lat: float, c_lng: float, zoom: float, width: float, height: float
) -> tuple[float, float]:
    """Pixel of (lat, lng) in a deck.gl MapView of that centre/zoom (repeat on: longitudes wrap)."""
    world = 512.0 * 2.0**zoom
    d_lng = (lng - c_lng + 180.0) % 360.0 - 180.0

    def merc(phi: float) -> float:
        return math.log(math.tan(math.pi / 4 + math.radians(phi) / 2))

    x = width / 2 + d_lng / 360.0 * world
    y = height / 2 + (merc(c_lat) - merc(lat)) / (2 * math.pi) * world
    return x, y


#: Init script (``page.add_init_script``: it runs in every frame of the page, the map frame included):
#: counts the frame's requestAnimationFrame calls (``window.__rafCalls``) and, in the top page, the
#: Streamlit component messages it receives by type (``window.__componentMessages``: setFrameHeight,
#: setComponentValue, ...).
ACTIVITY_COUNTER_JS = """
(() => {
  const raf = window.requestAnimationFrame;
  window.__rafCalls = 0;
  window.requestAnimationFrame = function (cb) { window.__rafCalls += 1; return raf.call(window, cb); };
  if (window === window.top) {
    window.__componentMessages = {};
    window.addEventListener("message", (ev) => {
      const d = ev.data;
      if (d && d.isStreamlitMessage) window.__componentMessages[d.type] = (window.__componentMessages[d.type] || 0) + 1;
    });
  }
})();
"""


def page_activity(page: Any, frame: Any) -> dict[str, Any]:
    """Counters of :data:`ACTIVITY_COUNTER_JS`: rAF calls of the map ``frame`` and of the top page, messages."""
    return {
        "map_raf": frame.evaluate("() => window.__rafCalls"),
        "page_raf": page.evaluate("() => window.__rafCalls"),
        "messages": page.evaluate("() => ({...window.__componentMessages})"),
        "t": time.perf_counter(),
    }


def activity_rates(before: dict[str, Any], after: dict[str, Any]) -> dict[str, Any]:
    """Per second between two :func:`page_activity` readings (messages as counts)."""
    dt = max(after["t"] - before["t"], 1e-9)
    msgs = {k: n - before["messages"].get(k, 0) for k, n in after["messages"].items()}
    return {
        "seconds": dt,
        "map_raf_per_s": (after["map_raf"] - before["map_raf"]) / dt,
        "page_raf_per_s": (after["page_raf"] - before["page_raf"]) / dt,
        "messages": {k: n for k, n in msgs.items() if n},
    }


def wait_idle(page: Any, timeout_s: float = 60.0) -> None:
    """Wait until Streamlit has no script run in progress (its status widget is gone) and redraws settle."""
    page.wait_for_function(
        "() => !document.querySelector(\"[data-testid='stStatusWidget']\")", timeout=timeout_s * 1000
    )
    page.wait_for_timeout(1500)


# ----------------------------------------------------------------------------- light websocket client
@dataclass
class RunResult:
    """One script run as the client saw it (times from sending the BackMsg, seconds)."""

    status: int | None = None
    t_first: float | None = None  # first message of the run
    t_route: float | None = None  # the first map delta (the new route; its legs may follow in a rerun)
    t_map: float | None = None  # the last map delta (the state the run ends with)
    t_done: float | None = None  # script_finished
    bytes_in: int = 0
    messages: int = 0
    map_bytes: int = 0  # size of the map component's delta
    base_bytes: int = 0  # base layers fetched after it (0 when the client already held them; never in the delta)
    t_base: float | None = None  # when the base layers file had arrived (None: held already)


@dataclass
class LightSession:
    """One dashboard session over ``ws://host/_stcore/stream``."""

    base_url: str
    query: str = ""
    map_key: str = "ice_map"
    elements: dict[tuple[int, ...], Any] = field(default_factory=dict)
    widgets: dict[str, Any] = field(default_factory=dict)  # widget id -> WidgetState proto
    cache: dict[str, Any] = field(default_factory=dict)  # hash -> cacheable ForwardMsg
    page_hash: str = ""
    held_bases: list[str] = field(default_factory=list)
    runs: int = 0
    fragments: dict[str, str] = field(default_factory=dict)  # widget id -> id of the fragment that drew it

    def __post_init__(self) -> None:
        self._ws: Any = None
        self._reader: asyncio.Task[None] | None = None
        self._run: RunResult | None = None
        self._t0 = 0.0
        self._done = asyncio.Event()
        self._stale: set[tuple[int, ...]] = set()
        self.connect_s = 0.0

    # -------------------------------------------------------------- connection
    async def open(self) -> RunResult:
        """Connect and run the app once (the page load); returns the first run's result."""
        from websockets.asyncio.client import connect

        url = self.base_url.replace("http://", "ws://") + "/_stcore/stream"
        t = time.perf_counter()
        self._ws = await connect(url, subprotocols=["streamlit"], origin=self.base_url, max_size=None,
                                 compression=None, open_timeout=60, ping_interval=None)
        self.connect_s = time.perf_counter() - t
        self._reader = asyncio.create_task(self._read())
        return await self.rerun()

    async def close(self) -> None:
        """Close the websocket."""
        if self._reader is not None:
            self._reader.cancel()
            with contextlib.suppress(asyncio.CancelledError, Exception):
                await self._reader
        if self._ws is not None:
            await self._ws.close()

    # -------------------------------------------------------------- script runs
    async def rerun(self, timeout_s: float = 120.0, *, fragment: str = "") -> RunResult:
        """Send ``rerun_script`` with the current widget states and wait for the run to finish.

        ``fragment``: the id of the fragment to rerun alone (what the browser sends when a widget
        inside an ``st.fragment`` changes); "" reruns the page.
        """
        from streamlit.proto.BackMsg_pb2 import BackMsg

        msg = BackMsg()
        cs = msg.rerun_script
        cs.query_string = self.query
        cs.page_script_hash = self.page_hash
        cs.fragment_id = fragment
        cs.widget_states.widgets.extend(self.widgets.values())
        cs.cached_message_hashes.extend(self.cache)
        self._run = RunResult()
        self._stale = set(self.elements)
        self._done.clear()
        self._t0 = time.perf_counter()
        await self._ws.send(msg.SerializeToString())
        await asyncio.wait_for(self._done.wait(), timeout_s)
        self.runs += 1
        run = self._run
        await self._fetch_base(run)
        return run

    async def change(self, widget_id: str, timeout_s: float = 120.0) -> RunResult:
        """Rerun after a change of ``widget_id`` (its fragment alone when it is in one, as the browser does)."""
        return await self.rerun(timeout_s, fragment=self.fragments.get(widget_id, ""))

    async def _fetch_base(self, run: RunResult) -> None:
        """Fetch the map's base layers over HTTP when this client does not hold them, as the map frame does."""
        comp = self.component(self.map_key)
        if comp is None:
            return
        args = json.loads(comp.json_args)
        key, url = args.get("base_key"), args.get("base_url")
        if not url or key in self.held_bases:
            return
        full = f"{self.base_url}/component/ui.deckmap.deckmap/{url}"

        def get() -> int:
            with urllib.request.urlopen(full, timeout=60) as r:
                return len(r.read())

        run.base_bytes = await asyncio.to_thread(get)
        run.t_base = time.perf_counter() - self._t0
        self.held_bases = [*self.held_bases[-3:], key]

    async def _read(self) -> None:
        from streamlit.proto.ForwardMsg_pb2 import ForwardMsg

        async for raw in self._ws:
            t = time.perf_counter() - self._t0
            fm = ForwardMsg()
            fm.ParseFromString(raw)
            run = self._run
            if run is not None:
                run.bytes_in += len(raw)
                run.messages += 1
                if run.t_first is None:
                    run.t_first = t
            kind = fm.WhichOneof("type")
            if kind == "ref_hash":
                cached = self.cache.get(fm.ref_hash)
                if cached is None:
                    continue
                path = tuple(fm.metadata.delta_path)
                fm = cached
                kind = "delta"
            else:
                path = tuple(fm.metadata.delta_path)
                if fm.metadata.cacheable and fm.hash:
                    self.cache[fm.hash] = fm
            if kind == "delta" and fm.delta.WhichOneof("type") == "new_element":
                el = fm.delta.new_element
                self.elements[path] = el
                self._stale.discard(path)
                kind_el = el.WhichOneof("type")
                wid = getattr(getattr(el, kind_el), "id", "") if kind_el else ""
                if wid and fm.delta.fragment_id:
                    self.fragments[wid] = fm.delta.fragment_id
                is_map = el.WhichOneof("type") == "component_instance" and el.component_instance.id.endswith(
                    self.map_key
                )
                if run is not None and is_map:
                    run.t_route = t if run.t_route is None else run.t_route
                    run.t_map = t
                    run.map_bytes = len(raw)
            elif kind == "navigation":
                default = next((p.page_script_hash for p in fm.navigation.app_pages if p.is_default), "")
                self.page_hash = self.page_hash or fm.navigation.page_script_hash or default
            elif kind == "new_session" and not self.page_hash:
                self.page_hash = fm.new_session.page_script_hash
            elif kind == "script_finished" and run is not None:
                run.status = int(fm.script_finished)
                run.t_done = t
                if fm.script_finished == 0:  # a full run: what it did not draw is gone
                    for p in self._stale:
                        self.elements.pop(p, None)
                if fm.script_finished != 2:  # FINISHED_EARLY_FOR_RERUN: another run follows
                    self._done.set()

    # -------------------------------------------------------------- widgets and elements
    def _of_type(self, kind: str) -> list[Any]:
        return [getattr(el, kind) for _, el in sorted(self.elements.items()) if el.WhichOneof("type") == kind]

    def widget_id(self, kind: str, key: str) -> str:
        """The id of the widget of type ``kind`` whose user key is ``key`` (ids end in ``-<key>``)."""
        for w in self._of_type(kind):
            if w.id.endswith(f"-{key}"):
                return str(w.id)
        msg = f"no {kind} with key {key!r} on the page"
        raise KeyError(msg)

    def set_slider(self, key: str, value: float) -> str:
        """Set a slider's value (sent with the next rerun); returns the widget id."""
        from streamlit.proto.WidgetStates_pb2 import WidgetState

        ws = WidgetState(id=self.widget_id("slider", key))
        ws.double_array_value.data.append(float(value))
        self.widgets[ws.id] = ws
        return str(ws.id)

    def set_choice(self, kind: str, key: str, label: str) -> str:
        """Pick ``label`` (the option as shown) in a selectbox, radio or segmented control; returns the widget id."""
        from streamlit.proto.WidgetStates_pb2 import WidgetState

        ws = WidgetState(id=self.widget_id(kind, key))
        if kind == "button_group":
            ws.string_array_value.data.append(label)
        else:
            ws.string_value = label
        self.widgets[ws.id] = ws
        return str(ws.id)

    def set_json(self, widget_id: str, value: Any) -> None:
        """Set a JSON-valued widget (a component)."""
        from streamlit.proto.WidgetStates_pb2 import WidgetState

        self.widgets[widget_id] = WidgetState(id=widget_id, json_value=json.dumps(value))

    def component(self, key: str) -> Any:
        """The component instance whose key is ``key`` (None when not on the page)."""
        for c in self._of_type("component_instance"):
            if c.id.endswith(key):
                return c
        return None

    def map_args(self) -> dict[str, Any]:
        """JSON args of the map component of the last run."""
        comp = self.component(self.map_key)
        return {} if comp is None else json.loads(comp.json_args)

    def metric(self, label: str) -> str | None:
        """Body of the first metric tile called ``label``."""
        return next((m.body for m in self._of_type("metric") if m.label == label), None)

    def errors(self) -> list[str]:
        """Texts of the error alerts on the page."""
        return [a.body for a in self._of_type("alert") if a.format == 1]
