"""Artifacts I/O, the command line, config documentation, preflight checks and workflow state."""
