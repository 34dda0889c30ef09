"""Speed and memory benchmarks (``bench_*.py``); ``python -m benchmarks`` runs the paper's experiments.

The experiment suite itself ships in the package (``arctic_core.experiments``); its results
land in ``benchmarks/results/`` of a checkout by default.
"""
