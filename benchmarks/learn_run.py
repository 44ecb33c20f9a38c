"""Benchmark: a whole 20-trial learning run of forward 60 cm from its TO reference, in one process, and where its time goes.

The run is :func:`jumpilc_core.sim.learn` (simulation, trial log, update, independent check, joint-reference
change, the run folder's files) into a fresh temporary folder, ``--trials`` trials (default 20) without
stopping at the target, 3D plant on hard ground, with ``--formulation`` (default ``knots``) and, in the same
process, ``--baseline-formulation`` (default ``1ms``). Wall time: median of ``--repeats`` runs (default 5; the
first run of the process is a warm-up, not counted: numba's cache and imports). Where the time goes: one more
run under :mod:`cProfile`, cumulative seconds of the simulation (:func:`jumpilc_core.sim.run_trial`), the update's
build / solve / check (from the updates' own reports) and the rest (files, joint reference, loop), as shares of
the profiled run. Last line: the JSON line of :func:`benchmarks.record.record` (also appended to
``build/benchmarks.jsonl``): ``trials``, ``repeats``, ``formulation``, ``learn_run_s``, ``baseline_learn_run_s``,
``goal_s`` and ``parts_s`` (``simulation``, ``qp_build``, ``qp_solve``, ``qp_check``, ``other``).

    .venv/bin/python benchmarks/learn_run.py [--trials 20] [--repeats 5] [--formulation knots]
"""

from __future__ import annotations

import argparse
import cProfile
import dataclasses
import pstats
import statistics
import sys
import tempfile
import time
import warnings
from pathlib import Path

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.record import ROOT, record  # noqa: E402
from jumpilc_core import ilc, sim  # noqa: E402

warnings.filterwarnings("ignore", category=UserWarning)

GOAL_S = 1.5
"""s: the 20-trial run's wall time aimed at (issue 40)."""


def one_run(formulation: str, trials: int, folder: Path) -> float:
    """Wall time (s) of one learning run into ``folder`` (must not exist)."""
    start = ilc.Start.from_reference(ROOT / "data" / "references" / "fwd60.npz")
    cfg = dataclasses.replace(ilc.ILCConfig(), formulation=formulation)
    t0 = time.perf_counter()
    # every trial simulated and followed by an update (learn_at_target): a run that holds at the target replays its
    # held trials (ilc.loop) and would time the learning only up to the trial that reached
    sim.learn(start, ilc.Target(0.6), folder, cfg=cfg, max_trials=trials, stop_when_reached=False, learn_at_target=True)
    return time.perf_counter() - t0


def parts(formulation: str, trials: int, tmp: Path) -> dict:
    """Seconds per part of one profiled run (module docstring)."""
    prof = cProfile.Profile()
    folder = tmp / "profiled"
    prof.enable()
    wall = one_run(formulation, trials, folder)
    prof.disable()
    stats = pstats.Stats(prof).stats
    simulated = sum(v[3] for (f, _, name), v in stats.items() if name == "run_trial" and f.endswith("rollout.py"))
    reports = list(ilc.load_reports(folder).values())
    qp = {k: sum(float(r.get(f"qp_{k}_s") or 0.0) for r in reports) for k in ("build", "solve", "check")}
    out = {"simulation": simulated, **{f"qp_{k}": v for k, v in qp.items()}}
    out["other"] = max(0.0, wall - sum(out.values()))
    return {k: round(v, 3) for k, v in out.items()} | {"profiled_wall": round(wall, 3)}


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--formulation", default="knots", choices=ilc.config.FORMULATIONS)
    ap.add_argument("--baseline-formulation", default="1ms", choices=ilc.config.FORMULATIONS)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        one_run(args.formulation, 2, tmp / "warm-up")
        walls = {f: [] for f in (args.formulation, args.baseline_formulation)}
        for i in range(args.repeats):
            for f in walls:
                walls[f].append(one_run(f, args.trials, tmp / f"{f}_{i}"))
                print(f"run {i + 1}: {f} {walls[f][-1]:.2f} s", flush=True)
        part = parts(args.formulation, args.trials, tmp)
    share = {k: v / part["profiled_wall"] for k, v in part.items() if k != "profiled_wall"}
    print("where the time goes (profiled run, " + f"{part['profiled_wall']:.2f} s): "
          + ", ".join(f"{k} {part[k]:.2f} s ({100 * share[k]:.0f} %)" for k in share))
    out = {"trials": args.trials, "repeats": args.repeats, "formulation": args.formulation,
           "baseline_formulation": args.baseline_formulation, "goal_s": GOAL_S,
           "learn_run_s": round(statistics.median(walls[args.formulation]), 3),
           "baseline_learn_run_s": round(statistics.median(walls[args.baseline_formulation]), 3), "parts_s": part}
    return record("learn_run", out)


if __name__ == "__main__":
    main()
