"""arctic_core: H3 Arctic ship routing on CMEMS sea ice, the paper's CQM model and certified-optimal routes."""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("arctic-route-planner")
except PackageNotFoundError:  # pragma: no cover - running from a source tree without install
    __version__ = "0.0.0+source"

__all__ = ["__version__"]
