"""Bad input at the command line: one `error:` line and exit 2 (or a clean warning), atomic outputs and caches,
AOI size and width checks, progress of long builds, the resolution and weight ranges.

Every case runs the CLI in-process (``main([...])`` with capsys); two run the real console script.
"""

from __future__ import annotations

import errno
import json
import os
import re
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
import shapely

from arctic_core import config
from arctic_core.cli import common
from arctic_core.cli.main import main
from arctic_core.data.scenario import make_ice_dataset
from arctic_core.errors import InvalidInputError
from arctic_core.grid import aoi as A
from arctic_core.grid import cells as grid

SMALL = ["--preset", "small"]


def _box(x0: float, y0: float, x1: float, y1: float, n: int = 2) -> dict:
    """A GeoJSON Polygon, its long edges drawn with ``n`` vertices (no step longer than the box / (n-1))."""
    xs = np.linspace(x0, x1, n).tolist()
    ring = [[x, y0] for x in xs] + [[x, y1] for x in xs[::-1]] + [[x0, y0]]
    return {"type": "Polygon", "coordinates": [ring]}


@pytest.fixture(scope="module")
def fx(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Bad input files: NetCDF, GeoJSON, vessel TOML and route files, a folder, a file used as a folder."""
    d = tmp_path_factory.mktemp("bad")
    out: dict[str, Path] = {"dir": d}
    good = make_ice_dataset(1, (14, 24), "checkerboard", bbox=(64.0, 77.0, 155.0, 195.0))  # covers `small`
    for name, edit in {
        "good": lambda ds: ds,
        "neg_thick": lambda ds: ds.assign(sithick=ds.sithick.where(ds.latitude < 75.0, -1.0)),
        "conc150": lambda ds: ds.assign(siconc=ds.siconc + 0.6),
        "dup_time": lambda ds: ds.assign_coords(time=[ds.time.values[0]] * 2),
        "unsorted_time": lambda ds: ds.isel(time=[1, 0]),
    }.items():
        out[name] = d / f"{name}.nc"
        edit(good.copy(deep=True)).to_netcdf(out[name])
    am = make_ice_dataset(2, (8, 10), "antimeridian")
    swapped = am.rename({"latitude": "t"}).rename({"longitude": "latitude"}).rename({"t": "longitude"})
    for v in ("latitude", "longitude"):
        swapped[v].attrs = {}
    out["swapped"] = d / "swapped.nc"
    swapped.transpose("time", "longitude", "latitude").to_netcdf(out["swapped"])
    out["garbage"] = d / "garbage.nc"
    out["garbage"].write_bytes(bytes(range(256)) * 4)
    geo = {
        "wide_m180": _box(-180.0, 70.0, 179.9, 80.0, n=40),
        "wide_340": {"type": "Feature", "properties": {"start": [75.0, 40.0], "goal": [76.0, 60.0]},
                     "geometry": _box(-170.0, 65.0, 170.0, 84.0, n=40)},
        "unclosed": {"type": "Feature", "properties": {"start": [75.0, 36.0], "goal": [75.5, 44.0]},
                     "geometry": {"type": "Polygon", "coordinates": [[[30, 74], [50, 74], [50, 77], [30, 77]]]}},
        "line": {"type": "LineString", "coordinates": [[0, 70], [10, 71]]},
    }
    for name, obj in geo.items():
        out[name] = d / f"{name}.geojson"
        out[name].write_text(json.dumps(obj))
    out["bad_toml"] = d / "bad.toml"
    out["bad_toml"].write_text("this is = = not toml")
    out["one_wp"] = d / "one.csv"
    out["one_wp"].write_text("lat,lon\n70,30\n")
    out["folder"] = d / "folder"
    out["folder"].mkdir()
    out["afile"] = d / "afile"
    out["afile"].write_text("x")
    out["devfull"] = d / "devfull"
    for ext in (".geojson", ".rtz", ".gpx", ".csv", ".parquet", ".json", ".nc"):  # links: /dev/full is never replaced
        (d / f"devfull{ext}").symlink_to("/dev/full")
    return out


def _bad_cases() -> list[tuple[str, list[str], str]]:
    """(id, argv with {placeholders}, regex the error line must match)."""
    cases: list[tuple[str, list[str], str]] = []
    outs = {"proc": ("/proc/x", "cannot create files"), "folder": ("{folder}", "is a directory"),
            "devfull": ("{devfull}", "not a regular file"), "empty": ("", "empty"),
            "noparent": ("{dir}/nope/x", "does not exist"), "parentfile": ("{afile}/x", "is a file, not a folder")}
    cmds = {
        "route.geojson": (["route", *SMALL, "--out"], ".geojson"), "route.rtz": (["route", *SMALL, "--out"], ".rtz"),
        "route.gpx": (["route", *SMALL, "--out"], ".gpx"), "route.csv": (["route", *SMALL, "--out"], ".csv"),
        "grid.geojson": (["grid", *SMALL, "--out"], ".geojson"),
        "grid-features.parquet": (["grid", *SMALL, "--features", "--out"], ".parquet"),
        "export-problem": (["export-problem", *SMALL, "--out"], ".json"),
        "data-synth": (["data", "synth", "--days", "1", "--out"], ".nc"),
        "compare-csv": (["compare", *SMALL, "--solvers", "exact", "--out-csv"], ".csv"),
        "compare-json": (["compare", *SMALL, "--solvers", "exact", "--out-json"], ".json"),
    }
    for cname, (argv, ext) in cmds.items():
        for oname, (base, match) in outs.items():
            if oname == "folder" and cname not in {"route.geojson", "data-synth"}:
                continue
            path = base if oname in ("folder", "empty") else base + ext
            cases.append((f"{cname}-out-{oname}", [*argv, path], match))
    cases += [
        ("route-out-unknown-ext", ["route", *SMALL, "--out", "{dir}/r.txt"], r"unknown file type \.txt.*\.rtz"),
        ("export-out-ext", ["export-problem", *SMALL, "--out", "{dir}/p.txt"], r"must end in \.json"),
        ("inspect-percentile-nan", ["data", "inspect", "{good}", "--percentile", "nan"], "--percentile must be 1..99"),
        ("inspect-percentile-neg", ["data", "inspect", "{good}", "--percentile", "-5"], "--percentile must be 1..99"),
        ("inspect-percentile-150", ["data", "inspect", "{good}", "--percentile", "150"], "--percentile must be 1..99"),
        ("inspect-swapped", ["data", "inspect", "{swapped}"], "outside -90..90.*swapped"),
        ("route-data-swapped", ["route", *SMALL, "--data", "{swapped}"], "outside -90..90.*swapped"),
        ("inspect-conc150", ["data", "inspect", "{conc150}"], r"\d+ values outside 0\.\.1"),
        ("inspect-garbage", ["data", "inspect", "{garbage}"], "NetCDF"),
        ("aoi-wide-m180", ["route", "--aoi", "{wide_m180}"], "spans 360° of longitude"),
        ("aoi-too-many-cells", ["grid", "--aoi", "{wide_340}", "--res", "7", "--out", "{dir}/w.geojson"],
         r"~4,1\d\d,\d{3} H3 cells.*limit of 1,500,000.*--res 6"),
        ("aoi-too-many-cells-route", ["route", "--aoi", "{wide_340}", "--res", "7"], r"above the limit"),
        ("aoi-line", ["route", "--aoi", "{line}"], "Polygon"),
        ("aoi-empty", ["route", "--aoi", ""], "--aoi is empty"),
        ("lng-181", ["route", *SMALL, "--from", "70,181"], "longitude 181 is outside -180..180; write it as -179"),
        ("lng-minus-181", ["route", *SMALL, "--to", "70,-181"], "longitude -181 is outside -180..180"),
        ("lat-91", ["route", *SMALL, "--from", "91,0"], "latitude 91 is outside -90..90"),
        ("to-empty", ["route", *SMALL, "--to", ""], "--to is empty"),
        ("from-blank", ["route", *SMALL, "--from", "  "], "--from is empty"),
        ("preset-empty", ["route", "--preset", ""], "--preset is empty"),
        ("grid-preset-empty", ["grid", "--preset", "", "--out", "{dir}/g.geojson"], "--preset is empty"),
        ("weights-k-safety", ["route", *SMALL, "--weights", "K_safety=1000"], r"K_safety.*range 0\.\.100"),
        ("weights-w-len", ["route", *SMALL, "--weights", "W_len=1e308"], r"W_len.*range 0\.\.1000"),
        ("weights-pct", ["route", *SMALL, "--weights", "warn_percentile=99.5"], r"warn_percentile.*range 1\.\.99"),
        ("weights-empty", ["route", *SMALL, "--weights", ""], "--weights is empty"),
        ("weights-twice", ["route", *SMALL, "--weights", "W_turn=1,W_turn=2"], "twice"),
        ("weights-max-thick", ["route", *SMALL, "--weights", "max_thick_m=-1"], "max_thick_m"),
        ("res-3", ["route", *SMALL, "--res", "3"], r"4\.\.7.*res 3 is not offered"),
        ("grid-res-3", ["grid", *SMALL, "--res", "3", "--out", "{dir}/g.geojson"], "res 3 is not offered"),
        ("time-limit-inf", ["route", *SMALL, "--time-limit", "inf"], "--time-limit must be a finite number"),
        ("compare-time-limit-0", ["compare", *SMALL, "--time-limit", "0"], "--time-limit must be"),
        ("compare-unknown-solver", ["compare", *SMALL, "--solvers", "exact,nope"], r"unknown back end.*'nope'"),
        ("compare-twice", ["compare", *SMALL, "--solvers", "exact,exact"], "more than once"),
        ("compare-rings", ["compare", *SMALL, "--solvers", "exact", "--corridor-rings", "100000"],
         r"--corridor-rings must be 0\.\.200"),
        ("route-solver-empty", ["route", *SMALL, "--solver", ""], "--solver is empty"),
        ("route-solver-unknown", ["route", *SMALL, "--solver", "nope"], "not a back end"),
        ("depart-empty", ["route", *SMALL, "--depart", ""], "--depart is empty"),
        ("date-empty", ["route", *SMALL, "--date", ""], "--date is empty"),
        ("var-map-empty", ["data", "inspect", "{good}", "--var-map", ""], "--var-map is empty"),
        ("vessel-empty", ["route", *SMALL, "--vessel", ""], "--vessel is empty"),
        ("vessel-bad-toml", ["route", *SMALL, "--vessel", "{bad_toml}"], "bad.toml"),
        ("data-empty", ["route", *SMALL, "--data", ""], "--data is empty"),
        ("data-folder", ["route", *SMALL, "--data", "{folder}"], "not a file"),
        ("score-one-waypoint", ["score", "--route", "{one_wp}", *SMALL], "one.csv"),
        ("score-empty", ["score", "--route", "", *SMALL], "--route is empty"),
        ("score-missing", ["score", "--route", "{dir}/nope.rtz", *SMALL], "not found"),
        ("grid-features-ice-class-empty", ["grid", *SMALL, "--features", "--ice-class", "", "--out", "{dir}/g.json"],
         "--ice-class is empty"),
        ("grid-features-garbage", ["grid", *SMALL, "--features", "--data", "{garbage}", "--out", "{dir}/g.json"],
         "NetCDF"),
        ("bench-results-proc", ["bench", "routing", "--quick", "--results", "/proc/x"], "cannot create files"),
        ("bench-solvers", ["bench", "routing", "--solvers", "nope"], "unknown 'nope'"),
        ("bench-budgets", ["bench", "budget", "--budgets", "0,1"], "seconds above 0"),
        ("fetch-out-proc", ["data", "fetch-cmems", "--bbox", "70,80,0,10", "--start", "2024-01-01", "--end",
                            "2024-01-02", "--out", "/proc/x.nc"], "cannot create files"),
    ]
    return cases


@pytest.mark.parametrize(("argv", "match"), [c[1:] for c in _bad_cases()], ids=[c[0] for c in _bad_cases()])
def test_bad_input_is_one_error_line_and_exit_2(argv: list[str], match: str, fx: dict[str, Path],
                                                capsys: pytest.CaptureFixture[str]) -> None:
    args = [a.format(**{k: str(v) for k, v in fx.items()}) for a in argv]
    assert main(args) == 2
    err = capsys.readouterr().err
    errors = [ln for ln in err.splitlines() if ln.startswith("error: ")]
    assert len(errors) == 1, err
    assert "Traceback" not in err and all(ln.startswith(("error: ", "warning: ", "progress: "))
                                          for ln in err.splitlines() if ln.strip()), err
    assert re.search(match, errors[0]), errors[0]


def test_dev_full_is_left_alone(fx: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    link = fx["dir"] / "devfull.geojson"
    assert main(["route", *SMALL, "--out", str(link)]) == 2
    assert link.is_symlink() and os.readlink(link) == "/dev/full"
    assert "not a regular file" in capsys.readouterr().err


# ----------------------------------------------------------------------------- legal but suspicious: warnings


def test_aoi_repair_is_a_clean_warning_line(fx: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["grid", "--aoi", str(fx["unclosed"]), "--res", "4", "--out", str(fx["dir"] / "u.geojson")]) == 0
    err = capsys.readouterr().err
    assert "warning: the feature ring 0 was not closed" in err
    assert "AOIWarning" not in err and "warnings.warn" not in err and ".py:" not in err


@pytest.mark.parametrize(("name", "needle"), [("neg_thick", r"has \d+ negative values \(min -1 m\)"),
                                              ("dup_time", "repeat a date"), ("unsorted_time", "not in date order")])
def test_suspicious_ice_data_is_reported(name: str, needle: str, fx: dict[str, Path],
                                         capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["data", "inspect", str(fx[name]), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert any(re.search(needle, w) for w in info["warnings"]), info["warnings"]
    assert main(["route", *SMALL, "--data", str(fx[name])]) in (0, 2)  # the route shows it as a warning
    err = capsys.readouterr().err
    assert any(re.search(needle, ln) for ln in err.splitlines() if ln.startswith("warning: ")), err


# ----------------------------------------------------------------------------- atomic outputs


@pytest.mark.parametrize(("argv", "ext"), [
    (["route", *SMALL, "--out"], ".geojson"), (["route", *SMALL, "--out"], ".rtz"),
    (["route", *SMALL, "--out"], ".gpx"), (["route", *SMALL, "--out"], ".csv"),
    (["grid", *SMALL, "--out"], ".geojson"), (["grid", *SMALL, "--features", "--out"], ".parquet"),
    (["export-problem", *SMALL, "--out"], ".json"),
    (["data", "synth", "--days", "1", "--grid-deg", "2", "--out"], ".nc"),
    (["compare", *SMALL, "--solvers", "exact", "--out-csv"], ".csv"),
    (["compare", *SMALL, "--solvers", "exact", "--out-json"], ".json"),
], ids=["route-geojson", "route-rtz", "route-gpx", "route-csv", "grid", "grid-parquet", "export", "synth",
        "compare-csv", "compare-json"])
def test_failed_write_leaves_the_old_output_byte_identical(argv: list[str], ext: str, tmp_path: Path,
                                                           monkeypatch: pytest.MonkeyPatch,
                                                           capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / f"out{ext}"
    old = b"the previous output \x00\xff"
    out.write_bytes(old)
    real_replace = os.replace

    def full_disk(src: str, dst: str, *a: object, **k: object) -> None:
        if Path(dst) == out:
            raise OSError(errno.ENOSPC, "No space left on device")
        real_replace(src, dst, *a, **k)

    monkeypatch.setattr(os, "replace", full_disk)
    assert main([*argv, str(out)]) == 2
    err = capsys.readouterr().err
    assert "error: " in err and "No space left" in err and "Traceback" not in err
    assert out.read_bytes() == old
    assert sorted(p.name for p in tmp_path.iterdir()) == [out.name]  # no temporary file left behind
    monkeypatch.setattr(os, "replace", real_replace)
    assert main([*argv, str(out)]) == 0
    assert out.read_bytes() != old


def test_compare_fails_when_every_back_end_fails(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    from arctic_core import solvers
    from arctic_core.errors import SolverUnavailableError

    def broken(*a: object, **k: object) -> None:
        raise SolverUnavailableError("licence expired")

    monkeypatch.setattr(solvers, "solve", broken)
    out = tmp_path / "t.csv"
    out.write_text("old")
    assert main(["compare", *SMALL, "--solvers", "exact", "--out-csv", str(out)]) == 2
    err = capsys.readouterr().err
    assert re.search(r"^error: every back end failed \(exact: licence expired\)", err, re.M), err
    assert out.read_text() == "old"


# ----------------------------------------------------------------------------- atomic caches


def test_cache_npz_temporary_files_are_unique_and_atomic(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from arctic_core import _paths

    path = tmp_path / "c.npz"
    names: list[str] = []
    real_mkstemp = _paths.tempfile.mkstemp

    def spy(*a: object, **k: object) -> tuple[int, str]:
        fd, name = real_mkstemp(*a, **k)
        names.append(name)
        return fd, name

    monkeypatch.setattr(_paths.tempfile, "mkstemp", spy)
    barrier = threading.Barrier(4)

    def write(i: int) -> None:
        barrier.wait()
        _paths.write_npz(path, x=np.full(200_000, i))

    threads = [threading.Thread(target=write, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(set(names)) == 4  # every writer had its own temporary file
    with np.load(path) as z:
        assert len(set(z["x"].tolist())) == 1  # one whole write won
    assert [p.name for p in tmp_path.iterdir()] == ["c.npz"]
    old = path.read_bytes()
    monkeypatch.setattr(os, "replace", lambda *a: (_ for _ in ()).throw(OSError(errno.EROFS, "read-only")))
    with pytest.raises(OSError, match="read-only"):
        _paths.write_npz(path, x=np.zeros(3))
    assert path.read_bytes() == old and [p.name for p in tmp_path.iterdir()] == ["c.npz"]


def test_caches_are_written_atomically_and_failures_only_warn(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                              caplog: pytest.LogCaptureFixture) -> None:
    from arctic_core import pipeline
    from arctic_core.data import features
    from arctic_core.grid import land

    monkeypatch.setattr(grid, "cache_dir", lambda: tmp_path)
    monkeypatch.setattr(pipeline, "cache_dir", lambda: tmp_path)
    aoi = A.AOI("kara", shapely.box(60.0, 74.0, 64.0, 75.0))
    cells = grid.sea_cells(aoi, 4)
    assert (tmp_path / f"sea_{aoi.key}_r4_{land.LAND_VERSION}.npz").is_file()
    monkeypatch.setattr(pipeline, "GRAPH_CACHE_MIN_CELLS", 0)
    pipeline.sea_graph.cache_clear()
    G = pipeline.sea_graph(aoi, 4)
    assert len(list((tmp_path / "graphs").glob("*.npz"))) == 1
    F = pipeline.cell_features(aoi, 4, None, None, None)
    saved = list((tmp_path / "features").glob("*.npz"))
    assert len(saved) == 1 and features.load_features(saved[0], G.cells) is not None
    leftovers = [p for p in tmp_path.rglob("*") if p.name.startswith(".") or ".tmp" in p.name]
    assert not leftovers
    # a failing cache write keeps the old file and only logs
    before = saved[0].read_bytes()
    monkeypatch.setattr(os, "replace", lambda *a: (_ for _ in ()).throw(OSError(errno.ENOSPC, "disk full")))
    with pytest.raises(OSError):
        features.save_features(F, saved[0])
    assert saved[0].read_bytes() == before
    land._write_geoms(np.array([shapely.box(0, 80, 1, 81)], dtype=object), tmp_path / "land.wkb")
    assert "could not cache the land data" in caplog.text and not (tmp_path / "land.wkb").exists()
    assert np.array_equal(grid.sea_cells(aoi, 4, cache=False), cells)
    pipeline.sea_graph.cache_clear()
    pipeline.cell_features.cache_clear()


# ----------------------------------------------------------------------------- AOI width, size, progress


def test_wide_ring_drawn_in_steps_is_a_wide_polygon_not_a_crossing() -> None:
    ring = np.array(_box(-170.0, 70.0, 170.0, 80.0, n=35)["coordinates"][0])
    assert not A.crosses_antimeridian([ring])
    a = A.aoi_from_geojson(_box(-170.0, 70.0, 170.0, 80.0, n=35))
    assert a.lng_span_deg == pytest.approx(340.0) and not a.crosses_antimeridian
    with pytest.raises(InvalidInputError, match="spans 360°"):
        A.aoi_from_geojson(_box(-180.0, 70.0, 179.9, 80.0, n=40))
    # a step > 180° between two vertices is a crossing: a jump -180 -> 179.9 is a 0.1° strip, with a warning
    with pytest.warns(A.AOIWarning, match="only 0.1° wide"):
        strip = A.aoi_from_geojson(_box(-180.0, 70.0, 179.9, 80.0, n=2))
    assert strip.lng_span_deg == pytest.approx(0.1)


def test_wide_aoi_cells_are_filled_correctly_with_progress() -> None:
    """h3 reads a bounding box wider than 180° as crossing the antimeridian: wide parts are filled in strips."""
    a = A.aoi_from_geojson(_box(-175.0, 84.0, 95.0, 86.0, n=30))
    calls: list[tuple[float, str]] = []
    cells = grid.aoi_cells(a, 4, progress=lambda f, m: calls.append((f, m)))
    est = grid.estimate_cell_count(a, 4)
    assert 0.8 * est <= len(cells) <= 1.05 * est
    lat, lng = grid.cell_centroids(cells)
    assert A.contains(a, lat, lng).all()
    assert len(calls) >= 2 and calls[-1][0] == 1.0
    assert [f for f, _ in calls] == sorted(f for f, _ in calls) and "AOI cells at res 4" in calls[0][1]


@pytest.mark.parametrize("name", ["nsr", "small", "large"])
def test_cell_estimate_matches_the_presets(name: str) -> None:
    a = A.get_preset(name)
    ratio = len(grid.aoi_cells(a, 5)) / grid.estimate_cell_count(a, 5)
    assert 0.8 <= ratio <= 1.0  # Arctic cells are larger than h3's average: a slight overestimate


def test_cell_limit_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    a = A.get_preset("small")
    assert config.max_cells() == config.DEFAULT_MAX_CELLS
    monkeypatch.setenv(config.MAX_CELLS_ENV, "5000")
    with pytest.raises(InvalidInputError, match=r"res 6 would hold ~16,7\d\d H3 cells.*limit of 5,000.*--res 5"):
        grid.sea_cells(a, 6)
    assert len(grid.sea_cells(a, 5)) > 1000
    for bad in ("many", "-3", "0", "2.5"):
        monkeypatch.setenv(config.MAX_CELLS_ENV, bad)
        with pytest.raises(InvalidInputError, match=config.MAX_CELLS_ENV):
            config.max_cells()


def test_progress_line_shows_only_long_stages() -> None:
    import io

    buf = io.StringIO()
    line = common.ProgressLine(buf, delay_s=3600.0, every_s=0.0)
    for f in (0.1, 0.5, 1.0):
        line(f, "quick stage: step")
    assert buf.getvalue() == ""  # finished within the delay: silent
    line(0.0, "graph of 700,000 sea cells: neighbours")  # announced as long
    line(1.0, "graph of 700,000 sea cells: neighbours")
    assert buf.getvalue().splitlines() == ["progress: graph of 700,000 sea cells: neighbours   0%",
                                           "progress: graph of 700,000 sea cells: neighbours 100%"]


def test_cli_grid_shows_progress_on_stderr(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    aoi = tmp_path / "wide.geojson"
    aoi.write_text(json.dumps(_box(-175.0, 84.0, 95.0, 86.0, n=30)))
    monkeypatch.setattr(common.ProgressLine, "DELAY_S", 0.0)
    monkeypatch.setattr(common.ProgressLine, "EVERY_S", 0.0)
    monkeypatch.setattr(grid, "cache_dir", lambda: tmp_path)  # computed, not read from the user cache
    assert main(["grid", "--aoi", str(aoi), "--res", "4", "--out", str(tmp_path / "w.geojson")]) == 0
    err = capsys.readouterr().err.splitlines()
    assert any(ln.startswith("progress: AOI cells at res 4") for ln in err), err
    assert any(ln.startswith("progress: land cells at res 4") and ln.endswith("100%") for ln in err), err


def test_res_3_is_still_a_library_resolution() -> None:
    """The CLI stops offering res 3 (no preset can be routed); the grid keeps it for wide open-sea AOIs."""
    barents = A.AOI("barents", shapely.box(30.0, 72.0, 50.0, 76.0))
    assert len(grid.sea_cells(barents, 3, cache=False)) > 10
    with pytest.raises(InvalidInputError, match="res 3 is not offered"):
        common.check_res(3)


# ----------------------------------------------------------------------------- the console script, end to end


def _script() -> list[str]:
    exe = Path(sys.executable).with_name("arctic-route")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "arctic_core.cli.main"]


def test_console_script_bad_out_and_aoi_warning(fx: dict[str, Path]) -> None:
    proc = subprocess.run([*_script(), "route", *SMALL, "--out", "/proc/x.geojson"], capture_output=True, text=True,
                          timeout=300, check=False)
    assert proc.returncode == 2 and proc.stderr.startswith("error: --out '/proc/x.geojson'")
    assert len(proc.stderr.strip().splitlines()) == 1 and proc.stdout == ""
    proc = subprocess.run([*_script(), "grid", "--aoi", str(fx["unclosed"]), "--res", "4", "--out",
                           str(fx["dir"] / "sub.geojson")], capture_output=True, text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.strip().splitlines() == ["warning: the feature ring 0 was not closed (first position != last); "
                                                "closed it by repeating the first"]
