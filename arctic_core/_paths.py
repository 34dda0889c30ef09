"""Where the tool keeps files: the user cache directory and the package's data directory (one definition each)."""

from __future__ import annotations

import importlib.resources
import os
from pathlib import Path


def cache_dir() -> Path:
    """The user cache directory: ``$ARCTIC_ROUTE_CACHE`` if set, else ``~/.cache/arctic-route`` (created if needed)."""
    env = os.environ.get("ARCTIC_ROUTE_CACHE")
    path = Path(env).expanduser() if env else Path.home() / ".cache" / "arctic-route"
    path.mkdir(parents=True, exist_ok=True)
    return path


def assets_dir() -> Path:
    """The package data directory ``arctic_core/assets`` (offline land layer, preset sea cells, vessels, schemas).

    Read through ``importlib.resources``, so it is the same for a source checkout, an editable
    install and a wheel (the repository's top-level ``assets`` is a link to it).
    """
    return Path(str(importlib.resources.files("arctic_core") / "assets"))
