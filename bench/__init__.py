"""Benchmarks: `python -m bench` prints the table (figures, not timed tests)."""
