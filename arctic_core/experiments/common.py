"""Shared plumbing of the suite: run metadata (machine, versions, seeds, date), result files, progress, tables."""

from __future__ import annotations

import csv
import datetime as dt
import importlib.metadata
import json
import logging
import os
import platform
import statistics
import subprocess
from collections.abc import Sequence
from pathlib import Path
from typing import Any

log = logging.getLogger("benchmarks")

ROOT = Path(__file__).resolve().parent


def results_dir() -> Path:
    """Default results folder: the checkout's ``benchmarks/results/`` when run from a source checkout, else cwd."""
    checkout = ROOT.parents[1]
    if (checkout / "pyproject.toml").is_file() and (checkout / "benchmarks").is_dir():
        return checkout / "benchmarks" / "results"
    return Path.cwd()


PACKAGES = (
    "numpy",
    "scipy",
    "dimod",
    "dwave-samplers",
    "dwave-system",
    "gurobipy",
    "docplex",
    "cplex",
    "pyscipopt",
    "plotly",
    "h3",
    "streamlit",
)


def setup_logging(level: int = logging.INFO) -> None:
    """Progress lines on stderr (``HH:MM:SS bench: ...``)."""
    root = logging.getLogger()
    if not root.handlers:
        root.addHandler(logging.StreamHandler())
    for h in root.handlers:
        h.setFormatter(logging.Formatter("%(asctime)s %(name)s: %(message)s", "%H:%M:%S"))
    root.setLevel(level)
    for noisy in ("gurobipy", "docplex", "dwave", "numba", "matplotlib"):
        logging.getLogger(noisy).setLevel(logging.WARNING)


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _git() -> dict[str, Any]:
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True, timeout=5, check=False
        ).stdout.strip()
        dirty = (
            subprocess.run(
                ["git", "status", "--porcelain"], cwd=ROOT, capture_output=True, text=True, timeout=5, check=False
            ).stdout.strip()
            != ""
        )
    except (OSError, subprocess.SubprocessError):
        return {}
    return {"commit": head, "dirty": dirty}


def versions() -> dict[str, str]:
    """Installed versions of the packages that matter for the numbers."""
    out = {"python": platform.python_version()}
    for p in PACKAGES:
        try:
            out[p] = importlib.metadata.version(p)
        except importlib.metadata.PackageNotFoundError:
            out[p] = "not installed"
    return out


def machine() -> dict[str, Any]:
    """Host facts, including the load when the run started (the machine is shared)."""
    try:
        load = list(os.getloadavg())
    except OSError:
        load = []
    return {
        "host": platform.node(),
        "platform": platform.platform(),
        "cpu": _cpu_model(),
        "cpus": os.cpu_count(),
        "loadavg_1_5_15": [round(x, 2) for x in load],
    }


def uptime() -> str:
    """``uptime``'s line (load averages over 1, 5 and 15 minutes), recorded beside timings on a shared machine."""
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "load average: " + ", ".join(f"{x:.2f}" for x in os.getloadavg())


def settings(modes: dict[str, dict[str, Any]], /, *, quick: bool, **overrides: Any) -> dict[str, Any]:
    """The quick or full settings of an experiment (``modes``) with the overrides that are not None (new keys last)."""
    return {**modes["quick" if quick else "full"], **{k: v for k, v in overrides.items() if v is not None}}


def metadata(experiment: str, *, quick: bool, seeds: Sequence[int], settings: dict[str, Any]) -> dict[str, Any]:
    """Everything needed to interpret (and rerun) a result file."""
    return {
        "experiment": experiment,
        "mode": "quick" if quick else "full",
        "date_utc": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        "seeds": list(seeds),
        "settings": settings,
        "machine": machine(),
        "versions": versions(),
        "git": _git(),
    }


def write_results(
    name: str,
    rows: Sequence[dict[str, Any]],
    meta: dict[str, Any],
    *,
    out_dir: Path | None = None,
    extra: dict[str, Any] | None = None,
) -> tuple[Path, Path]:
    """``<name>.csv`` (rows) and ``<name>.json`` (meta, rows, extra) in ``out_dir``."""
    d = Path(out_dir or results_dir())
    d.mkdir(parents=True, exist_ok=True)
    meta = {**meta, "machine_end": {"loadavg_1_5_15": [round(x, 2) for x in os.getloadavg()]}}
    cols: list[str] = []
    for r in rows:
        cols += [k for k in r if k not in cols]
    p_csv = d / f"{name}.csv"
    with p_csv.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: _cell(r.get(k)) for k in cols})
    p_json = d / f"{name}.json"
    p_json.write_text(json.dumps({"meta": meta, "rows": list(rows), **(extra or {})}, indent=1, default=_jsonable))
    log.info("wrote %s and %s", p_csv, p_json)
    return p_csv, p_json


def _cell(v: Any) -> Any:
    if v is None:
        return ""
    if isinstance(v, float):
        return round(v, 6)
    if isinstance(v, (list, tuple, dict)):
        return json.dumps(v, default=_jsonable)
    return v


def _jsonable(v: Any) -> Any:
    try:
        import numpy as np

        if isinstance(v, np.generic):
            return v.item()
        if isinstance(v, np.ndarray):
            return v.tolist()
    except ImportError:  # pragma: no cover
        pass
    return str(v)


def load_results(name: str, out_dir: Path | None = None) -> dict[str, Any] | None:
    """The JSON of the latest run of ``name``, or None when there is none."""
    p = Path(out_dir or results_dir()) / f"{name}.json"
    if not p.is_file():
        return None
    return json.loads(p.read_text())


def median(xs: Sequence[float | None]) -> float | None:
    """Median of the non-None values, None if there are none."""
    v = [x for x in xs if x is not None]
    return statistics.median(v) if v else None


def fmt(v: Any, digits: int = 4) -> str:
    """Table cell text."""
    if v is None or v == "":
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if abs(v) >= 1e5:
            return f"{v:,.0f}"
        return f"{v:.{digits}f}".rstrip("0").rstrip(".") if abs(v) < 1e4 else f"{v:.1f}"
    return str(v)


def text_table(rows: Sequence[dict[str, Any]], cols: Sequence[str], *, title: str = "") -> str:
    """A plain monospace table of ``cols``."""
    cells = [[fmt(r.get(c)) for c in cols] for r in rows]
    width = [max(len(c), *(len(x[i]) for x in cells)) if cells else len(c) for i, c in enumerate(cols)]
    lines = [title] if title else []
    lines.append("  ".join(c.ljust(w) for c, w in zip(cols, width, strict=True)))
    lines += ["  ".join(x.ljust(w) for x, w in zip(line, width, strict=True)) for line in cells]
    return "\n".join(lines)


def md_table(rows: Sequence[dict[str, Any]], cols: Sequence[str]) -> str:
    """The same as a Markdown table."""
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    out += ["| " + " | ".join(fmt(r.get(c)) for c in cols) + " |" for r in rows]
    return "\n".join(out)


def solver_status(backends: Sequence[str]) -> list[dict[str, str]]:
    """Which back ends can run here and, if not, why (no token, package missing...)."""
    from arctic_core.solvers import unavailable_reason

    return [{"backend": b, "available": not unavailable_reason(b), "reason": unavailable_reason(b)} for b in backends]


def stream_suite(args: Sequence[str], *, cwd: Path | None = None) -> Any:
    """Run ``python -m arctic_core.experiments ARGS`` in a child; yield its progress lines, then its return code.

    Used by the dashboard page; the child writes the result files itself.
    """
    import sys

    proc = subprocess.Popen(
        [sys.executable, "-m", "arctic_core.experiments", *args],
        cwd=cwd,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        bufsize=1,
    )
    if proc.stderr is None:  # pragma: no cover - stderr=PIPE always gives a stream
        raise RuntimeError("no stderr pipe")
    for line in proc.stderr:
        yield line.rstrip("\n")
    yield proc.wait()
