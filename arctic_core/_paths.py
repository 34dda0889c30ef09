"""Where the tool keeps files: the user cache directory and the package's data directory (one definition each)."""

from __future__ import annotations

import contextlib
import importlib.resources
import os
import tempfile
from pathlib import Path
from typing import Any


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


def write_npz(path: str | os.PathLike[str], *, compressed: bool = True, **arrays: Any) -> Path:
    """Write a numpy ``.npz`` atomically: a uniquely named temporary file in the same folder, then os.replace.

    Two processes building the same cache each write their own temporary file; readers see
    the old file or a whole new one. Raises OSError (the temporary file is removed).
    """
    import numpy as np

    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            (np.savez_compressed if compressed else np.savez)(fh, **arrays)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return target
