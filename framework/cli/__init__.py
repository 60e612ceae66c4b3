"""The ``mantra`` command line (typer)."""
