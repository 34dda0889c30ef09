"""One-shot CLI start-up: wall time of a warm `arctic-route route --preset small --json`, and what it imports.

Usage::

    .venv/bin/python benchmarks/bench_startup.py [--runs 5] [--args "route --preset small --json"]

The first run warms the caches (embedded scenario, features, numba's disk cache); the
median of the following ``--runs`` runs is reported with the machine's load, then the
ten slowest imports of one run (``python -X importtime``).
"""

from __future__ import annotations

import argparse
import os
import shlex
import statistics
import subprocess
import sys
import time
from pathlib import Path


def _cli() -> list[str]:
    exe = Path(sys.executable).with_name("arctic-route")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "arctic_core.cli"]


def wall_times(args: list[str], runs: int) -> list[float]:
    """Seconds per fresh process (after one warm-up run)."""
    subprocess.run([*_cli(), *args], capture_output=True, check=True, timeout=600)
    out = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run([*_cli(), *args], capture_output=True, check=True, timeout=600)
        out.append(time.perf_counter() - t0)
    return out


def slowest_imports(args: list[str], n: int = 10) -> list[tuple[float, str]]:
    """(cumulative seconds, module) of the slowest top-level imports of one run."""
    proc = subprocess.run([sys.executable, "-X", "importtime", "-m", "arctic_core.cli", *args], capture_output=True,
                          text=True, check=True, timeout=600)
    rows = []
    for line in proc.stderr.splitlines():
        if not line.startswith("import time:") or "|" not in line:
            continue
        _, cum, name = line.split(":", 1)[1].split("|")
        if cum.strip().isdigit() and name.startswith(" ") and not name.startswith("   "):  # depth 0 and 1
            rows.append((int(cum) / 1e6, name.strip()))
    return sorted(rows, reverse=True)[:n]


def main() -> int:
    """Print the table."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--args", default="route --preset small --json", help="the CLI arguments to time")
    a = p.parse_args()
    args = shlex.split(a.args)
    times = wall_times(args, a.runs)
    load = os.getloadavg()
    print(f"arctic-route {a.args}: median {statistics.median(times):.3f} s over {a.runs} runs "
          f"(min {min(times):.3f}, max {max(times):.3f}); load {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}, "
          f"{os.cpu_count()} cores")
    print("\nslowest imports (cumulative s):")
    for sec, name in slowest_imports(args):
        print(f"  {sec:6.3f}  {name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
