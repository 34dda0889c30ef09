"""Helpers for driving the dashboard in Debian's headless Chromium (browser test and dashboard benchmark)."""

from __future__ import annotations

import contextlib
import io
import logging
import math
import os
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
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
DECK_CANVAS = "[data-testid='stDeckGlJsonChart'] canvas"

log = logging.getLogger(__name__)


def free_port() -> int:
    """A free localhost TCP port."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def wait_healthy(base: str, proc: subprocess.Popen[bytes], timeout_s: float = 90.0) -> float:
    """Poll Streamlit's health endpoint until it answers ok; returns when it did (perf_counter)."""
    deadline = time.perf_counter() + timeout_s
    while time.perf_counter() < deadline:
        if proc.poll() is not None:
            msg = f"streamlit exited early with code {proc.returncode}"
            raise RuntimeError(msg)
        try:
            with urllib.request.urlopen(f"{base}/_stcore/health", timeout=1) as r:
                if r.status == 200:
                    return time.perf_counter()
        except OSError:
            pass
        time.sleep(0.05)
    msg = f"streamlit did not become healthy within {timeout_s} s"
    raise TimeoutError(msg)


@contextlib.contextmanager
def running_app(
    port: int | None = None, log_path: Path | None = None
) -> Iterator[tuple[str, subprocess.Popen[bytes], float]]:
    """Start ``streamlit run app.py`` on a free localhost port; yields (base URL, process, start time)."""
    port = port or free_port()
    cmd = [
        sys.executable,
        "-m",
        "streamlit",
        "run",
        str(ROOT / "app.py"),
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
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=out, stderr=subprocess.STDOUT, env={**os.environ})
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


def wait_map_drawn(page: Any, timeout_s: float = 60.0, min_fraction: float = 0.03) -> float:
    """Wait until the deck canvas shows ice hexagons; returns when (perf_counter)."""
    deadline = time.perf_counter() + timeout_s
    canvas = page.locator(DECK_CANVAS).first
    canvas.wait_for(state="visible", timeout=timeout_s * 1000)
    while time.perf_counter() < deadline:
        try:
            if ice_pixel_fraction(canvas.screenshot(timeout=5000)) >= min_fraction:
                return time.perf_counter()
        except Exception:
            pass
        time.sleep(0.1)
    msg = f"no ice hexagons drawn on the map within {timeout_s} s"
    raise TimeoutError(msg)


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


def wait_idle(page: Any, timeout_s: float = 60.0) -> None:
    """Wait until Streamlit has no script run in progress (its status widget is gone) and redraws settle."""
    page.wait_for_function(
        "() => !document.querySelector(\"[data-testid='stStatusWidget']\")", timeout=timeout_s * 1000
    )
    page.wait_for_timeout(1500)
