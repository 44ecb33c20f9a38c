"""Benchmark: one ILC update (build + solve + independent check) per stage, as the learner runs it.

Measured on the first simulated trial of the forward 60 cm reference (3D plant, hard ground): the
learner's update :func:`jumpilc_core.ilc.ilc_update` with ``--formulation`` (default ``knots``, the QP on the
10 ms knot grid, :mod:`jumpilc_core.ilc.knots`) and ``--qp-solver`` (default PIQP) and, in the same run, the
baseline (``--baseline-formulation``, default ``1ms``, with ``--baseline-solver``, default PIQP: the 1 ms
path of issue 14), median of ``--repeats`` calls per stage each, with the build / solve / check split. ``--dense`` adds the paper's compact QP with the dense condensed Hessian (seconds).
``--filing-baseline REV`` (e.g. ``dbb4d92``, where issue 40 was filed) also times REV's own 1 ms PIQP path in the same
run: REV checked out in a detached worktree under ``build/benchmarks/``, its ``bench/ilc_qp.py`` run in a subprocess
before and after the measurements above (pinned to this process's CPUs), the two medians per stage averaged
(``filing_stageK_s``, ``ratio_min_filing``): the path the issue's "today's 1 ms PIQP path" named, which later
commits made faster too.
Prints a line per stage and, last, the JSON line of :func:`benchmarks.record.record` (also appended to
``build/benchmarks.jsonl``): ``solver``, ``baseline_solver``, ``formulation``, ``baseline_formulation``, ``repeats``, ``goal_s`` (the update time aimed
at, :data:`GOAL_S`), ``stage1_s`` .. ``stage3_s`` (the learner's update, median), ``stageK_build_s`` /
``_solve_s`` / ``_check_s``, ``baseline_stage1_s`` .. ``baseline_stage3_s``, with ``--dense``
``stageK_dense_s``, ``ratio_min`` (smallest baseline / learner ratio) and ``input_variables``.

    .venv/bin/python benchmarks/ilc_qp.py [--formulation knots] [--qp-solver piqp] [--baseline-formulation 1ms]
        [--baseline-solver piqp] [--repeats 5] [--dense] [--filing-baseline dbb4d92]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import subprocess
import sys
import time
import warnings
from pathlib import Path

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.record import ROOT, record  # noqa: E402
from jumpilc_core import ilc, sim  # noqa: E402
from jumpilc_core.model import srb  # noqa: E402

warnings.filterwarnings("ignore", category=UserWarning)

GOAL_S = 0.01
"""The update time aimed at, s (recorded as ``goal_s``; issue 40)."""


def first_trial():
    """(log, u, body target, schedule, model) of forward 60 cm's first simulated trial (the committed reference)."""
    start = ilc.Start.from_reference(ROOT / "data" / "references" / "fwd60.npz")
    log = sim.run_trial(sim.Plant(sim.plant_for(ilc.Target(0.6))), start.command, 1.5)
    sched = ilc.Schedule.of(start.command)
    return log, start.command.u[: sched.n_c], start.target_state(ilc.Target(0.6)), sched, \
        srb.SRBParams.from_robot(start.command.q_ref[0])


def timed_updates(case, cfg: ilc.ILCConfig, stage: int, repeats: int) -> dict:
    """Median wall time of ``repeats`` updates and of their build / solve / check parts (s), and the last report."""
    log, u, body, sched, model = case
    walls, reps = [], []
    for _ in range(repeats):
        fresh = dataclasses.replace(log)  # a new log object each call: nothing memoised per log carries over
        t0 = time.perf_counter()
        _, rep = ilc.ilc_update(fresh, u, body, sched, stage, cfg, model)
        walls.append(time.perf_counter() - t0)
        reps.append(rep)
    part = {k: statistics.median(r[f"qp_{k}_s"] for r in reps) for k in ("build", "solve", "check")}
    return {"wall": statistics.median(walls), **part, "report": reps[-1]}


def filing_baseline(rev: str, repeats: int) -> dict:
    """Stage -> median wall time (s) of ``rev``'s own 1 ms PIQP update, by its ``bench/ilc_qp.py`` in a subprocess."""
    tree = ROOT / "build" / "benchmarks" / f"worktree-{rev}"
    if not tree.exists():
        tree.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), rev], check=True,
                       capture_output=True)
    script = tree / "bench" / "ilc_qp.py"
    if not script.exists():
        raise SystemExit(f"--filing-baseline {rev}: {script.relative_to(ROOT)} does not exist at that commit")
    env = {**os.environ, "PYTHONPATH": str(tree)}
    run = subprocess.run([sys.executable, str(script), "--qp-solver", "piqp", "--baseline-solver", "piqp",
                          "--repeats", str(repeats)], cwd=tree, env=env, capture_output=True, text=True)
    if run.returncode:
        raise SystemExit(f"--filing-baseline {rev}: its bench/ilc_qp.py failed:\n{run.stderr[-2000:]}")
    figures = json.loads(run.stdout.strip().splitlines()[-1])
    return {k: figures[f"stage{k}_s"] for k in (1, 2, 3)}


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--qp-solver", default=ilc.ILCConfig().solver, help="the learner's solver (default: %(default)s)")
    ap.add_argument("--baseline-solver", default="piqp", help="the solver compared with (default: %(default)s)")
    ap.add_argument("--formulation", default="knots", choices=ilc.config.FORMULATIONS)
    ap.add_argument("--baseline-formulation", default="1ms", choices=ilc.config.FORMULATIONS)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--dense", action="store_true", help="also the dense condensed QP (about 6 s per stage)")
    ap.add_argument("--filing-baseline", metavar="REV", help="also time REV's own 1 ms PIQP path in this run")
    args = ap.parse_args()
    filed = [filing_baseline(args.filing_baseline, args.repeats)] if args.filing_baseline else []
    case = first_trial()
    cfg = dataclasses.replace(ilc.ILCConfig(), solver=args.qp_solver, formulation=args.formulation)
    base = dataclasses.replace(cfg, solver=args.baseline_solver, formulation=args.baseline_formulation)
    out = {"solver": args.qp_solver, "baseline_solver": args.baseline_solver, "formulation": args.formulation,
           "baseline_formulation": args.baseline_formulation, "repeats": args.repeats, "goal_s": GOAL_S}
    ratios = []
    for stage in (1, 2, 3):
        new, old = timed_updates(case, cfg, stage, args.repeats), timed_updates(case, base, stage, args.repeats)
        ratios.append(old["wall"] / new["wall"])
        rep = new["report"]
        print(f"stage {stage}: {args.formulation} {args.qp_solver} {new['wall'] * 1e3:7.1f} ms (build {new['build'] * 1e3:.1f}, solve "
              f"{new['solve'] * 1e3:.1f}, check {new['check'] * 1e3:.1f}; {rep['qp_status']}, iterations "
              f"{rep['qp_iterations']}); {args.baseline_formulation} {args.baseline_solver} {old['wall'] * 1e3:7.1f} ms (solve {old['solve'] * 1e3:.1f}; "
              f"{old['report']['qp_status']}); ratio {ratios[-1]:.1f}; {rep['n_variables']} variables", flush=True)
        out.update({f"stage{stage}_s": round(new["wall"], 4), f"baseline_stage{stage}_s": round(old["wall"], 4),
                    **{f"stage{stage}_{k}_s": round(new[k], 4) for k in ("build", "solve", "check")}})
        if args.dense:
            log, u, body, sched, model = case
            t0 = time.perf_counter()
            ilc.condensed_update(log, u, body, sched, stage, cfg.paper_literal(), model)
            out[f"stage{stage}_dense_s"] = round(time.perf_counter() - t0, 3)
    out["ratio_min"] = round(min(ratios), 2)
    if filed:
        filed.append(filing_baseline(args.filing_baseline, args.repeats))
        out["filing_baseline"] = args.filing_baseline
        for k in (1, 2, 3):
            out[f"filing_stage{k}_s"] = round(statistics.mean(f[k] for f in filed), 4)
        out["ratio_min_filing"] = round(min(out[f"filing_stage{k}_s"] / out[f"stage{k}_s"] for k in (1, 2, 3)), 2)
        print("filing baseline " + args.filing_baseline + ": " + ", ".join(
            f"stage {k} {out[f'filing_stage{k}_s'] * 1e3:.1f} ms" for k in (1, 2, 3)) +
            f"; ratio {out['ratio_min_filing']:.1f}", flush=True)
    out["input_variables"] = int(rep["n_input_variables"])
    return record("ilc_qp", out)


if __name__ == "__main__":
    main()
