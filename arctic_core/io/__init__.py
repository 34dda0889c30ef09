"""Route and cell exchange formats written and read by the tool."""
