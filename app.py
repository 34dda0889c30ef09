"""Dashboard router: the shared set-up (ui.page) and st.navigation over the pages in pages/."""

from __future__ import annotations

from pathlib import Path

import streamlit as st

from ui import page, shell, state

PAGES = Path(__file__).resolve().parent / "pages"

shell.router_run_starts()  # a session's first query string, before page.setup() writes the link
page.setup()
nav = st.navigation(
    [
        st.Page(str(PAGES / "1_Route_planner.py"), title="Route planner", icon=":material/route:", default=True),
        st.Page(str(PAGES / "2_Compare.py"), title="Compare runs", icon=":material/compare_arrows:"),
        st.Page(str(PAGES / "3_Data.py"), title="Ice data", icon=":material/database:"),
        st.Page(str(PAGES / "4_Benchmarks.py"), title="Benchmarks", icon=":material/speed:"),
        st.Page(str(PAGES / "5_Sweep.py"), title="What-if sweep", icon=":material/scatter_plot:"),
        st.Page(str(PAGES / "6_Under_way.py"), title="Under way", icon=":material/sailing:"),
    ]
)
state.mirror_on_page_switch(nav.url_path)  # every page keeps the shareable link
shell.opened_on(nav.url_path)  # the planner's link remembers its first picture (ui/shell.py)
with page.under_router():
    nav.run()
