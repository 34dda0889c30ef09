"""The benchmark suite's quick paths on tiny sizes write CSV/JSON with metadata; the Benchmarks page loads."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from arctic_core.experiments import common, routing_runs, synthetic_runs

ROOT = Path(__file__).resolve().parents[1]

META_KEYS = {"experiment", "mode", "date_utc", "seeds", "settings", "machine", "versions", "git"}


def _check(out: Path, name: str) -> dict:
    assert (out / f"{name}.csv").is_file()
    data = json.loads((out / f"{name}.json").read_text())
    assert set(data["meta"]) >= META_KEYS
    assert data["meta"]["mode"] == "quick" and data["meta"]["versions"]["python"]
    assert data["rows"]
    return data


def test_convergence_and_scalability_tiny(tmp_path):
    synthetic_runs.convergence(
        quick=True,
        sizes=[21],
        time_limit_s=10,
        cqm_time_s=0.5,
        cqm_repeats=1,
        backends=["gurobi", "cqm-local", "dwave-hybrid"],
        out_dir=tmp_path,
    )
    data = _check(tmp_path, "convergence")
    assert {r["backend"] for r in data["summary"]} == {"gurobi", "cqm-local", "dwave-hybrid"}
    assert (tmp_path / "convergence_trajectory.csv").is_file()
    synthetic_runs.scalability(
        quick=True,
        sizes=[10, 21],
        time_limit_s=5,
        cqm_time_s=0.3,
        cqm_repeats=1,
        backends=["scip", "cqm-local"],
        out_dir=tmp_path,
    )
    data = _check(tmp_path, "scalability")
    assert "largest_proven" in data["meta"]
    assert (tmp_path / "scalability.html").is_file()


def test_routing_and_budget_tiny(tmp_path):
    routing_runs.routing(
        quick=True, presets=["small"], solvers=["exact", "cqm-local", "gurobi"], time_limit_s=2, out_dir=tmp_path
    )
    data = _check(tmp_path, "routing")
    rows = {r["solver"]: r for r in data["rows"]}
    assert rows["exact"]["gap_pct"] == pytest.approx(0.0)
    assert rows["cqm-local"]["gap_pct"] >= -1e-9
    assert rows["gurobi"]["status"] in ("error", "not run")  # the pip licence is too small for a corridor
    assert data["routes"]["small"]["field"]["thickness_m"]
    routing_runs.budget(quick=True, preset="small", budgets_s=[1.0], seeds=[0], out_dir=tmp_path)
    data = _check(tmp_path, "budget")
    assert any(r["solver"] == "dwave-hybrid" for r in data["rows"])


def test_cli_entry_points(tmp_path, capsys):
    from arctic_core.experiments.cli import main

    assert (
        main(
            [
                "convergence",
                "--quick",
                "--sizes",
                "10",
                "--time-limit",
                "5",
                "--cqm-time",
                "0.3",
                "--repeats",
                "1",
                "--solvers",
                "cqm-local",
                "--out-dir",
                str(tmp_path),
            ]
        )
        == 0
    )
    assert "Table solver_perf" in capsys.readouterr().out
    assert common.load_results("convergence", tmp_path)["rows"]


def test_benchmarks_page_loads(tmp_path, monkeypatch):
    from streamlit.testing.v1 import AppTest

    at = AppTest.from_file(str(ROOT / "pages" / "4_Benchmarks.py"), default_timeout=60)
    at.run()
    assert not at.exception


def test_stream_suite_reports_failure():
    out = list(common.stream_suite(["no-such-experiment"]))
    assert out[-1] == 2  # argparse's exit code, after the error lines
    assert any("invalid choice" in str(x) for x in out[:-1])
