"""The conventional alternative on searoute's network: known distances, canals named, Arctic passages excluded."""

from __future__ import annotations

import numpy as np
import pytest

from arctic_core import conventional as conv
from arctic_core.errors import InvalidInputError
from arctic_core.voyage.profiles import load_vessel

BERING = (65.9, -169.0)
SABETTA = (71.27, 72.07)
SHANGHAI = (31.2, 122.0)
KOLYMA = (70.49, 161.12)
#: searoute 1.6 `searoute([-169.0, 65.9], [72.07, 71.27])`, node to node (the measured figure, via Panama).
MEASURED_KM = 23_599.0


def _arctic_transit(r: dict) -> bool:
    lat, lng = np.asarray(r["lat"]), np.asarray(r["lng"]) % 360.0
    return bool(np.any((lat > conv.NSR_MIN_LAT + 2) & (lng > conv.NSR_LNG[0] + 5) & (lng < conv.NSR_LNG[1])))


def test_bering_to_sabetta_matches_the_measured_figure_and_avoids_the_arctic() -> None:
    r = conv.conventional_route(BERING, SABETTA, "arc7-lng")
    assert r["available"]
    assert r["network_km"] == pytest.approx(MEASURED_KM, rel=0.005)
    assert r["km"] == pytest.approx(MEASURED_KM, rel=0.03)  # plus the two great-circle joins to the network
    assert r["km"] - r["network_km"] == pytest.approx(sum(r["snap_km"].values()))
    assert r["via"] == "Panama"  # the shortest non-Arctic way; Suez is the other canal's route below
    suez = r["alternatives"]["without_panama"]
    assert suez["via"] == "Suez" and "Suez Canal" in suez["passages"]
    assert suez["km"] > r["km"] + 5_000
    for route in (r, suez):
        assert "Northwest Passage" not in route["passages"]
        assert "Northern Sea Route" not in route["passages"]
    assert not _arctic_transit(r)
    assert set(r["excluded"]) == {"Northwest Passage", "Northern Sea Route"}


def test_sabetta_to_shanghai_goes_via_suez() -> None:
    r = conv.conventional_route(SABETTA, SHANGHAI, "arc7-lng")
    assert r["available"] and r["via"] == "Suez"
    assert "Suez Canal" in r["passages"] and "Northern Sea Route" not in r["passages"]
    assert not _arctic_transit(r)
    assert 20_000 < r["km"] < 26_000


def test_time_fuel_and_co2_follow_the_vessel_at_open_water_speed() -> None:
    v = load_vessel("ia-super-bulk")
    r = conv.conventional_route(BERING, SABETTA, v)
    assert r["speed_kn"] == v.open_water_speed_kn
    assert r["hours"] == pytest.approx(r["km"] / (v.open_water_speed_kn * 1.852))
    assert r["fuel_t"] == pytest.approx(float(v.fuel_t_per_day(v.open_water_speed_kn)) * r["days"])
    assert r["co2_t"] == pytest.approx(float(v.co2_t(r["fuel_t"])))


def test_a_port_on_the_northern_sea_route_has_no_conventional_route() -> None:
    r = conv.conventional_route(BERING, KOLYMA)
    assert not r["available"]
    assert "Arctic passages" in r["reason"]


def test_network_labels_the_nsr_but_not_the_kara_approach() -> None:
    net = conv.network()
    nsr = net.edge_passage == "nsr"
    assert nsr.sum() > 10
    lng_u = net.lng[net.edge_u[nsr]] % 360.0
    assert np.all(lng_u >= conv.NSR_LNG[0])
    kara = (net.lat[net.edge_u] > 70) & (net.lng[net.edge_u] > 60) & (net.lng[net.edge_u] < 76)
    assert kara.any() and not np.any(nsr & kara)


def test_savings_and_bad_points() -> None:
    c = {"available": True, "km": 20_000.0, "hours": 600.0, "fuel_t": 3_000.0, "co2_t": 9_000.0}
    s = conv.savings({"km": 5_000.0, "hours": 240.0, "fuel_t": 900.0, "co2_t": 2_500.0}, c)
    assert s == {"save_km": 15_000.0, "save_fuel_t": 2_100.0, "save_co2_t": 6_500.0, "save_days": 15.0}
    assert all(np.isnan(v) for v in conv.savings({"km": 1.0}, {"available": False}).values())
    with pytest.raises(InvalidInputError):
        conv.conventional_route((95.0, 0.0), SABETTA)
    with pytest.raises(InvalidInputError):
        conv.conventional_route("north", SABETTA)
