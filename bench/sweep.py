"""Sweep throughput: cells per minute with 1 and 2 local Dask workers on the same small grid.

Each run starts from empty folders (nothing is read back). The grid: forward 40-75 cm by 5 cm, flat and on
10 and 20 cm boxes (24 cells), from the cached forward 40 cm skill, 5 trials per cell. One final JSON line.

    .venv/bin/python bench/sweep.py [--workers 1 2] [--max-trials 5]
"""

import argparse
import json
import tempfile
import time
from pathlib import Path

from jumpilc_core import experiments, sweep


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--max-trials", type=int, default=5)
    args = ap.parse_args()
    skill = experiments.cached_skill("fwd40")
    grids = sweep.load_grids({"x_cm": {"start": 40, "stop": 75, "step": 5}, "z_cm": [0, 10, 20], "max_trials": args.max_trials})
    n = len(sweep.cells_of(grids))
    out = {"cells": n, "max_trials": args.max_trials}
    for w in args.workers:
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            rows = sweep.sweep(skill, grids, Path(tmp) / "sw", workers=w)
            dt = time.perf_counter() - t0
        trials = sum(r["trials"] or 0 for r in rows)
        out[f"workers_{w}"] = {"seconds": round(dt, 1), "cells_per_min": round(60 * n / dt, 1), "trials": trials}
        print(f"{w} worker(s): {n} cells, {trials} trials in {dt:.1f} s = {60 * n / dt:.1f} cells/min", flush=True)
    if len(args.workers) > 1:
        a, b = (out[f"workers_{w}"]["cells_per_min"] for w in args.workers[:2])
        out["speedup"] = round(b / a, 2)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
