"""`python -m arctic_core.experiments`: the paper's four experiments."""

from arctic_core.experiments.cli import main

raise SystemExit(main())
