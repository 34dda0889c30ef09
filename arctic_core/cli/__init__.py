"""The `arctic-route` command line: one module per command group."""
