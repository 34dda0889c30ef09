"""UI-only constants of the dashboard: named ports, time-limit range, map sizes (weight ranges live in config.py)."""

from __future__ import annotations

#: Named places a planner can pick as start or goal: name -> (lat, lng) in degrees (WGS84).
#: Harbour positions; the route snaps them to the nearest sea cell of the grid.
PORTS: dict[str, tuple[float, float]] = {
    "Bering Strait": (65.90, -169.00),
    "Provideniya": (64.42, -173.23),
    "Anadyr": (64.73, 177.51),
    "Pevek": (69.70, 170.31),
    "Tiksi": (71.64, 128.87),
    "Khatanga Gulf (Nordvik)": (73.98, 112.00),
    "Dikson": (73.51, 80.55),
    "Sabetta": (71.27, 72.07),
    "Kharasavey": (71.16, 66.82),
    "Varandey": (68.82, 58.00),
    "Murmansk": (68.97, 33.08),
    "Nome": (64.50, -165.41),
}

#: Solver time limit slider (seconds).
TIME_LIMIT_S = {"min": 1, "max": 600, "step": 1, "value": 30}

#: H3 resolutions offered in the sidebar (the core supports 3..7; 5 is the paper's; 3 is not offered).
RESOLUTIONS = (4, 5, 6, 7)  # res 3: the presets' start/goal lie 189-246 km from a sea cell (the CLI refuses it too)
DEFAULT_RES = 5

#: Map height in pixels (fits a 1366x768 laptop with the header).
MAP_HEIGHT_PX = 560

#: Map projections: key -> label.
VIEWS = {"globe": "Globe (no Mercator stretch)", "flat": "Flat (Web Mercator)"}
DEFAULT_VIEW = "globe"

#: Runs kept per session before the oldest is dropped.
MAX_RUNS = 12

#: Upload size limit for ice files (MB), also set in .streamlit/config.toml.
MAX_UPLOAD_MB = 400
