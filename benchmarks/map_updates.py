"""Benchmark: every knot-QP update of the generalisation map, in one process, or of a finished ``make figures``.

Default: the map's grid (``--grid``, default ``data/grids/generalisation.yaml``, from the forward 40 cm skill, as
notebook 07 runs it) learned cell after cell in this process (no Dask: the updates do not share the cores), into a
temporary folder, with :func:`jumpilc_core.ilc.knot_solve.solve_knot_qp` wrapped to record each update's solve time and
the kernel that settled it (or "knot QP failed", where the update then used the 1 ms QP), and
:func:`jumpilc_core.ilc.ilc_update` to record the whole update (build + solve + check, the 1 ms QP's included). ``--scan DIR``: instead, read every ``updates.json`` under DIR (a ``build/`` folder after ``make figures``) and
report its knot-formulation updates' time (build + solve + check from each report). ``--tree DIR``: import
``jumpilc_core`` from the checkout DIR (a worktree of another commit) instead of this one, for an A/B in one sitting.

Last line: the JSON line of :func:`benchmarks.record.record` (also appended to ``build/benchmarks.jsonl``):
``source`` (``map`` or the scanned folder), ``updates``, ``knot_updates``, ``to_1ms`` (updates that left the knot QP
for the 1 ms one), ``median_ms``, ``p90_ms``, ``p99_ms``, ``max_ms``, ``above_50ms``, ``by_solver`` (update counts per
solver, by the first words of its name), with the map also ``seconds`` (the whole grid) and ``slowest`` (the five
slowest updates: ms, solver, cell).

    .venv/bin/python benchmarks/map_updates.py [--grid data/grids/generalisation.yaml] [--tree DIR]
    .venv/bin/python benchmarks/map_updates.py --scan build
"""

from __future__ import annotations

import argparse
import collections
import json
import sys
import tempfile
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
warnings.filterwarnings("ignore", category=UserWarning)


def _summary(times_s: list[float], solvers: list[str], to_1ms: int) -> dict:
    import numpy as np

    t = np.asarray(times_s) * 1e3
    return {"knot_updates": len(t), "to_1ms": to_1ms, "median_ms": round(float(np.median(t)), 1),
            "p90_ms": round(float(np.percentile(t, 90)), 1), "p99_ms": round(float(np.percentile(t, 99)), 1),
            "max_ms": round(float(t.max()), 1), "above_50ms": int((t > 50).sum()),
            "by_solver": dict(collections.Counter(solvers).most_common())}


def _kind(solver: str) -> str:
    """A solver's name to its first words (the kernel, or PIQP, or the 1 ms QP's solver)."""
    return " ".join(solver.split(" (")[0].split()[:3])


def scan(folder: Path) -> dict:
    """The knot-formulation updates of every ``updates.json`` under ``folder``."""
    times, solvers, to_1ms, total = [], [], 0, 0
    for f in sorted(folder.rglob("updates.json")):
        try:
            reports = json.loads(f.read_text())
        except (OSError, ValueError):
            continue
        for r in reports.values():
            if not isinstance(r, dict) or r.get("qp_solve_s") is None:  # a held trial's report: no update
                continue
            total += 1
            if "1 ms QP (knot QP" in (r.get("qp_status") or ""):
                to_1ms += 1
            if r.get("formulation") == "knots":
                times.append(r.get("qp_build_s", 0.0) + r["qp_solve_s"] + r.get("qp_check_s", 0.0))
                solvers.append(_kind(r.get("solver", "")))
    return {"source": str(folder), "updates": total, **_summary(times, solvers, to_1ms)}


def map_run(grid: Path) -> dict:
    """The map's grid learned in this process, every update recorded."""
    from jumpilc_core.experiments import sweep
    from jumpilc_core.ilc import update

    solve, step = update.solve_knot_qp, update.ilc_update
    recs, cell = [], {"id": ""}

    def solve_recorded(pb, cfg, name="this trial"):
        try:
            out = solve(pb, cfg, name)
        except Exception:  # the update then uses the 1 ms QP (its time still counted, as the update's)
            recs.append({"solver": "knot QP failed", "cell": cell["id"]})
            raise
        recs.append({"solver": _kind(out.solver), "cell": cell["id"]})
        return out

    def update_recorded(*args, **kwargs):
        n, t0 = len(recs), time.perf_counter()
        u, report = step(*args, **kwargs)
        if len(recs) > n:
            recs[-1].update(s=time.perf_counter() - t0, formulation=report["formulation"])
        return u, report

    run_cell = sweep.run_cell

    def cell_recorded(args):
        cell["id"] = args[2].id
        return run_cell(args)

    update.solve_knot_qp, update.ilc_update, sweep.run_cell = solve_recorded, update_recorded, cell_recorded
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        sweep.sweep(ROOT / "data" / "skills" / "fwd40.npz", grid, Path(tmp) / "sweep", workers=1)
    seconds = time.perf_counter() - t0
    done = [r for r in recs if "s" in r]
    slowest = sorted(done, key=lambda r: -r["s"])[:5]
    return {"source": "map", "grid": str(grid), "seconds": round(seconds, 1), "updates": len(recs),
            **_summary([r["s"] for r in done], [r["solver"] for r in done],
                       sum(r.get("formulation") == "1ms" for r in done)),
            "slowest": [[round(r["s"] * 1e3, 1), r["solver"], r["cell"]] for r in slowest]}


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", default=str(ROOT / "data" / "grids" / "generalisation.yaml"))
    ap.add_argument("--scan", metavar="DIR", help="read a finished make figures' updates.json files instead")
    ap.add_argument("--tree", metavar="DIR", help="import jumpilc_core from this checkout (another commit)")
    args = ap.parse_args()
    sys.path.insert(0, str(Path(args.tree).resolve() if args.tree else ROOT))
    sys.path.insert(1, str(ROOT))  # benchmarks.record from this checkout
    from benchmarks.record import record

    out = scan(Path(args.scan)) if args.scan else map_run(Path(args.grid))
    if args.tree:
        out["tree"] = str(args.tree)
    print(json.dumps({k: v for k, v in out.items() if k != "slowest"}))
    return record("map_updates", out)


if __name__ == "__main__":
    main()
