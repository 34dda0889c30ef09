"""``python -m benchmarks``: the same commands as ``arctic-route bench``."""

from __future__ import annotations

import sys

from arctic_core.experiments.cli import main

if __name__ == "__main__":
    sys.exit(main())
