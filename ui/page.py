"""The set-up every dashboard run needs once: page config, session state, URL settings and the shared sidebar.

``app.py`` (the router) calls :func:`setup` before ``st.navigation``; every page in ``pages/``
calls it too, first thing. Streamlit runs a page script *without* the router when it is in its
v1 multipage mode (a fresh server's first deep link, AppTest reruns of a page file): then the
page's own call does the set-up; under the router it is a no-op.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import streamlit as st

from arctic_core._blas import single_thread
from ui import cache, shell, state, widgets

_UNDER_ROUTER = "page.under_router"


def setup() -> None:
    """Page config, state, solver warm-up, URL settings and the scenario sidebar, once per script run."""
    if st.session_state.get(_UNDER_ROUTER):
        return
    shell.page_run_starts()  # a page run without the router: its session records no first picture (ui/shell.py)
    single_thread()  # once per process: BLAS threads only wait on each other between the sessions' threads
    st.set_page_config(
        page_title="Arctic route planner", page_icon="🧊", layout="wide", initial_sidebar_state="expanded"
    )
    state.init()
    cache.solver_warm_up()
    state.sync_query_params()
    widgets.scenario_sidebar()
    bad = state.get(state.QP_MESSAGES)
    if bad:
        st.warning("Ignored in the link: " + "; ".join(bad), icon=":material/link_off:")
        state.put(state.QP_MESSAGES, [])


@contextlib.contextmanager
def under_router() -> Iterator[None]:
    """Mark this run as routed (pages skip their own set-up) for the duration of ``nav.run()``."""
    st.session_state[_UNDER_ROUTER] = True
    try:
        yield
    finally:
        st.session_state.pop(_UNDER_ROUTER, None)
