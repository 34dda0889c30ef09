"""Fuzzing the CLI's parsers and the GeoJSON / NetCDF readers: never a traceback, only the project's own
errors (ArcticCoreError) or a clean argparse exit (SystemExit 2). Example counts are modest (the file runs
in well under 30 s)."""

from __future__ import annotations

import itertools
import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from arctic_core.cli import common
from arctic_core.cli.main import build_parser, main
from arctic_core.data import cmems, icedata, inspect
from arctic_core.data.scenario import make_ice_dataset
from arctic_core.errors import ArcticCoreError
from arctic_core.grid import aoi as A

FAST = settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
FILES = settings(max_examples=40, deadline=None,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

_counter = itertools.count()

#: Characters of coordinates, numbers and NAME=VALUE lists, plus a few that break parsers.
_ALPHABET = "0123456789,.-+eE=naifNIF xW_KHLtrnsumcp;:/\\'\"\t\n\x00é°"
texts = st.one_of(st.text(alphabet=_ALPHABET, max_size=24), st.text(max_size=12))


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


@pytest.fixture(scope="module")
def good_nc(workdir: Path) -> Path:
    path = workdir / "good.nc"
    make_ice_dataset(3, (6, 8), "checkerboard").to_netcdf(path)
    return path


def _only_own_errors(fn, *args, **kwargs):
    """Call ``fn``; an ArcticCoreError or SystemExit(2) is fine, anything else fails the test."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return fn(*args, **kwargs)
    except ArcticCoreError as exc:
        assert str(exc).strip(), "an error needs a message"
    except SystemExit as exc:
        assert exc.code == 2
    return None


# ----------------------------------------------------------------------------- the CLI's parsers


_OPTIONS = ["--from", "--to", "--weights", "--var-map", "--date", "--depart", "--res", "--snap-km",
            "--buffer-rings", "--preset", "--vessel", "--ice-class", "--neighbours", "--objective"]


@FAST
@given(option=st.sampled_from(_OPTIONS), value=texts)
def test_instance_options_parse_or_fail_cleanly(option: str, value: str) -> None:
    def parse() -> object:
        args = build_parser().parse_args(["route", f"{option}={value}"])
        return common.request_from_args(args)

    _only_own_errors(parse)


@FAST
@given(value=st.one_of(texts, st.tuples(st.floats(), st.floats()).map(lambda t: f"{t[0]},{t[1]}")))
def test_parse_point(value: str) -> None:
    got = _only_own_errors(common.parse_point, value, "--from")
    if got is not None:
        lat, lng = got
        assert -90 <= lat <= 90 and -180 <= lng <= 180 and math.isfinite(lat + lng)


_weight_items = st.tuples(st.sampled_from(["W_turn", "K_safety", "W_len", "H", "L_min", "L_max", "warn_percentile",
                                           "max_thick_m", "W_trun", ""]),
                          st.one_of(st.floats(), st.integers(-10, 10_000).map(str), texts))


@FAST
@given(value=st.one_of(texts, st.lists(_weight_items, max_size=4).map(
    lambda items: ",".join(f"{k}={v}" for k, v in items))))
def test_parse_weights(value: str) -> None:
    w = _only_own_errors(common.parse_weights, value)
    if w is not None:
        from arctic_core.config import WEIGHT_SPECS

        assert all(s.low <= getattr(w, s.name) <= s.high for s in WEIGHT_SPECS)


@FAST
@given(value=st.one_of(texts, st.lists(st.tuples(st.sampled_from(["cice", "hice", "", "x"]),
                                                 st.sampled_from(["siconc", "sithick", "conc_frac", "nope", ""])),
                                       max_size=3).map(lambda items: ",".join(f"{a}={b}" for a, b in items))))
def test_parse_var_map(value: str) -> None:
    _only_own_errors(icedata.parse_var_map, value)


@FILES
@given(value=st.one_of(texts, st.dates().map(str)))
def test_date_of_the_data(value: str, good_nc: Path) -> None:
    ice = icedata.open_ice_dataset(good_nc)
    got = _only_own_errors(ice.day_index, value)
    assert got is None or 0 <= got < len(ice.dates)


@FAST
@given(value=st.one_of(texts, st.datetimes().map(lambda t: t.isoformat())))
def test_departure_time(value: str) -> None:
    from arctic_core.routing.sailing import parse_depart

    _only_own_errors(parse_depart, value, None)


@FAST
@given(value=st.one_of(texts, st.lists(st.floats(), min_size=4, max_size=4).map(lambda v: ",".join(map(str, v)))),
       start=st.one_of(texts, st.dates().map(str)), end=st.dates().map(str))
def test_bbox_and_request(value: str, start: str, end: str) -> None:
    def build() -> object:
        return cmems.build_subset_request(cmems.parse_bbox(value), start, end, output="x.nc")

    _only_own_errors(build)


@FAST
@given(value=st.one_of(st.floats(), st.none()), high=st.sampled_from([math.inf, 100.0]))
def test_numbers(value: float | None, high: float) -> None:
    got = _only_own_errors(common.positive_number, value, "--time-limit", high=high)
    assert got is None or 0 < got <= high


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(value=st.one_of(st.floats().map(repr), texts))
def test_inspect_percentile(value: str, good_nc: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = _only_own_errors(main, ["data", "inspect", str(good_nc), f"--percentile={value}"])
    assert code in (None, 0, 2)
    capsys.readouterr()


@FILES
@given(name=st.text(alphabet="abc./\\ \x01é-_~*?", max_size=12), ext=st.sampled_from(["", ".json", ".csv", ".nc"]))
def test_out_paths(name: str, ext: str, workdir: Path) -> None:
    got = _only_own_errors(common.check_out_path, str(workdir / "out") + "/" + name + ext, "--out",
                           (".json", ".csv"))
    assert got is None or got.suffix in (".json", ".csv")


# ----------------------------------------------------------------------------- GeoJSON


_keys = st.sampled_from(["type", "coordinates", "features", "geometry", "properties", "geometries", "start",
                         "goal", "name"])
_types = st.sampled_from(["Polygon", "MultiPolygon", "Feature", "FeatureCollection", "GeometryCollection", "Point",
                          "LineString", "Nope"])
_json = st.recursive(
    st.none() | st.booleans() | st.floats() | st.integers(-400, 400) | st.text(max_size=4) | _types,
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(_keys | st.text(max_size=3), inner, max_size=4),
    max_leaves=30,
)
_position = st.lists(st.floats(-400, 400) | st.floats(), min_size=0, max_size=3)
_polygon = st.fixed_dictionaries({"type": st.sampled_from(["Polygon", "MultiPolygon"]),
                                  "coordinates": st.lists(st.lists(_position, max_size=7), max_size=2)})
_feature = st.fixed_dictionaries({"type": st.just("Feature"), "geometry": _polygon | _json,
                                  "properties": st.dictionaries(_keys, _json | _position, max_size=3)})


@FAST
@given(obj=st.one_of(_json, _polygon, _feature,
                     st.fixed_dictionaries({"type": st.just("FeatureCollection"),
                                            "features": st.lists(_feature | _json, max_size=3)})))
def test_geojson_objects(obj: object) -> None:
    got = _only_own_errors(A.aoi_from_geojson, obj)
    if got is not None:
        assert got.polygon.is_valid and got.area_km2 > 0


@FILES
@given(data=st.one_of(st.binary(max_size=300), _json.map(lambda o: json.dumps(o).encode()),
                      _polygon.map(lambda o: json.dumps(o).encode())))
def test_geojson_files(data: bytes, workdir: Path) -> None:
    path = workdir / f"aoi{next(_counter)}.geojson"
    path.write_bytes(data)
    _only_own_errors(A.load_aoi, path)


# ----------------------------------------------------------------------------- NetCDF


@FILES
@given(data=st.one_of(st.binary(max_size=400), st.binary(max_size=200).map(lambda b: b"CDF\x01" + b),
                      st.binary(max_size=200).map(lambda b: b"\x89HDF\r\n\x1a\n" + b)))
def test_netcdf_random_bytes(data: bytes, workdir: Path) -> None:
    path = workdir / f"bytes{next(_counter)}.nc"
    path.write_bytes(data)
    _only_own_errors(icedata.open_ice_dataset, path)


_values = st.floats(allow_nan=True, allow_infinity=True, width=32) | st.sampled_from([-1.0, 0.0, 0.5, 1.5, 100.0,
                                                                                      9.96921e36, -999.0])
_units = st.sampled_from([None, "m", "cm", "1", "%", "furlongs", "", "years", "days", "m/s", "degrees_north"])


@st.composite
def datasets(draw: st.DrawFn) -> xr.Dataset:
    """Small datasets in and around the CMEMS layout: names, dims, units, coordinates and times varied."""
    nt, ny, nx = draw(st.integers(0, 3)), draw(st.integers(1, 4)), draw(st.integers(1, 4))
    tame = draw(st.integers(0, 9)) < 7  # mostly near the CMEMS layout, so reading gets past the first checks
    lat_name = draw(st.sampled_from(["latitude", "lat"] if tame else ["latitude", "lat", "nav_lat", "y"]))
    lng_name = draw(st.sampled_from(["longitude", "lon"] if tame else ["longitude", "lon", "nav_lon", "x"]))
    assume(lat_name != lng_name)
    two_d = draw(st.booleans())
    coord_vals = (st.floats(-400, 400) | st.sampled_from([math.nan, 70.0, 75.0, 80.0, 170.0, -170.0])
                  if not tame else st.floats(60, 89) | st.floats(-180, 360))
    if two_d:
        shape = (ny, nx)
        coords = {lat_name: (("y", "x"), np.array(draw(st.lists(coord_vals, min_size=ny * nx, max_size=ny * nx)))
                             .reshape(shape)),
                  lng_name: (("y", "x"), np.array(draw(st.lists(coord_vals, min_size=ny * nx, max_size=ny * nx)))
                             .reshape(shape))}
        ydim, xdim = "y", "x"
        assume(lat_name not in ("y", "x") and lng_name not in ("y", "x"))
    else:
        ydim, xdim = lat_name, lng_name
        coords = {lat_name: (lat_name, np.array(draw(st.lists(coord_vals, min_size=ny, max_size=ny)))),
                  lng_name: (lng_name, np.array(draw(st.lists(coord_vals, min_size=nx, max_size=nx))))}
    dims = ((("time",) if nt else ()) + (ydim, xdim))
    sizes = {"time": nt, ydim: ny, xdim: nx}
    data_vars = {}
    names = draw(st.lists(st.sampled_from(["sithick", "siconc", "siage", "sisnthick", "usi", "vsi", "cice", "hice",
                                           "mask", "foo"]), min_size=0, max_size=5, unique=True))
    if tame:
        names = ["sithick", "siconc", *(n for n in names if n not in ("sithick", "siconc"))]
    for name in names:
        vdims = dims if tame else draw(st.sampled_from([dims, dims[::-1], dims[-2:], dims[-1:]]))
        n = math.prod(sizes[d] for d in vdims)
        values = (st.floats(0, 1) | _values) if tame else _values
        vals = np.array(draw(st.lists(values, min_size=n, max_size=n)), dtype=np.float64).reshape(
            [sizes[d] for d in vdims])
        attrs = {}
        unit = draw(_units)
        if unit is not None:
            attrs["units"] = unit
        if draw(st.booleans()):
            attrs["standard_name"] = draw(st.sampled_from(["sea_ice_thickness", "sea_ice_area_fraction", "nope"]))
        data_vars[name] = (vdims, vals.astype(draw(st.sampled_from([np.float32, np.float64]))), attrs)
    ds = xr.Dataset(data_vars, coords=coords)
    if nt:
        tvals = np.array(draw(st.lists(st.integers(-5, 10**6) | st.just(0), min_size=nt, max_size=nt)))
        tunits = draw(st.sampled_from(["days since 2024-01-01", "hours since 1950-01-01", "seconds since 1970-01-01",
                                       "garbage", "days since 10000-01-01", None]
                                      if not tame else ["days since 2024-01-01", "hours since 1950-01-01"]))
        ds = ds.assign_coords(time=("time", tvals, {} if tunits is None else {"units": tunits}))
    if draw(st.booleans()):
        ds.attrs["time_coverage_start"] = draw(st.sampled_from(["2024-01-05", "nope", "2024-13-45"]))
    return ds


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                 HealthCheck.filter_too_much])
@given(ds=datasets(), var_map=st.sampled_from([None, "cice=siconc,hice=sithick", "foo=sithick"]))
def test_netcdf_random_small_datasets(ds: xr.Dataset, var_map: str | None, workdir: Path) -> None:
    path = workdir / f"ds{next(_counter)}.nc"
    try:
        ds.to_netcdf(path, engine="netcdf4")
    except Exception:  # a dataset xarray cannot write is not a file a user can have
        assume(False)
    _only_own_errors(icedata.open_ice_dataset, path, var_map=var_map)
    _only_own_errors(inspect.inspect_ice_file, path, var_map=var_map)
