"""`python -m arctic_core.cli` runs the command line."""

from arctic_core.cli.main import main

raise SystemExit(main())
