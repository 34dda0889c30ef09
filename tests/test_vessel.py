"""Vessel profiles: speed-in-ice monotonicity, fuel and CO2, TOML loading and its error messages, built-ins."""

from __future__ import annotations

import dataclasses
import json
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from arctic_core.errors import InvalidInputError
from arctic_core.voyage.polaris import IceClass, OperatingLevel
from arctic_core.voyage.profiles import VESSEL_ASSETS_DIR, builtin_vessels, load_vessel
from arctic_core.voyage.vessel import FuelType, Vessel

BUILTINS = builtin_vessels()
vessels = st.sampled_from(list(BUILTINS.values()))
conc = st.floats(0.0, 1.0, allow_nan=False)
thick = st.floats(0.0, 5.0, allow_nan=False)


def _vessel(**changes: object) -> Vessel:
    base = {
        "name": "test",
        "ice_class": "PC5",
        "open_water_speed_kn": 15.0,
        "design_max_thickness_m": 1.0,
        "speed_at_max_thickness_kn": 3.0,
        "propulsion_fuel_t_per_day": 30.0,
        "hotel_fuel_t_per_day": 5.0,
    }
    base.update(changes)
    return Vessel(**base)  # type: ignore[arg-type]


# --------------------------------------------------------------------------- speed model
@settings(max_examples=200, deadline=None)
@given(v=vessels, c=conc, h1=thick, h2=thick, cell_mean=st.booleans())
def test_speed_never_increases_with_thickness(v: Vessel, c: float, h1: float, h2: float, cell_mean: bool) -> None:
    lo, hi = sorted((h1, h2))
    s = v.speed_kn([lo, hi], c, thickness_is_cell_mean=cell_mean)
    assert s[1] <= s[0]


@settings(max_examples=200, deadline=None)
@given(v=vessels, h=thick, c1=conc, c2=conc, cell_mean=st.booleans())
def test_speed_never_increases_with_concentration(v: Vessel, h: float, c1: float, c2: float, cell_mean: bool) -> None:
    lo, hi = sorted((c1, c2))
    s = v.speed_kn(h, [lo, hi], thickness_is_cell_mean=cell_mean)
    assert s[1] <= s[0]


@settings(max_examples=100, deadline=None)
@given(v=vessels, h=thick, c=conc)
def test_speed_bounds(v: Vessel, h: float, c: float) -> None:
    s = float(v.speed_kn(h, c))
    assert s == 0.0 or v.speed_at_max_thickness_kn * v.full_conc_speed_factor <= s <= v.open_water_speed_kn


@pytest.mark.parametrize("name", sorted(BUILTINS))
def test_open_water_speed_in_open_water(name: str) -> None:
    v = BUILTINS[name]
    out = v.speed_kn([0.0, 0.0, 2.0, np.nan], [0.0, 0.25, 0.005, 0.0])
    np.testing.assert_allclose(out[[0, 2, 3]], v.open_water_speed_kn)  # c below 1 %: thickness ignored
    assert out[1] == pytest.approx(v.open_water_speed_kn)  # 0 m cell mean at 1/4 cover: no slowdown


@pytest.mark.parametrize("name", sorted(BUILTINS))
def test_closed_beyond_rated_thickness(name: str) -> None:
    v = BUILTINS[name]
    h_max = v.design_max_thickness_m
    at_limit, beyond = v.speed_kn([h_max, h_max * 1.001], 0.25)
    assert at_limit == pytest.approx(v.speed_at_max_thickness_kn)  # the rating point of the h-v curve
    assert beyond == 0.0


def test_speed_curve_values_and_ice_covered_mode() -> None:
    v = _vessel(full_conc_speed_factor=1.0)
    # linear h-v curve: 3 + 12 * (1 - 0.5) = 9 kn at h_eq = 0.5 m
    assert float(v.speed_kn(0.5, 0.6)) == pytest.approx(9.0)
    assert float(v.speed_kn(1.0, 0.5, thickness_is_cell_mean=False)) == pytest.approx(9.0)  # h_eq = 0.5 * 1.0
    curved = _vessel(full_conc_speed_factor=1.0, ice_speed_exponent=0.5)
    assert float(curved.speed_kn(0.25, 0.6)) == pytest.approx(3 + 12 * 0.5)


def test_pack_ice_factor_and_max_concentration() -> None:
    v = _vessel(conc_slowdown_start_frac=0.6, full_conc_speed_factor=0.5, max_conc_frac=0.9)
    s = v.speed_kn(0.0, [0.6, 0.8, 0.9, 0.95])
    np.testing.assert_allclose(s[:3], [15.0, 3 + 12 * 0.75, 3 + 12 * 0.625])
    assert s[3] == 0.0


def test_speed_no_data_and_errors() -> None:
    v = BUILTINS["pc5-research"]
    assert np.isnan(v.speed_kn(np.nan, 0.5)) and np.isnan(v.speed_kn(0.5, np.nan))
    with pytest.raises(InvalidInputError, match=r"conc_frac must lie in \[0, 1\].*look like percent"):
        v.speed_kn(0.5, 50.0)
    with pytest.raises(InvalidInputError, match="thickness_m must lie in"):
        v.speed_kn(-1.0, 0.5)


def test_speed_capped_by_polaris() -> None:
    v = dataclasses.replace(BUILTINS["arc7-lng"], design_max_thickness_m=4.0)  # fast enough for the cap to bind
    # 2.0 m cell mean at 8/10 is 2.5 m floes; aged 3 yr that is heavy MY: PC3 RIO = 10 * (0.6 - 0.8) = -2
    cells = v.assess_polaris([0.0, 1.0, 0.8], [0.0, 0.5, 2.0], [np.nan, np.nan, 3.0])
    assert cells.level.tolist() == [OperatingLevel.NORMAL, OperatingLevel.NORMAL, OperatingLevel.ELEVATED]
    capped = v.speed_kn_capped([0.0, 0.5, 2.0], [0.0, 1.0, 0.8], cells.speed_limit_kn)
    raw = v.speed_kn([0.0, 0.5, 2.0], [0.0, 1.0, 0.8])
    assert raw[2] > 5.0
    np.testing.assert_allclose(capped, np.minimum(raw, [np.inf, np.inf, 5.0]))
    assert float(v.speed_kn_capped(0.5, 1.0, 0.0)) == 0.0
    with pytest.raises(InvalidInputError, match="polaris_limit_kn must lie in"):
        v.speed_kn_capped(0.5, 1.0, -1.0)


# --------------------------------------------------------------------------- fuel and CO2
@settings(max_examples=200, deadline=None)
@given(v=vessels, s1=st.floats(0.0, 25.0), s2=st.floats(0.0, 25.0), f=st.floats(0.0, 1.0))
def test_fuel_increases_with_speed(v: Vessel, s1: float, s2: float, f: float) -> None:
    lo, hi = sorted((s1, s2))
    rate = v.fuel_t_per_day([lo, hi], f)
    assert rate[1] >= rate[0]
    if hi > lo + 1e-3 and f == 0.0:
        assert rate[1] > rate[0]  # the open-water cube law is strictly increasing


@settings(max_examples=100, deadline=None)
@given(v=vessels, s=st.floats(0.0, 25.0), f1=st.floats(0.0, 1.0), f2=st.floats(0.0, 1.0))
def test_fuel_never_decreases_in_ice(v: Vessel, s: float, f1: float, f2: float) -> None:
    lo, hi = sorted((f1, f2))
    rate = v.fuel_t_per_day(s, [lo, hi])
    assert rate[1] >= rate[0] - 1e-9


def test_fuel_values() -> None:
    v = _vessel(ice_fuel_factor=2.0, ice_min_load_frac=0.5)
    assert float(v.fuel_t_per_day(15.0)) == pytest.approx(35.0)  # hotel + propulsion at design speed
    assert float(v.fuel_t_per_day(7.5)) == pytest.approx(5.0 + 30.0 / 8)
    assert float(v.fuel_t_per_day(15.0, 1.0)) == pytest.approx(5.0 + 60.0)
    assert float(v.fuel_t_per_day(3.0, 1.0)) == pytest.approx(5.0 + 15.0)  # minimum load in ice
    assert float(v.fuel_t(48.0, 15.0)) == pytest.approx(70.0)
    with pytest.raises(InvalidInputError, match="in_ice_frac must lie in"):
        v.fuel_t_per_day(10.0, 2.0)
    with pytest.raises(InvalidInputError, match="hours must lie in"):
        v.fuel_t(-1.0, 10.0)


def test_co2_factors() -> None:
    hfo = _vessel(fuel_type="HFO")
    np.testing.assert_allclose(hfo.co2_t([1.0, 10.0]), [3.114, 31.14])
    expected = {FuelType.HFO: 3.114, FuelType.LFO: 3.151, FuelType.MDO: 3.206, FuelType.MGO: 3.206, FuelType.LNG: 2.750}
    assert {f: f.co2_t_per_t_fuel for f in FuelType} == expected
    assert float(_vessel(fuel_type="lng").co2_t(2.0)) == pytest.approx(5.5)
    assert all(f.label for f in FuelType)
    with pytest.raises(InvalidInputError, match="fuel_t must lie in"):
        hfo.co2_t(-1.0)


# --------------------------------------------------------------------------- validation
@pytest.mark.parametrize(
    ("changes", "pattern"),
    [
        ({"open_water_speed_kn": 0.0}, r"open_water_speed_kn must lie in \(0, 40\] kn; got 0.0"),
        ({"open_water_speed_kn": "fast"}, r"open_water_speed_kn must be a finite number"),
        ({"design_max_thickness_m": float("nan")}, r"design_max_thickness_m must be a finite number"),
        ({"speed_at_max_thickness_kn": 20.0}, r"must not exceed open_water_speed_kn"),
        ({"max_conc_frac": 1.5}, r"max_conc_frac must lie in \(0, 1\]"),
        ({"ice_fuel_factor": 0.5}, r"ice_fuel_factor must lie in \[1, 10\]"),
        ({"conc_slowdown_start_frac": 1.0}, r"conc_slowdown_start_frac must lie in \[0, 1\)"),
        ({"ice_class": "PC9"}, r"is not a POLARIS ice class"),
        ({"fuel_type": "coal"}, r"fuel_type 'coal' is not a known fuel; valid: HFO, LFO, MDO, MGO, LNG"),
        ({"name": "  "}, r"name must be a non-empty string"),
        ({"hotel_fuel_t_per_day": True}, r"hotel_fuel_t_per_day must be a finite number"),
    ],
)
def test_vessel_validation(changes: dict[str, object], pattern: str) -> None:
    with pytest.raises(InvalidInputError, match=pattern):
        _vessel(**changes)


def test_normalisation() -> None:
    v = _vessel(ice_class="ia-super", fuel_type="mgo", open_water_speed_kn=14)
    assert v.ice_class is IceClass.IA_SUPER and v.fuel_type is FuelType.MGO
    assert v.design_speed_kn == 14.0 and isinstance(v.open_water_speed_kn, float)
    with pytest.raises(dataclasses.FrozenInstanceError):
        v.name = "other"  # type: ignore[misc]


# --------------------------------------------------------------------------- built-ins and TOML
def test_builtins() -> None:
    assert set(BUILTINS) == {"arc7-lng", "ia-super-bulk", "pc5-research", "open-water"}
    for name, v in BUILTINS.items():
        assert load_vessel(name) is v and load_vessel(name.upper()) is v
    assert BUILTINS["arc7-lng"].ice_class is IceClass.PC3 and BUILTINS["arc7-lng"].fuel_type is FuelType.LNG
    assert BUILTINS["ia-super-bulk"].ice_class is IceClass.IA_SUPER
    assert BUILTINS["pc5-research"].ice_class is IceClass.PC5
    assert BUILTINS["open-water"].ice_class is IceClass.NONE
    builtin_vessels().clear()
    assert len(builtin_vessels()) == 4


@pytest.mark.parametrize("name", sorted(BUILTINS))
def test_toml_round_trip(name: str, tmp_path: Path) -> None:
    v = dataclasses.replace(BUILTINS[name], description='quote " backslash \\ newline \n tab \t')
    path = tmp_path / f"{name}.toml"
    path.write_text(v.to_toml(), encoding="utf-8")
    assert load_vessel(path) == v
    assert load_vessel(str(path)) == v
    assert json.loads(json.dumps(v.to_dict())) == v.to_dict()


def test_handwritten_toml(tmp_path: Path) -> None:
    path = tmp_path / "ship.toml"
    path.write_text(
        'name = "My ship"\nice_class = "1AS"\nopen_water_speed_kn = 13\ndesign_max_thickness_m = 0.6\n'
        'speed_at_max_thickness_kn = 2\npropulsion_fuel_t_per_day = 20\nfuel_type = "mdo"\n',
        encoding="utf-8",
    )
    v = load_vessel(path)
    assert v.ice_class is IceClass.IA_SUPER and v.fuel_type is FuelType.MDO and v.open_water_speed_kn == 13.0


def test_example_toml_documents_every_key() -> None:
    path = VESSEL_ASSETS_DIR / "example.toml"
    with path.open("rb") as handle:
        keys = set(tomllib.load(handle))
    assert keys == {f.name for f in dataclasses.fields(Vessel)}
    assert load_vessel(path).ice_class is IceClass.PC6


def test_unknown_key(tmp_path: Path) -> None:
    path = tmp_path / "ship.toml"
    path.write_text(BUILTINS["pc5-research"].to_toml() + "top_speed = 20.0\n", encoding="utf-8")
    with pytest.raises(InvalidInputError, match=r"ship\.toml: unknown vessel key\(s\) 'top_speed'; valid keys: name, "):
        load_vessel(path)


def test_bad_value(tmp_path: Path) -> None:
    path = tmp_path / "ship.toml"
    text = BUILTINS["pc5-research"].to_toml().replace("open_water_speed_kn = 15.0", "open_water_speed_kn = -3.0")
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InvalidInputError, match=r"ship\.toml: open_water_speed_kn must lie in \(0, 40\] kn; got -3.0"):
        load_vessel(path)


def test_missing_required_key(tmp_path: Path) -> None:
    path = tmp_path / "ship.toml"
    path.write_text('name = "x"\nice_class = "PC5"\n', encoding="utf-8")
    with pytest.raises(InvalidInputError, match=r"missing required vessel key\(s\) open_water_speed_kn"):
        load_vessel(path)


def test_missing_file_and_unknown_name(tmp_path: Path) -> None:
    with pytest.raises(InvalidInputError, match=r"neither a built-in profile \(arc7-lng, .*\) nor an existing TOML"):
        load_vessel(tmp_path / "absent.toml")
    with pytest.raises(InvalidInputError, match=r"'arc9-lng' is neither a built-in profile"):
        load_vessel("arc9-lng")
    with pytest.raises(InvalidInputError, match="must be a built-in vessel name or a TOML path"):
        load_vessel(42)  # type: ignore[arg-type]


def test_bad_toml(tmp_path: Path) -> None:
    path = tmp_path / "ship.toml"
    path.write_text('name = "unterminated\n', encoding="utf-8")
    with pytest.raises(InvalidInputError, match=r"ship\.toml: not valid TOML"):
        load_vessel(path)
    path.write_bytes(b"\xff\xfe\x00bad")
    with pytest.raises(InvalidInputError, match=r"ship\.toml: not (valid TOML|a UTF-8 text file)"):
        load_vessel(path)


def test_from_dict_rejects_non_mapping() -> None:
    with pytest.raises(InvalidInputError, match="must be a table of key = value pairs"):
        Vessel.from_dict([1, 2])  # type: ignore[arg-type]
