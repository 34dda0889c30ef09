"""Sweep speed-up from 1 to N Dask workers (and the three ways of sharing the graph), with the time of every phase."""
#
# .venv/bin/python benchmarks/bench_sweep.py                 # res 5: 200 routes, res 6: 50 routes (nsr corridor)
# .venv/bin/python benchmarks/bench_sweep.py --quick         # 40 + 10 routes, a smoke run
# .venv/bin/python benchmarks/bench_sweep.py --workers 1,2,3 --shares warm,plugin,scatter
#
# Each configuration runs the same sweep (ice class x day x W_thick [x objective]) with the exact solver:
# ``serial`` in this process, then a fresh LocalCluster (processes, 1 thread each, 127.0.0.1) per worker
# count and share mode. Phases: cluster start, prepare (graph + features built once here, filling the disk
# cache), share (plugin set-up on every worker / scatter), tasks (first submit to last result), and the
# sum over tasks of build (costs, ship), solve and task time; ``overhead_s`` = workers x tasks_s - sum(task_s)
# is what the workers spent not running a task (scheduling, transfer, idle at the tail); ``first_task_s`` is
# the mean first task per worker (imports, graph and features from the disk cache, numba's cached kernels).
# The configurations run in ``--repeat`` interleaved rounds and the summary keeps each one's best round
# (the box is shared: ``load1`` is the 1-minute load average around the run). Writes
# ``benchmarks/results/sweep.json`` (machine, versions, settings, summary, every row) and ``sweep.csv`` (summary).


from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import pickle
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results"

CASES = {
    5: ["ice_class=PC3,PC4,PC5,PC7", "date=all", "W_thick=0.5,1,2,4,8", "objective=paper,time"],  # 200
    6: ["ice_class=PC3,PC5", "date=all", "W_thick=0.5,1,2,4,8"],  # 50
}
QUICK = {5: ["ice_class=PC3,PC5", "date=all", "W_thick=0.5,2", "objective=paper,time"],  # 40
         6: ["ice_class=PC3", "date=all", "W_thick=1,4"]}  # 10


def sweep_spec(res: int, preset: str, quick: bool) -> Any:
    from arctic_core.pipeline import RouteRequest
    from arctic_core.sweep import build_spec, parse_vary

    axes = (QUICK if quick else CASES)[res]
    return build_spec(RouteRequest(preset=preset, res=res, vessel="arc7-lng"), [parse_vary(a) for a in axes])


def measure(spec: Any, workers: int, share: str, reference: Any) -> dict[str, Any]:
    """One configuration: wall, phases, per-task sums, worker overhead, and equality with the serial table."""
    import pandas as pd

    from arctic_core.sweep import comparable, run_sweep

    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    r = run_sweep(spec, workers=workers, share=share, conventional=False)
    wall = time.perf_counter() - t0
    t = r.table
    ok = ~t["status"].isin(["error", "no_route"])
    n_w = max(workers, 1)
    tasks_s = r.phases.get("tasks_s", 0.0)
    first = t.sort_values("started").groupby("worker").head(1)["task_s"] if workers else t["task_s"].head(1)
    row = {
        "workers": workers, "share": share if workers else "-", "routes": int(ok.sum()), "runs": len(t),
        "wall_s": wall, "cluster_s": r.phases.get("cluster_s", 0.0), "prepare_s": r.phases["prepare_s"],
        "share_s": r.phases.get("share_s", 0.0), "tasks_s": tasks_s,
        "sum_build_s": float(t["build_s"].sum()), "sum_solve_s": float(t["solve_s"].sum()),
        "sum_task_s": float(t["task_s"].sum()), "sum_cpu_s": float(t["cpu_s"].sum()),
        "first_task_s": float(first.mean()),
        "median_task_s": float(t["task_s"].median()),
        "overhead_s": n_w * tasks_s - float(t["task_s"].sum()) if workers else 0.0,
        "load1_before": round(load0, 2), "load1_after": round(os.getloadavg()[0], 2),
    }
    if reference is not None:
        try:
            pd.testing.assert_frame_equal(comparable(reference), comparable(t))
            row["equal_to_serial"] = True
        except AssertionError:
            row["equal_to_serial"] = False
    return {"row": row, "table": t}


def summarise(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per (res, workers, share): the repetition with the fewest task seconds, and speed-ups against serial."""
    best: dict[tuple[Any, ...], dict[str, Any]] = {}
    for r in rows:
        k = (r["res"], r["workers"], r["share"])
        if k not in best or r["tasks_s"] < best[k]["tasks_s"]:
            best[k] = r
    out = []
    for (res, _, _), r in best.items():
        ref, one = best[(res, 0, "-")], best.get((res, 1, "warm"))
        out.append({**{k: v for k, v in r.items() if k not in ("load1_before", "load1_after")},
                    "load1": round((r["load1_before"] + r["load1_after"]) / 2, 2),
                    "speedup": ref["tasks_s"] / r["tasks_s"], "speedup_wall": ref["wall_s"] / r["wall_s"],
                    "speedup_vs_1": one["tasks_s"] / r["tasks_s"] if one and r["workers"] else None})
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--preset", default="nsr")
    p.add_argument("--res", default="5,6", help="resolutions (default 5,6)")
    p.add_argument("--workers", default="1,2", help="worker counts (default 1,2: this box has 2 cores)")
    p.add_argument("--shares", default="warm,plugin,scatter", help="share modes measured at the largest count")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--repeat", type=int, default=2, help="rounds of every configuration; the best is kept (2)")
    p.add_argument("--out", default=str(OUT / "sweep.json"))
    args = p.parse_args(argv)

    from arctic_core.sweep.run import load_stages, scenario_key

    counts = [int(x) for x in args.workers.split(",")]
    shares = args.shares.split(",")
    configs = [(0, "warm"), *((n, "warm") for n in counts), *((max(counts), s) for s in shares if s != "warm")]
    rows: list[dict[str, Any]] = []
    for res in (int(x) for x in args.res.split(",")):
        spec = sweep_spec(res, args.preset, args.quick)
        t = time.perf_counter()
        stages = load_stages(scenario_key(spec.base))
        base = {"res": res, "preset": args.preset, "cells": int(stages.graph.n_nodes),
                "stages_mb": round(len(pickle.dumps(stages, protocol=5)) / 1e6, 1),
                "stages_build_s": time.perf_counter() - t}
        reference = None
        for rep in range(args.repeat):  # rounds interleave the configurations, so load drifts hit all alike
            for n, share in configs:
                m = measure(spec, n, share, reference)
                reference = m["table"] if reference is None else reference
                rows.append({**base, "rep": rep, **m["row"]})
                print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    summary = summarise(rows)
    write(args, rows, summary)
    return 0


def write(args: argparse.Namespace, rows: list[dict[str, Any]], summary: list[dict[str, Any]]) -> None:
    """The JSON (meta, summary, rows) and the CSV summary; the Markdown table on stdout."""
    from arctic_core.experiments import common

    meta = common.metadata("sweep", quick=args.quick, seeds=[], settings={
        "preset": args.preset, "axes": {str(k): v for k, v in (QUICK if args.quick else CASES).items()},
        "solver": "exact", "vessel": "arc7-lng", "cluster": "LocalCluster(processes, 1 thread/worker, 127.0.0.1)"})
    meta["date_utc"] = dt.datetime.now(dt.UTC).isoformat(timespec="seconds")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"meta": meta, "summary": summary, "rows": rows}, indent=1, default=str))
    import pandas as pd

    pd.DataFrame(summary).to_csv(out.with_suffix(".csv"), index=False)
    cols = ["res", "workers", "share", "routes", "wall_s", "cluster_s", "share_s", "tasks_s", "speedup_vs_1",
            "speedup", "speedup_wall", "sum_build_s", "sum_solve_s", "sum_cpu_s", "first_task_s", "overhead_s", "load1"]
    print(common.md_table(summary, cols))
    print(f"wrote {out} and {out.with_suffix('.csv')}")


if __name__ == "__main__":
    sys.exit(main())
