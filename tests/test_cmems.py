"""cmems: the subset request, the credential check, and the call (no network: the toolkit is patched)."""

from __future__ import annotations

import argparse
import base64
import inspect
import json
from pathlib import Path
from typing import Any

import copernicusmarine
import pytest

from arctic_core.cli import data as cli_data
from arctic_core.data import cmems
from arctic_core.errors import DataError, InvalidInputError

ENV = ("COPERNICUSMARINE_SERVICE_USERNAME", "COPERNICUSMARINE_SERVICE_PASSWORD", "COPERNICUS_MARINE_SERVICE_USERNAME",
       "COPERNICUS_MARINE_SERVICE_PASSWORD", "COPERNICUSMARINE_MYOCEAN_AUTH", "COPERNICUSMARINE_CREDENTIALS_DIRECTORY")
#: The real toolkit's keyword arguments (read before any test patches ``subset``).
SUBSET_PARAMS = frozenset(inspect.signature(copernicusmarine.subset).parameters)


@pytest.fixture(autouse=True)
def no_credentials(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """An empty HOME and no credential variables; the toolkit must never be reached by accident."""
    home = tmp_path / "home"
    home.mkdir()
    monkeypatch.setenv("HOME", str(home))
    for name in ENV:
        monkeypatch.delenv(name, raising=False)

    def forbidden(**_: Any) -> None:
        pytest.fail("copernicusmarine.subset called")

    monkeypatch.setattr(copernicusmarine, "subset", forbidden)
    return home


EXPECTED = {
    "dataset_id": "cmems_mod_glo_phy_anfc_0.083deg_P1D-m",
    "variables": ["sithick", "siage", "siconc", "sisnthick", "usi", "vsi"],
    "minimum_longitude": 20.0,
    "maximum_longitude": 195.0,
    "minimum_latitude": 60.0,
    "maximum_latitude": 85.0,
    "start_datetime": "2024-11-01T00:00:00",
    "end_datetime": "2024-11-05T00:00:00",
    "output_filename": "nsr.nc",
    "output_directory": "data",
    "file_format": "netcdf",
    "overwrite": True,
}


@pytest.mark.parametrize("bbox", [(60, 85, 20, 195), (60, 85, 20, -165), (60, 85, 380 - 360, 195)])
def test_build_subset_request(bbox: tuple[float, float, float, float]) -> None:
    req = cmems.build_subset_request(bbox, "2024-11-01", "2024-11-05", output=Path("data/nsr.nc"))
    assert req == EXPECTED


def test_request_keys_match_toolkit_signature() -> None:
    req = cmems.build_subset_request((60, 85, 20, 195), "2024-11-01", "2024-11-01")
    assert set(req) <= SUBSET_PARAMS, set(req) - SUBSET_PARAMS


def test_request_west_of_antimeridian_normalised() -> None:
    req = cmems.build_subset_request((66, 70, 190, 200), "2024-01-01", "2024-01-02")
    assert (req["minimum_longitude"], req["maximum_longitude"]) == (-170.0, -160.0)


@pytest.mark.parametrize(("args", "match"), [
    (((80, 70, 0, 10), "2024-01-01", "2024-01-02"), "latitudes"),
    (((60, 70, 0, 0), "2024-01-01", "2024-01-02"), "zero longitude"),
    (((60, 70, 0, 10), "2024-01-05", "2024-01-02"), "before"),
    (((60, 70, 0, 10), "01/05/2024", "2024-01-02"), "YYYY-MM-DD"),
    (((60, 70), "2024-01-01", "2024-01-02"), "bbox"),
])
def test_request_errors(args: tuple[Any, ...], match: str) -> None:
    with pytest.raises(InvalidInputError, match=match):
        cmems.build_subset_request(*args)


def test_output_must_be_netcdf() -> None:
    with pytest.raises(InvalidInputError, match=r"\.nc"):
        cmems.build_subset_request((60, 70, 0, 10), "2024-01-01", "2024-01-02", output="x.zarr")


def test_parse_bbox() -> None:
    assert cmems.parse_bbox("60,85,20,195") == (60.0, 85.0, 20.0, 195.0)
    with pytest.raises(InvalidInputError, match="LAT0,LAT1,LON0,LON1"):
        cmems.parse_bbox("60,85,20")


def test_missing_credentials_message() -> None:
    req = cmems.build_subset_request((60, 85, 20, 195), "2024-11-01", "2024-11-05")
    assert cmems.find_credentials() is None
    with pytest.raises(DataError) as err:
        cmems.fetch_cmems(req)
    msg = str(err.value)
    assert "copernicusmarine login" in msg and "COPERNICUSMARINE_SERVICE_USERNAME" in msg
    assert "COPERNICUSMARINE_SERVICE_PASSWORD" in msg


def _capture(monkeypatch: pytest.MonkeyPatch) -> list[dict[str, Any]]:
    calls: list[dict[str, Any]] = []

    class Response:
        def __init__(self, path: Path) -> None:
            self.file_path = path

    def fake_subset(**kwargs: Any) -> Response:
        calls.append(kwargs)
        out = Path(kwargs["output_directory"]) / kwargs["output_filename"]
        out.write_bytes(b"CDF")
        return Response(out)

    monkeypatch.setattr(copernicusmarine, "subset", fake_subset)
    return calls


def test_fetch_with_environment_credentials(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("COPERNICUSMARINE_SERVICE_USERNAME", "u")
    monkeypatch.setenv("COPERNICUSMARINE_SERVICE_PASSWORD", "p")
    calls = _capture(monkeypatch)
    req = cmems.build_subset_request((60, 85, 20, 195), "2024-11-01", "2024-11-05", output=tmp_path / "a.nc")
    assert cmems.fetch_cmems(req) == tmp_path / "a.nc"
    assert calls == [req]  # exactly the request, no credentials added


def test_fetch_with_explicit_credentials(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    calls = _capture(monkeypatch)
    req = cmems.build_subset_request((60, 85, 20, 195), "2024-11-01", "2024-11-05", output=tmp_path / "a.nc")
    cmems.fetch_cmems(req, username="me", password="secret")
    assert calls[0] == {**req, "username": "me", "password": "secret"}


def test_login_file_and_netrc_are_found(no_credentials: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    login = no_credentials / ".copernicusmarine" / ".copernicusmarine-credentials"
    login.parent.mkdir()
    login.write_bytes(base64.standard_b64encode(b"[credentials]\nusername = me\npassword = pw\n"))
    assert cmems.find_credentials() == str(login)
    login.unlink()
    alt = no_credentials / "elsewhere"
    alt.mkdir()
    (alt / ".copernicusmarine-credentials").write_bytes(base64.standard_b64encode(
        b"[credentials]\nusername = me\npassword = pw\n"))
    monkeypatch.setenv("COPERNICUSMARINE_CREDENTIALS_DIRECTORY", str(alt))
    assert cmems.find_credentials() == str(alt / ".copernicusmarine-credentials")
    monkeypatch.delenv("COPERNICUSMARINE_CREDENTIALS_DIRECTORY")
    netrc = no_credentials / ".netrc"
    netrc.write_text("machine default_host login me password pw\n")
    netrc.chmod(0o600)
    assert cmems.find_credentials() == str(netrc)


def test_toolkit_failure_is_data_error(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    def broken(**_: Any) -> None:
        raise RuntimeError("dataset not found")

    monkeypatch.setattr(copernicusmarine, "subset", broken)
    req = cmems.build_subset_request((60, 85, 20, 195), "2024-11-01", "2024-11-05", output=tmp_path / "a.nc")
    with pytest.raises(DataError, match="dataset not found"):
        cmems.fetch_cmems(req, username="u", password="p")


def test_cli_fetch_dry_run(capsys: pytest.CaptureFixture[str]) -> None:
    parser = argparse.ArgumentParser()
    cli_data.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["data", "fetch-cmems", "--bbox", "60,85,20,195", "--start", "2024-11-01",
                              "--end", "2024-11-05", "--out", "data/nsr.nc", "--dry-run"])
    assert args.func(args) == 0
    assert json.loads(capsys.readouterr().out) == EXPECTED


def test_cli_fetch_without_credentials(tmp_path: Path) -> None:
    parser = argparse.ArgumentParser()
    cli_data.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["data", "fetch-cmems", "--bbox", "60,85,20,195", "--start", "2024-11-01",
                              "--end", "2024-11-05", "--out", str(tmp_path / "x.nc")])
    with pytest.raises(DataError, match="copernicusmarine login"):
        args.func(args)
