"""One voyage, two routers: ours (H3, exact) next to British Antarctic Survey's PolarRoute on the same NetCDF.

    .venv/bin/python benchmarks/bench_voyage.py --write-field /tmp/chukchi.nc      # the input only
    .venv/bin/python benchmarks/bench_voyage.py                                      # ours, res 5 6 7
    .venv/bin/python benchmarks/bench_voyage.py --peer-python /tmp/prvenv/bin/python  # and PolarRoute

The input is a synthetic Chukchi-Sea field written by this script (deterministic, seeded):
box 65-80N x 160E-160W on a 0.25 deg grid in the CMEMS layout (``siconc`` 0..1, ``sithick`` m on
``time, latitude, longitude``; longitudes 160..200, monotone, the way the Copernicus Marine toolkit
serves a window across 180) plus a CMEMS/TOPAZ-style ``mask`` (1 = ocean) rasterised from GSHHG
(the Arctic land pieces of ``arctic_core.grid.land``) so that PolarRoute, which has no land data of
its own, sees the same coast.
The voyage is 69.1,-166 (off Cape Lisburne) -> 69.6,164 (off the Kolyma). Ours runs as the console
script ``arctic-route route --json`` (one fresh process per resolution, like a user); PolarRoute runs
through ``benchmarks/peers/polarroute_run.py`` in its own virtualenv (see ``benchmarks/peers/README.md``).

Every route, of either tool, is measured here the same way: km by haversine (R = 6371 km) over its
waypoints, SIC mean/max sampled every <= 1 km along the great-circle legs between waypoints (bilinear
on the field), and km over land (GSHHG, same sampling); the geometry and the sampling live in
``benchmarks/peers/route_measures.py``, which the PolarRoute driver uses too. Writes
``benchmarks/results/voyage_peer.json`` and prints a Markdown table.
"""

from __future__ import annotations

import argparse
import datetime as dt
import hashlib
import json
import math
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

try:  # run as a script (benchmarks/ on sys.path) or as benchmarks.bench_voyage
    from peers.route_measures import R_KM, bilinear, densify, haversine_km, polyline_km
except ImportError:
    from benchmarks.peers.route_measures import R_KM, bilinear, densify, haversine_km, polyline_km

ROOT = Path(__file__).resolve().parents[1]
PEER_DRIVER = ROOT / "benchmarks" / "peers" / "polarroute_run.py"
DEFAULT_OUT = ROOT / "benchmarks" / "results" / "voyage_peer.json"
DEFAULT_CLI = Path(sys.executable).with_name("arctic-route")

#: (lat_min, lat_max, lng_min, lng_max), lng unwrapped across 180 (200 = 160W)
BOX = (65.0, 80.0, 160.0, 200.0)
GRID_DEG = 0.25
SEED = 20250214
DATE = dt.date(2024, 10, 15)  # autumn freeze-up (PolarRoute's density look-up: "au", 900 kg/m3)
START = (69.1, -166.0)
GOAL = (69.6, 164.0)


# ----------------------------------------------------------------------------- the field


def _smoothstep(lo: float, hi: float, x: np.ndarray) -> np.ndarray:
    t = np.clip((x - lo) / (hi - lo), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def land_mask(lat: np.ndarray, lng: np.ndarray) -> np.ndarray:
    """True where a point is on land: GSHHG, the same Arctic land pieces our grid stage uses (lng any convention)."""
    import shapely

    from arctic_core.grid.land import land_pieces

    lp = land_pieces()
    x = ((np.asarray(lng, dtype=np.float64) + 180.0) % 360.0) - 180.0
    pts = shapely.points(x.ravel(), np.asarray(lat, dtype=np.float64).ravel())
    hit = lp.tree.query(pts, predicate="intersects")
    land = np.zeros(pts.size, dtype=bool)
    land[np.unique(hit[0])] = True
    return land.reshape(np.shape(lat))


def make_chukchi_field(seed: int = SEED):  # -> xr.Dataset
    """The synthetic Chukchi field (see the module doc); same seed, same file."""
    from scipy import ndimage

    from arctic_core.data.scenario import to_cmems_dataset

    lat0, lat1, lng0, lng1 = BOX
    lat1d = np.linspace(lat0, lat1, round((lat1 - lat0) / GRID_DEG) + 1)
    lng1d = np.linspace(lng0, lng1, round((lng1 - lng0) / GRID_DEG) + 1)
    lat, lng = np.meshgrid(lat1d, lng1d, indexing="ij")
    rng = np.random.default_rng(seed)
    # smooth noise: plane waves of 250..900 km in a local east/north km frame (no seam: lng is unwrapped)
    x_km = R_KM * np.radians(lng - 180.0) * np.cos(np.radians(lat))
    y_km = R_KM * np.radians(lat - 72.0)

    def noise(n: int = 6) -> np.ndarray:
        ang = rng.uniform(0, 2 * np.pi, n)
        k = 2 * np.pi / rng.uniform(250.0, 900.0, n)
        ph = rng.uniform(0, 2 * np.pi, n)
        amp = rng.uniform(0.5, 1.0, n)
        amp /= np.sqrt(0.5 * np.sum(amp**2))
        return sum(a * np.sin(kk * (np.cos(t) * x_km + np.sin(t) * y_km) + p)
                   for a, kk, t, p in zip(amp, k, ang, ph, strict=True))

    n_edge, n_conc, n_h, n_my = noise(), noise(), noise(), noise()
    # ice edge ~72N, a tongue down to ~71N off Wrangel Island / Long Strait (179E)
    edge = 72.0 + 0.4 * np.sin(np.radians(lng - 160.0) * 9.0) - 1.0 * np.exp(-(((lng - 179.0) / 4.0) ** 2))
    edge = edge + 0.3 * n_edge
    d = lat - edge
    pack = _smoothstep(-1.0, 1.5, d)  # marginal ice zone ~2.5 deg wide
    conc = np.clip(pack * (0.92 + 0.05 * n_conc), 0.0, 0.99)
    h_fy = 0.3 + 0.9 * _smoothstep(0.0, 4.0, d) + 0.08 * n_h
    my = _smoothstep(76.5, 78.5, lat + 0.5 * n_my)  # multi-year ice in the north
    h_my = 2.2 + 0.6 * _smoothstep(78.0, 80.0, lat) + 0.15 * n_h
    thick = pack * ((1 - my) * h_fy + my * h_my)
    # two floes south of the edge, near the voyage
    for f_lat, f_lng, r_km, f_c, f_h in ((69.9, 186.5, 55.0, 0.75, 0.9), (70.45, 170.0, 45.0, 0.65, 0.7)):
        g = np.exp(-((haversine_km(lat, lng, f_lat, f_lng) / r_km) ** 2))
        conc = np.maximum(conc, f_c * g)
        thick = np.maximum(thick, f_h * g)
    # open water along the Siberian and Alaskan coasts: no ice within ~20 km of land, full field from ~70 km
    land = land_mask(lat, lng)
    dy = R_KM * np.radians(GRID_DEG)
    dist_km = ndimage.distance_transform_edt(~land, sampling=(dy, dy * math.cos(math.radians(72.0))))
    coast = _smoothstep(20.0, 70.0, dist_km)
    conc = np.where(land, 0.0, conc * coast)
    thick = np.where(conc > 0.005, np.clip(thick * coast, 0.05, None), 0.0)
    conc = np.where(conc > 0.005, conc, 0.0)
    ds = to_cmems_dataset(lat1d, lng1d, {"siconc": conc[None], "sithick": thick[None]}, [DATE], {
        "title": "bench_voyage synthetic Chukchi field (synthetic, NOT real data)",
        "source": "benchmarks/bench_voyage.py make_chukchi_field",
        "seed": int(seed),
        "comment": "box 65-80N 160E-160W (longitudes 160..200), 0.25 deg; mask from GSHHG (arctic_core.grid.land)",
    })
    ds["mask"] = (("latitude", "longitude"), (~land).astype(np.int8),
                  {"long_name": "land-sea mask", "flag_values": "0, 1", "flag_meanings": "land ocean"})
    ds["mask"].encoding = {"dtype": "int8"}
    return ds


def write_field(path: str | Path, seed: int = SEED) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        make_chukchi_field(seed).to_netcdf(tmp, engine="netcdf4", format="NETCDF4")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


class Field:
    """Bilinear sampling of the written file's ``siconc`` (first day), any longitude convention."""

    def __init__(self, path: str | Path):
        import xarray as xr

        with xr.open_dataset(path) as ds:
            self.lat = ds["latitude"].values.astype(np.float64)
            self.lng = ds["longitude"].values.astype(np.float64)
            self.sic = np.nan_to_num(ds["siconc"].isel(time=0).values.astype(np.float64), nan=0.0)

    def sample(self, lat: np.ndarray, lng: np.ndarray) -> np.ndarray:
        return bilinear(self.lat, self.lng, self.sic, lat, lng)


def route_metrics(pts: list[tuple[float, float]], field: Field) -> dict[str, Any]:
    """The same measures for any route given as (lat, lng) waypoints."""
    lat, lng, w = densify(pts)
    sic = field.sample(lat, lng)
    on_land = land_mask(lat, lng)
    return {
        "km": round(polyline_km(pts), 1),
        "waypoints": len(pts),
        "sic_mean": round(float(np.sum(sic * w) / np.sum(w)), 4),
        "sic_max": round(float(sic.max()), 4),
        "km_over_land": round(float(np.sum(w[on_land])), 1),
        "gc_km_ends": round(float(haversine_km(pts[0][0], pts[0][1], pts[-1][0], pts[-1][1])), 1),
    }


# ----------------------------------------------------------------------------- ours


def _cpu_children() -> float:
    """User + system CPU seconds of finished child processes (robust to other load on the machine)."""
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def write_aoi(path: Path) -> Path:
    """The box as a GeoJSON polygon (lng in -180..180; the jump at 180 marks the crossing)."""
    lat0, lat1, lng0, lng1 = BOX
    south = [(x, lat0) for x in np.arange(lng0, lng1 + 1e-9, 5.0)]
    north = [(x, lat1) for x in np.arange(lng1, lng0 - 1e-9, -5.0)]
    ring = [[float(((x + 180.0) % 360.0) - 180.0), float(y)] for x, y in south + north]
    ring.append(ring[0])
    fc = {"type": "FeatureCollection", "features": [{
        "type": "Feature", "properties": {"name": "chukchi-bench 65-80N 160E-160W"},
        "geometry": {"type": "Polygon", "coordinates": [ring]}}]}
    path.write_text(json.dumps(fc))
    return path


def _legs_info(summary: dict[str, Any]) -> dict[str, Any]:
    """The leg/voyage keys of ``route --json`` when present (leg simplification and vessel models are new)."""
    out: dict[str, Any] = {}
    legs = summary.get("legs")
    if isinstance(legs, int):
        out["legs"] = legs
    elif isinstance(legs, list) and legs:
        first = legs[0]
        if isinstance(first, dict) and "lat" in first and ("lng" in first or "lon" in first):
            out["_leg_points"] = [(float(p["lat"]), float(p.get("lng", p.get("lon")))) for p in legs]
            out["legs"] = len(legs) - 1  # a list of waypoints: legs between them
        else:
            out["legs"] = len(legs)
    for key, name in (("legs_km", "legs_km"), ("hours", "hours"), ("waypoints", "leg_waypoints"),
                      ("fuel_t", "fuel_t"), ("vessel", "vessel")):
        v = summary.get(key)
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            out[name] = round(float(v), 2) if isinstance(v, float) else v
        elif isinstance(v, str):
            out[name] = v
    return out


def run_ours(cli: Path, field_path: Path, aoi: Path, res: int, field: Field) -> dict[str, Any]:
    import h3

    cmd = [str(cli), "route", "--data", str(field_path), "--aoi", str(aoi),
           "--from", f"{START[0]},{START[1]}", "--to", f"{GOAL[0]},{GOAL[1]}", "--res", str(res), "--json"]
    t0, c0 = time.perf_counter(), _cpu_children()
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    wall, cpu = time.perf_counter() - t0, _cpu_children() - c0
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
    s = json.loads(proc.stdout.strip().splitlines()[-1])
    cells = s["cells"]
    pts = [tuple(map(float, h3.cell_to_latlng(c))) for c in cells]
    m = route_metrics(pts, field)
    st, gl = s["start"], s["goal"]
    row: dict[str, Any] = {
        "tool": "ours", "res": res, "wall_s": round(wall, 2), "cpu_s": round(cpu, 2),
        "build_s": round(float(s.get("build_seconds", float("nan"))), 3),
        "solve_s": round(float(s.get("solve_seconds", float("nan"))), 4),
        "km_reported": round(float(s["km"]), 1), **m, "cells": len(cells),
        "gc_km_snapped": round(float(haversine_km(st["lat"], st["lng"], gl["lat"], gl["lng"])), 1),
        "grid_cells": s.get("grid", {}).get("cells"), "optimal": s.get("optimal"), "status": s.get("status"),
        "start_snap": {"cell": st["cell"], "lat": st["lat"], "lng": st["lng"], "km": st["distance_km"]},
        "goal_snap": {"cell": gl["cell"], "lat": gl["lat"], "lng": gl["lng"], "km": gl["distance_km"]},
        "warnings": s.get("warnings", []),
    }
    legs = _legs_info(s)
    leg_pts = legs.pop("_leg_points", None)
    row.update(legs)
    if leg_pts:
        lm = route_metrics(leg_pts, field)
        row["legs_route"] = lm
    row["route_points"] = [[round(a, 5), round(b, 5)] for a, b in pts]
    return row


# ----------------------------------------------------------------------------- PolarRoute


def run_peer(python: str, field_path: Path, workdir: Path, field: Field) -> list[dict[str, Any]]:
    out = workdir / "polarroute.json"
    cmd = [python, str(PEER_DRIVER), "--field", str(field_path), "--out", str(out), "--workdir", str(workdir / "pr")]
    t0, c0 = time.perf_counter(), _cpu_children()
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    wall, cpu = time.perf_counter() - t0, _cpu_children() - c0
    if proc.returncode != 0:
        raise RuntimeError(f"PolarRoute driver failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    raw = json.loads(out.read_text())
    rows = peer_rows(raw, field, wall)
    rows[0]["cpu_s"] = round(cpu, 2)
    return rows


def peer_row(raw: dict[str, Any], field: Field, wall: float | None = None) -> dict[str, Any]:
    pts = [(float(a), float(b)) for a, b in raw["waypoints"]]
    m = route_metrics(pts, field)
    row = {
        "tool": "PolarRoute", "version": raw.get("polar_route_version"), "meshiphi": raw.get("meshiphi_version"),
        "wall_s": round(wall if wall is not None else raw.get("wall_s", {}).get("total", float("nan")), 2),
        "stages_s": raw.get("wall_s"), "mesh_cells": raw.get("mesh_cells"),
        "vessel_mesh_cells": raw.get("vessel_mesh_cells"),
        "vessel_mesh_inaccessible_cells": raw.get("vessel_mesh_inaccessible_cells"), **m,
        "km_reported": raw.get("km_reported"), "gc_km_endpoints": raw.get("gc_km_endpoints"),
        "hours": round(24.0 * raw["traveltime_days"], 1) if raw.get("traveltime_days") else None,
        "stages_cpu_s": raw.get("cpu_s"), "vessel": "SDA (PolarRoute example config)",
        "driver_sic_mean": raw.get("sic_mean"), "driver_sic_max": raw.get("sic_max"),
        "smoothed": raw.get("smoothed"), "frame": raw.get("frame"), "route_points": raw["waypoints"],
    }
    return row


def peer_rows(raw: dict[str, Any], field: Field, wall: float | None = None) -> list[dict[str, Any]]:
    """The smoothed route and, when the driver gives it, the Dijkstra route it started from."""
    rows = [peer_row(raw, field, wall)]
    dij = raw.get("dijkstra")
    if dij and raw.get("smoothed"):
        pts = [(float(a), float(b)) for a, b in dij["waypoints"]]
        w = raw.get("wall_s", {})
        rows.append({"tool": "PolarRoute", "variant": "Dijkstra before smoothing",
                     "version": raw.get("polar_route_version"), "mesh_cells": raw.get("mesh_cells"),
                     "vessel_mesh_cells": raw.get("vessel_mesh_cells"),
                     "wall_s": round(sum(w.get(k, 0.0) for k in ("inputs", "mesh", "vessel", "dijkstra")), 2),
                     "cpu_s": round(sum(raw["cpu_s"].get(k, 0.0) for k in ("inputs", "mesh", "vessel", "dijkstra")), 2)
                     if raw.get("cpu_s") else None,
                     **route_metrics(pts, field),
                     "route_points": dij["waypoints"]})
    return rows


# ----------------------------------------------------------------------------- report


def machine() -> dict[str, Any]:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "platform": platform.platform(),
            "memory_gib": round(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30, 1),
            "load_average_1_5_15": [round(x, 2) for x in os.getloadavg()]}


def markdown(rows: list[dict[str, Any]], gc_km: float) -> str:
    has_legs = any("legs" in r for r in rows)
    head = ["tool", "wall s", "CPU s", "km", "waypoints", "GC km between ends", "SIC mean", "SIC max", "km over land"]
    if has_legs:
        head += ["legs", "legs km", "legs SIC mean", "legs km over land"]
    head += ["hours"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

    def num(v: Any, fmt: str) -> str:
        return format(v, fmt) if isinstance(v, (int, float)) and not isinstance(v, bool) else ""

    for r in rows:
        if r["tool"] == "ours":
            name = f"ours res {r['res']} ({r.get('grid_cells'):,} cells)"
        else:
            cells_txt = f"{r.get('mesh_cells')}"
            if r.get("vessel_mesh_cells"):
                cells_txt += f" / {r['vessel_mesh_cells']}"
            name = f"PolarRoute {r.get('version')} ({cells_txt} mesh cells)"
            name += f", {r['variant']}" if r.get("variant") else (", smoothed" if r.get("smoothed") else ", Dijkstra")
        gc = r.get("gc_km_ends")
        cells = [name, num(r.get("wall_s"), ".1f"), num(r.get("cpu_s"), ".1f"), num(r["km"], ",.0f"),
                 str(r["waypoints"]), num(gc, ",.0f"), num(r["sic_mean"], ".3f"),
                 num(r["sic_max"], ".2f"), num(r["km_over_land"], ".1f")]
        if has_legs:
            lr = r.get("legs_route", {})
            cells += [str(r.get("legs", "")), num(lr.get("km"), ",.0f"), num(lr.get("sic_mean"), ".3f"),
                      num(lr.get("km_over_land"), ".1f")]
        cells.append(num(r.get("hours"), ".1f"))
        lines.append("| " + " | ".join(cells) + " |")
    lines.append(f"\nGreat circle {START[0]},{START[1]} -> {GOAL[0]},{GOAL[1]}: {gc_km:,.1f} km.")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write-field", metavar="PATH", help="write the synthetic Chukchi NetCDF and exit")
    ap.add_argument("--field", metavar="PATH", help="use this field (default: write one to a temp dir)")
    ap.add_argument("--res", type=int, nargs="+", default=[5, 6, 7], help="H3 resolutions (default 5 6 7)")
    ap.add_argument("--repeat", type=int, default=2,
                    help="runs per resolution; the first may be cold, the fastest is reported (default 2)")
    ap.add_argument("--cli", default=str(DEFAULT_CLI), help="the arctic-route console script")
    ap.add_argument("--peer-python", metavar="PY", help="python of the PolarRoute venv, e.g. /tmp/prvenv/bin/python")
    ap.add_argument("--peer-json", metavar="JSON", help="reuse an output of polarroute_run.py instead of running it")
    ap.add_argument("--out", default=str(DEFAULT_OUT), help=f"results JSON (default {DEFAULT_OUT.relative_to(ROOT)})")
    args = ap.parse_args(argv)

    if args.write_field:
        p = write_field(args.write_field)
        print(f"wrote {p}")
        return 0
    load_start = [round(x, 2) for x in os.getloadavg()]
    tmp = Path(tempfile.mkdtemp(prefix="bench_voyage_"))
    try:
        field_path = Path(args.field) if args.field else write_field(tmp / "chukchi.nc")
        if args.field and not field_path.is_file():
            print(f"writing the field to {field_path}")
            write_field(field_path)
        field = Field(field_path)
        aoi = write_aoi(tmp / "aoi.geojson")
        gc_km = float(haversine_km(*START, *GOAL))
        rows: list[dict[str, Any]] = []
        for res in args.res:
            runs = []
            for i in range(max(1, args.repeat)):
                r = run_ours(Path(args.cli), field_path, aoi, res, field)
                print(f"ours res {res} run {i + 1}: {r['wall_s']:.1f} s, {r['km']:.1f} km, {r['cells']} cells",
                      file=sys.stderr)
                runs.append(r)
            best = min(runs, key=lambda r: r["wall_s"])
            best["wall_s_runs"] = [r["wall_s"] for r in runs]
            rows.append(best)
        if args.peer_json:
            rows += peer_rows(json.loads(Path(args.peer_json).read_text()), field)
        elif args.peer_python:
            print("running PolarRoute (about 2 min) ...", file=sys.stderr)
            peer = run_peer(args.peer_python, field_path, tmp, field)
            r = peer[0]
            print(f"PolarRoute: {r['wall_s']:.1f} s, {r['km']:.1f} km, {r['waypoints']} waypoints", file=sys.stderr)
            rows += peer
        table = markdown(rows, gc_km)
        print(table)
        result = {
            "benchmark": "bench_voyage", "date": dt.datetime.now().isoformat(timespec="seconds"),
            "machine": {**machine(), "load_average_at_start": load_start},
            "command": "python benchmarks/bench_voyage.py " + " ".join(argv if argv is not None else sys.argv[1:]),
            "field": {"box": BOX, "grid_deg": GRID_DEG, "seed": SEED, "date": DATE.isoformat(),
                      "variables": ["siconc", "sithick", "mask"],
                      "sha256": hashlib.sha256(field_path.read_bytes()).hexdigest()},
            "voyage": {"from": START, "to": GOAL, "great_circle_km": round(gc_km, 1)},
            "measures": "km = haversine (R 6371 km) over the waypoints; SIC mean (length-weighted) / max and km over "
                        "land (GSHHG) sampled every <= 1 km along the great-circle legs between waypoints; "
                        "wall = the whole process (fresh CLI process for ours; mesh + vessel + route + smoothing "
                        "for PolarRoute)",
            "rows": rows, "table_markdown": table,
        }
        out = Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(result, indent=1, default=str) + "\n")
        print(f"wrote {out}", file=sys.stderr)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
