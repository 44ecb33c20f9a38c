"""Benchmark: trajectory optimisation of the forward 60 cm reference (CasADi + IPOPT/MUMPS).

Measures, in one process: the cold first call (building the NLP and its derivatives, then solving),
then the IPOPT solve time of ``--repeats`` further solves of the same task (the NLP is built once per
process and configuration and reused). Prints one line per measurement and, last, the JSON line of
:func:`benchmarks.record.record` (also appended to ``build/benchmarks.jsonl``): ``solve_s_median``,
``build_s``, ``cold_total_s``, ``iterations``, ``repeats`` and ``goal_s`` (the solve time aimed at,
:data:`GOAL_S`).

    .venv/bin/python benchmarks/to.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.record import record  # noqa: E402
from jumpilc_core import to  # noqa: E402

GOAL_S = 5
"""The solve time aimed at, s (recorded as ``goal_s``)."""


def measure(repeats: int = 5) -> dict:
    """Time the forward 60 cm reference; return the figures (seconds)."""
    task = to.JumpTask(0.6)
    t0 = time.perf_counter()
    first = to.solve(task)
    cold = time.perf_counter() - t0
    print(f"cold: build {first.meta['build_s']:.2f} s + solve {first.meta['solve_s']:.2f} s "
          f"({first.meta['iterations']} IPOPT iterations), total {cold:.2f} s")
    solves = []
    for i in range(repeats):
        ref = to.solve(task)
        solves.append(ref.meta["solve_s"])
        print(f"warm {i + 1}: solve {ref.meta['solve_s']:.3f} s, {ref.meta['iterations']} iterations, "
              f"{ref.meta['status']}")
    return {"solve_s_median": round(statistics.median(solves), 3), "build_s": round(first.meta["build_s"], 3),
            "cold_total_s": round(cold, 3), "iterations": first.meta["iterations"], "repeats": repeats,
            "goal_s": GOAL_S}


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5, help="warm solves (default: %(default)s)")
    return record("to", measure(ap.parse_args().repeats))


if __name__ == "__main__":
    main()
