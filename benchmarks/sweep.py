"""Benchmark: sweep throughput, cells per minute with 1 and 2 local Dask workers (or on an existing cluster), one grid.

Each run starts from empty folders (nothing is read back). The grid: forward 40-75 cm by 5 cm, flat and on
10 and 20 cm boxes (24 cells), from the cached forward 40 cm skill, 5 trials per cell. ``--scheduler ADDR``
runs the grid on an existing Dask cluster (then no local runs unless ``--workers`` is given). Then the Dask
overhead: a trivial task's round trip through the cluster (local, 2 workers, or the one at ``--scheduler``)
and the cluster's start-up, next to a cell's time. Last line: the JSON line of :func:`benchmarks.record.record`
(also appended to ``build/benchmarks.jsonl``): ``cells``, ``max_trials``, per local run ``workers_W`` (``seconds``,
``cells_per_min``, ``trials``) and ``cells_per_min_W_worker(s)``, ``speedup`` (2 workers against 1), with
``--scheduler`` ``scheduler`` and ``cells_per_min_scheduler``, and ``dask_overhead`` (``workers``, ``start_s``,
``task_round_trip_ms``, ``cell_s``, ``round_trip_per_cell_pct``). The overhead is measured on a 2-worker local
cluster (or the one at ``--scheduler``) whatever ``--workers`` says. ``warm_2_workers`` / ``cells_per_min_2_workers_warm``:
the same grid on a local 2-worker cluster started and warmed (:func:`jumpilc_core.sim.learning.warm_up` in each worker)
before the clock starts: the throughput a long sweep (the map's 135 cells) approaches, without the cluster's start and
each worker's first loading of the kernels, which a 24-cell grid cannot amortise.

    .venv/bin/python benchmarks/sweep.py [--workers 1 2] [--max-trials 5] [--formulation 1ms|knots] [--scheduler ADDR]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.record import record  # noqa: E402
from jumpilc_core import experiments  # noqa: E402
from jumpilc_core.experiments import sweep  # noqa: E402

ROUND_TRIPS = 50
"""Timed trivial tasks of the overhead measurement (after one warm-up)."""


def _workers_key(w: int) -> str:
    return f"cells_per_min_{w}_worker{'s' if w > 1 else ''}"


def timed_sweep(skill, grids, workers: int = 1, scheduler: str | None = None, formulation: str = "knots") -> dict:
    """One sweep from an empty folder: seconds, cells per minute, trials run."""
    n = len(sweep.cells_of(grids))
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        rows = sweep.sweep(skill, grids, Path(tmp) / "sw", workers=workers, scheduler=scheduler, formulation=formulation)
        dt = time.perf_counter() - t0
    return {"seconds": round(dt, 1), "cells_per_min": round(60 * n / dt, 1), "trials": sum(r["trials"] or 0 for r in rows)}


def warm_sweep(skill, grids, workers: int = 2, formulation: str = "knots") -> dict:
    """:func:`timed_sweep` on a local cluster of ``workers`` started and warmed before the clock starts."""
    from jumpilc_core.sim.learning import warm_up

    with experiments.dask_client(workers) as client:
        client.run(warm_up)  # each worker loads its compiled kernels (and solves nothing)
        return timed_sweep(skill, grids, scheduler=client.scheduler.address, formulation=formulation)


def dask_overhead(workers: int = 2, scheduler: str | None = None, repeats: int = ROUND_TRIPS) -> dict:
    """Start-up of :func:`experiments.dask_client` (a local cluster, or connecting) and a trivial task's round trip.

    Round trip: submit ``abs(-i)``, wait for its result; the median over ``repeats`` after one warm-up.
    """
    t0 = time.perf_counter()
    with experiments.dask_client(workers, scheduler) as client:
        start = time.perf_counter() - t0
        client.submit(abs, -1, pure=False).result()
        walls = []
        for i in range(repeats):
            t = time.perf_counter()
            client.submit(abs, -i, pure=False).result()
            walls.append(time.perf_counter() - t)
        n = len(client.scheduler_info()["workers"])
    return {"workers": n, "start_s": round(start, 2), "task_round_trip_ms": round(1000 * statistics.median(walls), 2)}


def cluster_size(scheduler: str) -> int:
    """The number of workers of the Dask cluster at ``scheduler``."""
    with experiments.dask_client(scheduler=scheduler) as client:
        return len(client.scheduler_info()["workers"])


def _line(what: str, n: int, r: dict) -> None:
    print(f"{what}: {n} cells, {r['trials']} trials in {r['seconds']:.1f} s = {r['cells_per_min']:.1f} cells/min",
          flush=True)


def overhead_vs_cell(out: dict, runs: list[tuple[int, dict]], scheduler: str | None) -> dict:
    """:func:`dask_overhead` next to a cell's mean time in one worker (from the run with the fewest workers)."""
    o = dask_overhead(scheduler=scheduler)
    w, r = min(runs, key=lambda wr: wr[0])
    o["cell_s"] = round(r["seconds"] * w / out["cells"], 2)
    o["round_trip_per_cell_pct"] = round(100 * o["task_round_trip_ms"] / 1000 / o["cell_s"], 3)
    print(f"Dask overhead ({o['workers']} workers): a trivial task's round trip {o['task_round_trip_ms']:.2f} ms "
          f"(median of {ROUND_TRIPS}), start-up {o['start_s']:.2f} s; a cell {o['cell_s']:.2f} s (mean): "
          f"{o['round_trip_per_cell_pct']:.3f} % per cell", flush=True)
    return o


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, nargs="*", default=None, help="local runs (default: 1 2; none with --scheduler)")
    ap.add_argument("--max-trials", type=int, default=5)
    ap.add_argument("--formulation", default="knots", choices=("knots", "1ms"), help="the update's QP (default: %(default)s)")
    ap.add_argument("--scheduler", default=None, metavar="ADDR", help="also run on this Dask cluster, e.g. tcp://host:8786")
    args = ap.parse_args()
    local = args.workers if args.workers is not None else ([] if args.scheduler else [1, 2])
    if not local and not args.scheduler:
        ap.error("nothing to run: give --workers N... or --scheduler ADDR")
    skill = experiments.cached_skill("fwd40")
    grids = sweep.load_grids({"x_cm": {"start": 40, "stop": 75, "step": 5}, "z_cm": [0, 10, 20], "max_trials": args.max_trials})
    n = len(sweep.cells_of(grids))
    out, runs = {"cells": n, "max_trials": args.max_trials, "formulation": args.formulation}, []
    for w in local:
        r = out[f"workers_{w}"] = timed_sweep(skill, grids, workers=w, formulation=args.formulation)
        out[_workers_key(w)] = r["cells_per_min"]
        runs.append((w, r))
        _line(f"{w} worker(s)", n, r)
    if len(local) > 1:
        a, b = (out[f"workers_{w}"]["cells_per_min"] for w in local[:2])
        out["speedup"] = round(b / a, 2)
    if 2 in local:
        r = out["warm_2_workers"] = warm_sweep(skill, grids, 2, args.formulation)
        out["cells_per_min_2_workers_warm"] = r["cells_per_min"]
        _line("2 workers, started and warmed before the clock", n, r)
    if args.scheduler:
        r = out["scheduler"] = {"address": args.scheduler, "workers": cluster_size(args.scheduler),
                                **timed_sweep(skill, grids, scheduler=args.scheduler, formulation=args.formulation)}
        out["cells_per_min_scheduler"] = r["cells_per_min"]
        runs.append((r["workers"], r))
        _line(f"cluster {args.scheduler} ({r['workers']} workers)", n, r)
    out["dask_overhead"] = overhead_vs_cell(out, runs, args.scheduler)
    return record("sweep", out)


if __name__ == "__main__":
    main()
