"""The dashboard's server: ``streamlit run dashboard.py`` (what ``scripts/run.sh`` starts).

Streamlit's own server (``st.App`` over the router ``app.py``) with one addition in front of it,
``ui.shell.PlannerShell``: the planner's page arrives with the first picture of its ice already in it
(for a link a session has opened before), so the ice is on screen while Streamlit's page loads.
``streamlit run app.py`` still works: the same dashboard without that first picture.
"""

from __future__ import annotations

from pathlib import Path

from starlette.middleware import Middleware
from streamlit.starlette import App

from ui.shell import PlannerShell

app = App(str(Path(__file__).resolve().parent / "app.py"), middleware=[Middleware(PlannerShell)])
