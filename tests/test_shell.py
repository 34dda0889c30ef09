"""The planner's shell (ui/shell.py): links as keys, the overlay added to Streamlit's page, the ASGI middleware
in front of a real Starlette app, and the planner's first map recording its link's picture (AppTest)."""

from __future__ import annotations

import base64
from collections.abc import Iterator
from pathlib import Path

import pytest
from starlette.applications import Starlette
from starlette.middleware import Middleware
from starlette.middleware.gzip import GZipMiddleware
from starlette.responses import HTMLResponse, PlainTextResponse
from starlette.routing import Route
from starlette.testclient import TestClient

from ui import shell

PAGE = ("<!DOCTYPE html><html><head><meta charset='UTF-8' /><script type='module' src='./static/js/index.js'>"
        "</script></head><body><div id='root'></div>" + "<!-- padding -->" * 200 + "</body></html>")
PICTURE = {"view": {"initialViewState": {"latitude": 75.0, "longitude": 100.0, "zoom": 2}}, "height": 560}


@pytest.fixture(autouse=True)
def _clean() -> Iterator[None]:
    shell.forget_all()
    yield
    shell.forget_all()


def _client(base_path: str = "") -> TestClient:
    async def index(_request: object) -> HTMLResponse:
        return HTMLResponse(PAGE, headers={"Cache-Control": "public, max-age=60", "ETag": '"abc"'})

    async def text(_request: object) -> PlainTextResponse:
        return PlainTextResponse("not html")

    routes = [Route("/", index, methods=["GET", "POST"]), Route("/Compare", index), Route("/plain", text)]
    if base_path:
        routes.append(Route(f"/{base_path}/", index))
    app = Starlette(routes=routes, middleware=[Middleware(shell.PlannerShell, base_path=base_path),
                                               Middleware(GZipMiddleware, minimum_size=100)])
    return TestClient(app)


def _config(page: str) -> dict[str, object]:
    cfg = shell.config_in(page)
    assert cfg is not None, "no shell in the page"
    return cfg


def test_page_key_sorts_parameters_and_keeps_blank_ones() -> None:
    assert shell.page_key("b=2&a=1") == shell.page_key("?a=1&b=2") == "a=1&b=2"
    assert shell.page_key("preset=nsr&via=") == "preset=nsr&via="
    assert shell.page_key("") == ""
    assert shell.page_key("sea=depth%2Ccurrents") == "sea=depth,currents"


def test_inject_preloads_the_picture_and_puts_the_overlay_first_in_the_body() -> None:
    pic = {**PICTURE, "preview": "component/ui.deckmap.deckmap/maps/abc.bin"}
    out = shell.inject(PAGE.encode(), pic).decode()
    head, body = out.index("<head>"), out.index("<body>")
    preload = out.index('<link rel="preload" href="component/ui.deckmap.deckmap/maps/abc.bin" as="fetch"')
    assert head < preload < out.index("index.js") < body, "the preload comes before Streamlit's scripts"
    assert body < out.index('id="arctic-shell"') < out.index("id='root'")
    assert "window.ArcticPreview" in out and "__arcticShell" in out, "preview.js and shell.js are inlined"
    assert _config(out)["preview"] == pic["preview"]
    assert shell.inject(b"<html>no head</html>", pic) == b"<html>no head</html>"


def test_a_small_preview_goes_into_the_page_itself() -> None:
    shell.remember("a=1", "maps/abc.bin", PICTURE["view"], 560, data=b"ARP1" + bytes(100))
    pic = shell.picture_for("a=1")
    assert pic is not None and base64.b64decode(pic["data"]) == b"ARP1" + bytes(100)
    out = shell.inject(PAGE.encode(), pic).decode()
    assert 'rel="preload"' not in out, "nothing to fetch"
    assert base64.b64decode(_config(out)["data"]) == b"ARP1" + bytes(100)
    shell.remember("a=2", "maps/big.bin", PICTURE["view"], 560, data=bytes(shell.MAX_INLINE + 1))
    assert "data" not in shell.picture_for("a=2"), "a large preview is fetched, not inlined"


def test_overlay_config_cannot_close_its_script() -> None:
    pic = {**PICTURE, "preview": "maps/x.bin", "view": {"note": "</script><script>alert(1)</script>"}}
    out = shell.overlay_html(pic)
    assert "</script><script>alert(1)" not in out
    assert _config(out)["view"] == pic["view"]


def test_middleware_adds_the_picture_of_a_known_link_only() -> None:
    client = _client()
    plain = client.get("/?preset=nsr")
    assert plain.status_code == 200 and "arctic-shell" not in plain.text, "an unknown link: Streamlit's page"
    shell.remember(shell.page_key("preset=nsr"), "maps/abc.bin", PICTURE["view"], 560)
    got = client.get("/?preset=nsr", headers={"Accept-Encoding": "gzip"})
    assert got.status_code == 200
    assert _config(got.text) == {"preview": "component/ui.deckmap.deckmap/maps/abc.bin", **PICTURE}
    assert got.headers["cache-control"] == "no-cache", "a page with a link's picture is not cached"
    assert "etag" not in got.headers
    assert int(got.headers["content-length"]) == len(got.content)
    # other links, other pages, other methods and other content pass through unchanged
    assert "arctic-shell" not in client.get("/?preset=small").text
    assert "arctic-shell" not in client.get("/Compare?preset=nsr").text
    assert "arctic-shell" not in client.post("/?preset=nsr").text
    assert client.get("/plain").text == "not html"
    # the unchanged page still arrives compressed when asked
    raw = client.get("/?preset=small", headers={"Accept-Encoding": "gzip"})
    assert raw.headers.get("content-encoding") == "gzip"


def test_middleware_under_a_base_url_path() -> None:
    client = _client("arctic")
    shell.remember("", "maps/abc.bin", PICTURE["view"], 560)
    assert "arctic-shell" in client.get("/arctic/").text
    assert "arctic-shell" not in client.get("/").text, "the root is not the app's under a base path"


def test_links_remembered_least_recently_used_first() -> None:
    for i in range(shell.MAX_LINKS + 5):
        shell.remember(f"preset=p{i}", f"maps/{i}.bin", {}, 560)
    assert shell.picture_for("preset=p0") is None
    assert shell.picture_for(f"preset=p{shell.MAX_LINKS + 4}") is not None
    shell.picture_for("preset=p5")  # used: kept over older ones
    shell.remember("preset=new", "maps/new.bin", {}, 560)
    assert shell.picture_for("preset=p5") is not None and shell.picture_for("preset=p6") is None


def test_the_planners_first_map_records_its_links_picture() -> None:
    from apptest_support import run_app

    from ui import deckmap

    at = run_app("small", res="4")
    assert not at.exception
    pic = shell.picture_for(shell.page_key("preset=small&res=4"))
    assert pic is not None, "the planner's first map did not record its link"
    assert pic["preview"].startswith(shell.COMPONENT_URL + deckmap.MAPS_DIR + "/")
    served = deckmap._FOLDER[0] / pic["preview"][len(shell.COMPONENT_URL):]
    assert served.is_file(), "the file is served"
    assert pic["height"] > 0 and "initialViewState" in pic["view"]
    assert base64.b64decode(pic["data"]) == served.read_bytes(), "the page carries the file itself"
    before = dict(pic)
    at.run()  # a rerun of the same session records nothing new
    assert shell.picture_for(shell.page_key("preset=small&res=4")) == before


def test_a_session_opened_on_another_page_records_nothing() -> None:
    from apptest_support import APP
    from streamlit.testing.v1 import AppTest

    at = AppTest.from_file(APP, default_timeout=180)
    at.query_params["preset"] = "small"
    at.switch_page(str(Path(APP).parent / "pages" / "2_Compare.py"))
    at.run()
    assert not at.exception
    assert at.session_state[shell.FIRST_PAGE][0] != "", "opened on another page"
    at.switch_page(str(Path(APP).parent / "pages" / "1_Route_planner.py"))
    at.run()
    assert not at.exception
    assert any(c.proto.id.endswith("ice_map") for c in at.get("component_instance")), "the planner's map was drawn"
    assert shell.picture_for(shell.page_key("preset=small")) is None


class _Ctx:
    def __init__(self, query: str) -> None:
        self.query_string = query


@pytest.mark.parametrize(("runs", "recorded"), [
    ([("router", "a=1"), ("page", ""), ("nav", ""), ("map", "")], True),  # opened on the planner's link
    ([("page", ""), ("router", "a=1"), ("page", ""), ("nav", ""), ("map", "")], False),  # first run a page alone
    ([("router", "a=1"), ("nav", "Compare"), ("router", "a=1"), ("nav", ""), ("map", "")], False),  # another page
    ([("router", "a=1"), ("nav", ""), ("map", ""), ("router", "a=1"), ("nav", ""), ("map", "x")], True),
])
def test_only_a_session_opened_on_the_planner_records_its_first_map(
        monkeypatch: pytest.MonkeyPatch, runs: list[tuple[str, str]], recorded: bool) -> None:
    """The order of calls in a session's runs (router start, a page's own set-up, st.navigation's page, the map)."""
    import streamlit as st
    import streamlit.runtime.scriptrunner as sr

    state: dict[str, object] = {}
    monkeypatch.setattr(st, "session_state", state)
    for kind, arg in runs:
        if kind == "router":
            monkeypatch.setattr(sr, "get_script_run_ctx", lambda suppress_warning=False, q=arg: _Ctx(q))
            shell.router_run_starts()
        elif kind == "page":
            shell.page_run_starts()
        elif kind == "nav":
            shell.opened_on(arg)
        else:
            shell.note_first_picture(f"maps/{arg or 'first'}.bin", {"v": 1}, 560)
    got = shell.picture_for("a=1")
    assert (got is not None) == recorded
    if got is not None:
        assert got["preview"].endswith("maps/first.bin"), "only the session's first map is recorded"
