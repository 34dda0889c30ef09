"""AppTest of every dashboard page: loads cleanly, the exact solver gives a route and metrics, bad input errors."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from streamlit.testing.v1 import AppTest

APP = str(Path(__file__).resolve().parents[1] / "app.py")
METRICS = ("Objective", "Gap to optimum", "Selected nodes", "Distance", "Zigzag", "CO2", "Solve time")


def _app() -> AppTest:
    at = AppTest.from_file(APP, default_timeout=120)
    at.query_params["preset"] = "small"
    return at.run()


def _button(at: AppTest, label: str):
    return next(b for b in at.button if b.label == label)


def test_planner_loads_and_shows_live_exact_route() -> None:
    at = _app()
    assert not at.exception
    assert not at.error
    labels = {m.label for m in at.metric}
    assert set(METRICS) <= labels
    assert at.session_state["solve.live"] is not None


def test_run_exact_keeps_a_route_with_metrics() -> None:
    at = _app()
    _button(at, "Run and keep").click().run()
    assert not at.exception
    runs = at.session_state["runs.list"]
    assert len(runs) == 1
    run = runs[0]
    assert run.summary["status"] == "optimal"
    assert run.gap_pct == pytest.approx(0.0)
    assert run.summary["km"] > 100 and len(run.cells) >= 2
    assert any(md.value.startswith("**Run #1 exact**") for md in at.markdown)


def test_slider_re_solves_fast_without_rebuilding_the_grid() -> None:
    at = _app()
    before = at.session_state["solve.live"]
    t0 = time.perf_counter()
    at.slider(key="w.W_thick").set_value(4.0).run()
    wall = time.perf_counter() - t0
    after = at.session_state["solve.live"]
    assert not at.exception
    assert after is not before and after.request.weights.W_thick == 4.0
    assert after.wall_s < 0.3, f"re-solve took {after.wall_s * 1000:.0f} ms"
    assert wall < 2.0  # the whole rerun, AppTest overhead included


def test_bad_coordinate_shows_an_error_and_keeps_runs() -> None:
    at = _app()
    _button(at, "Run and keep").click().run()
    at.text_input(key="route.coord_input").set_value("91, 400")
    _button(at, "Set start").click().run()
    assert not at.exception
    assert any("out of range" in e.value for e in at.error)
    assert len(at.session_state["runs.list"]) == 1


def test_land_point_warns() -> None:
    at = _app()
    at.text_input(key="route.coord_input").set_value("67.0, 172.0")  # Chukotka, inland
    _button(at, "Set goal").click().run()
    assert not at.exception
    assert any("land" in w.value or "outside" in w.value for w in at.warning)


def test_compare_page_with_runs() -> None:
    at = _app()
    _button(at, "Run and keep").click().run()
    at.selectbox(key="solve.solver").set_value("exact")
    _button(at, "Run and keep").click().run()
    at.switch_page("pages/2_Compare.py").run()
    assert not at.exception
    assert not at.error
    assert len(at.dataframe) >= 1
    assert any(b.label == "Remove" for b in at.button)


def test_compare_page_empty() -> None:
    at = _app()
    at.switch_page("pages/2_Compare.py").run()
    assert not at.exception
    assert any("No runs yet" in i.value for i in at.info)


def test_data_page_loads_and_rejects_a_bad_upload_path(tmp_path: Path) -> None:
    at = _app()
    at.switch_page("pages/3_Data.py").run()
    assert not at.exception
    assert any("Warning thresholds" in md.value for md in at.markdown)
    bad = tmp_path / "bad.nc"
    bad.write_bytes(b"this is not a NetCDF file")
    at.radio(key="data.source").set_value("File path").run()
    at.text_input(key="data.path_input").set_value(str(bad)).run()
    _button(at, "Load the file").click().run()
    assert not at.exception
    assert at.error, "a bad file must show an error"
    assert at.session_state["data.path"] is None  # still on the default data


def test_data_page_uses_a_valid_file(tmp_path: Path) -> None:
    from arctic_core.data import scenario as synth

    path = synth.write_default_scenario(tmp_path / "ice.nc", days=2)
    at = _app()
    at.switch_page("pages/3_Data.py").run()
    at.radio(key="data.source").set_value("File path").run()
    at.text_input(key="data.path_input").set_value(str(path)).run()
    _button(at, "Load the file").click().run()
    assert not at.exception
    assert not at.error
    assert at.session_state["data.path"] == str(path)
