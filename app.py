"""Dashboard router: page config, the shared sidebar (scenario), and st.navigation over app_pages/.

The pages live in ``app_pages/``, not ``pages/``: Streamlit 1.68 still switches to its
v1 multipage mode whenever a ``pages/`` folder sits beside the entry point, until the
first ``st.navigation`` call of the process. That mode runs a page script *without*
this router on every ``AppTest`` rerun and on a fresh server's first deep link, so the
shared state and sidebar would be missing (measured: KeyError on the second AppTest run).
"""

from __future__ import annotations

import logging
from pathlib import Path

import streamlit as st

from ui import cache, state, widgets

ROOT = Path(__file__).resolve().parent
log = logging.getLogger("arctic_dashboard")

st.set_page_config(page_title="Arctic route planner", page_icon="🧊", layout="wide", initial_sidebar_state="expanded")
state.init()
cache.solver_warm_up()
state.sync_query_params()

pages = [
    st.Page(
        str(ROOT / "app_pages" / "1_Route_planner.py"), title="Route planner", icon=":material/route:", default=True
    ),
    st.Page(str(ROOT / "app_pages" / "2_Compare.py"), title="Compare runs", icon=":material/compare_arrows:"),
    st.Page(str(ROOT / "app_pages" / "3_Data.py"), title="Ice data", icon=":material/database:"),
]
benchmarks = ROOT / "app_pages" / "4_Benchmarks.py"  # hook: the benchmarks page lands in a later issue
if benchmarks.is_file():
    pages.append(st.Page(str(benchmarks), title="Benchmarks", icon=":material/speed:"))

nav = st.navigation(pages)
widgets.scenario_sidebar()
nav.run()
