"""The code base passes its own ruff configuration (pyproject.toml), including the ban on
importing streamlit inside arctic_core."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_clean() -> None:
    ruff = shutil.which("ruff") or str(Path(sys.executable).with_name("ruff"))
    if not Path(ruff).exists():
        pytest.skip("ruff is not installed (it comes with the test extras)")
    proc = subprocess.run([ruff, "check", "--no-cache", str(ROOT)], capture_output=True, text=True, check=False,
                          cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_core_never_imports_streamlit() -> None:
    offenders = [p.name for p in (ROOT / "arctic_core").rglob("*.py") if "import streamlit" in p.read_text()]
    assert offenders == []
