"""The paper's four experiments as one benchmark suite (``python -m benchmarks ...`` or ``arctic-route bench ...``).

Modules: ``common`` (metadata, result files, progress, text tables), ``paper`` (the
paper's published tables), ``convergence`` / ``scalability`` / ``routing`` / ``budget``
(experiments 1-4), ``figures`` (plotly builders shared with the dashboard page),
``cli`` (the argparse commands). ``bench_core.py`` is the separate core-speed script.
"""
