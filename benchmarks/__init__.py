"""Timing benchmarks of jumpilc (``benchmarks/README.md``): each script prints one JSON line and appends it to
``build/benchmarks.jsonl`` through :mod:`benchmarks.record`."""
