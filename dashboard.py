"""The dashboard's server: ``streamlit run dashboard.py`` (what ``scripts/run.sh`` starts).

Streamlit's own server (``st.App`` over the router ``app.py``) with one addition in front of it,
``ui.shell.PlannerShell``: the planner's page arrives with the first picture of its ice already in it
(for a link a session has opened before), so the ice is on screen while Streamlit's page loads.
At start the default link is opened once in the background, so even its first visitor gets that picture
(``ARCTIC_ROUTE_WARM_LINK=0`` turns this off). ``streamlit run app.py`` still works: the same dashboard
without either.
"""

from __future__ import annotations

import contextlib
import os
import threading
from collections.abc import AsyncIterator
from pathlib import Path
from typing import Any

from starlette.middleware import Middleware
from streamlit.starlette import App

from ui import shell


@contextlib.asynccontextmanager
async def _lifespan(_app: Any) -> AsyncIterator[None]:
    """At start, the planner's default link is opened once in the background (``ui.shell.warm_default_link``):
    the first visitor finds its corridor built and its first picture in the page. ``ARCTIC_ROUTE_WARM_LINK=0``
    turns that off."""
    if os.environ.get("ARCTIC_ROUTE_WARM_LINK", "1") != "0":
        from streamlit import config

        host = config.get_option("server.address") or "127.0.0.1"
        host = "127.0.0.1" if host in ("0.0.0.0", "::") else host  # a wildcard is not an address to dial
        host = f"[{host}]" if ":" in host else host  # an IPv6 literal
        base = f"http://{host}:{config.get_option('server.port')}"
        base_path = str(config.get_option("server.baseUrlPath") or "").strip("/")
        url = f"{base}/{base_path}" if base_path else base
        threading.Thread(target=shell.warm_default_link, args=(url,), name="warm-default-link", daemon=True).start()
    yield


app = App(str(Path(__file__).resolve().parent / "app.py"), middleware=[Middleware(shell.PlannerShell)],
          lifespan=_lifespan)
