"""``python -m benchmarks``: the same commands as ``arctic-route bench``."""

from __future__ import annotations

import sys

from benchmarks.cli import main

if __name__ == "__main__":
    sys.exit(main())
