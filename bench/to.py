"""Benchmark: trajectory optimisation of the forward 60 cm reference (CasADi + IPOPT/MUMPS).

Measures, in one process: the cold first call (building the NLP and its derivatives, then solving),
then the IPOPT solve time of 5 further solves of the same task (the NLP is built once per process
and configuration and reused). Prints one line per measurement and, last, one JSON line:
``{"solve_s_median": ..., "build_s": ..., "cold_total_s": ..., "iterations": ..., "repeats": 5, "goal_s": 5}``.
Run from the repo root: ``.venv/bin/python bench/to.py``.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

try:
    from jumpilc_core import to
except ImportError:  # run from a checkout without the editable install
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from jumpilc_core import to


def main(repeats: int = 5) -> dict:
    """Time the forward 60 cm reference; return the summary dict (seconds)."""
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
    out = {"solve_s_median": round(statistics.median(solves), 3), "build_s": round(first.meta["build_s"], 3),
           "cold_total_s": round(cold, 3), "iterations": first.meta["iterations"], "repeats": repeats, "goal_s": 5}
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
