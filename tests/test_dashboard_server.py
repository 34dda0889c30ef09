"""The server scripts/run.sh starts (dashboard.py): at start it opens the planner's default link once, so the first
visitor's page already carries that link's first picture (ui/shell.warm_default_link); a warm-up that cannot reach
its server gives up with False instead of raising."""

from __future__ import annotations

import base64
import time
import urllib.request
from pathlib import Path

from browser_support import running_app, wait_healthy

from ui import shell


def test_the_default_links_first_visitor_gets_its_picture(tmp_path: Path) -> None:
    with running_app(log_path=tmp_path / "streamlit.log", warm_link=True) as (base, proc, _):
        wait_healthy(base, proc)
        deadline, cfg = time.monotonic() + 180, None
        while cfg is None and time.monotonic() < deadline:
            with urllib.request.urlopen(base + "/", timeout=30) as r:
                cfg = shell.config_in(r.read().decode("utf-8"))
            if cfg is None:
                time.sleep(1.0)
        assert cfg is not None, "the default link was not warmed: " + (tmp_path / "streamlit.log").read_text()[-2000:]
        assert base64.b64decode(str(cfg["data"]))[:4] == b"ARP1", "the page carries the preview file"
        with urllib.request.urlopen(f"{base}/{cfg['preview']}", timeout=30) as r:
            assert r.read()[:4] == b"ARP1", "the preview file is served too"
        with urllib.request.urlopen(base + "/?preset=small", timeout=30) as r:
            assert shell.config_in(r.read().decode("utf-8")) is None, "only the default link is warmed"


def test_a_warm_up_without_a_server_gives_up() -> None:
    t = time.monotonic()
    assert shell.warm_default_link("http://127.0.0.1:9", timeout_s=1.0) is False
    assert time.monotonic() - t < 15
