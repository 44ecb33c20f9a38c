"""Benchmark: the QP solvers (and PIQP's KKT backends) on the learner's own QPs, from the tuning set only.

This chose the learner's default solver and its settings (:mod:`jumpilc_core.ilc.solve`), so it runs on the
tuning set's tasks (:data:`jumpilc_core.experiments.tuning_set.TUNING_REFERENCES`: forward 55 cm, box (45, 15) cm), never on
the tables' tasks. Per task: a 10-trial learning run (simulation, hard ground; stages I and II) in a
temporary folder, then every update's QP is rebuilt from the run's trial logs and commands and solved by
each candidate (same problem, same tolerance :data:`jumpilc_core.ilc.solve.TOL`, each on its iteration
budget). Per candidate: median and max solve time, iterations, how many QPs it did not solve, the
largest violation of the full independent check, and the largest |z - z_piqp| of the forces.
Solvers not installed are skipped (PIQP and Clarabel are in the lock; ProxQP, QPALM: ``pip install``).
Last line: the JSON line of :func:`benchmarks.record.record` (also appended to ``build/benchmarks.jsonl``):
``qps``, ``tasks``, ``trials`` and per candidate name an object with ``median_ms``, ``max_ms``, ``median_iter``,
``unsolved``, ``max_check`` and ``max_force_diff_N``.

    .venv/bin/python benchmarks/qp_solvers.py [--trials 10] [--candidates "piqp (ldlt)" clarabel ...]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.record import record  # noqa: E402
from jumpilc_core import experiments, ilc, sim  # noqa: E402
from jumpilc_core.experiments import tuning_set  # noqa: E402
from jumpilc_core.ilc import build_problem, check_solution, solve  # noqa: E402
from jumpilc_core.io import trial_log  # noqa: E402
from jumpilc_core.model import robot, srb  # noqa: E402

warnings.filterwarnings("ignore", category=UserWarning)

CANDIDATES = {
    "piqp (ldlt, condensed)": ("piqp", {"kkt_solver": "sparse_ldlt_cond"}),
    "piqp (ldlt, ineq. condensed)": ("piqp", {"kkt_solver": "sparse_ldlt_ineq_cond"}),
    "piqp (ldlt)": ("piqp", {"kkt_solver": "sparse_ldlt"}),
    "clarabel": ("clarabel", None),
    "osqp": ("osqp", None),
    "proxqp": ("proxqp", dict(eps_abs=solve.TOL, eps_rel=0.0, max_iter=2000, backend="sparse")),
    "qpalm": ("qpalm", dict(eps_abs=solve.TOL, eps_rel=0.0, max_iter=20000)),
}
"""Name -> (solver, settings). ProxQP and QPALM go through qpsolvers with the given settings."""

SLOW = ("proxqp", "qpalm")
"""Left out unless named: seconds to minutes per QP on the learner's QPs (``--candidates`` names them)."""


def problems(task: str, out: Path, trials: int):
    """(problem, u_k, log, sched, cfg, model) of every update of a ``trials``-trial learning run of ``task``."""
    x, z = tuning_set.TUNING_REFERENCES[task]
    start, target, cfg = ilc.Start.from_reference(experiments.REFERENCES / f"{task}.npz"), ilc.Target(x, z), ilc.ILCConfig()
    run = out / task
    sim.learn(start, target, run, cfg=cfg, max_trials=trials, stop_when_reached=False)
    sched = ilc.Schedule.of(start.command)
    model = srb.SRBParams.from_robot(start.command.q_ref[0])
    body = start.target_state(target)
    for k in range(1, trials):
        path = ilc.trial_path(run, k)
        if not path.exists():
            break
        log, u = trial_log.TrialLog.load(path), ilc.load_command(run, k).u[: sched.n_c]
        pb = build_problem(log, u, body, sched, cfg.stage(k), cfg, model, robot.RobotParams.default())
        yield pb, np.asarray(u, float).reshape(sched.n_c, 4), log, sched, cfg, model


def attempt(name: str, pb) -> tuple[float, solve.Attempt]:
    """Solve ``pb`` with candidate ``name``; (wall time, attempt)."""
    solver, settings = CANDIDATES[name]
    t0 = time.perf_counter()
    if solver == "piqp":
        att = solve._piqp(pb, pb.h, settings)
    elif solver in ("clarabel", "osqp"):
        att = solve.call_solver(solver, pb, pb.h)
    else:
        import qpsolvers

        res = qpsolvers.solve_problem(qpsolvers.Problem(pb.P, pb.q, pb.G, pb.h, pb.Aeq, pb.beq, pb.lb, pb.ub),
                                      solver=solver, **settings)
        att = solve.Attempt(res.x if res.found else None, "solved" if res.found else "failed", -1)
    return time.perf_counter() - t0, att


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--candidates", nargs="+", default=[c for c in CANDIDATES if CANDIDATES[c][0] not in SLOW],
                    help="default: all but ProxQP and QPALM (seconds to minutes per QP; name them to include them)")
    args = ap.parse_args()
    import qpsolvers

    names = [c for c in args.candidates if CANDIDATES[c][0] in qpsolvers.available_solvers or CANDIDATES[c][0] == "piqp"]
    stats = {c: {"times": [], "iters": [], "unsolved": 0, "check": 0.0, "dz": 0.0} for c in names}
    n_qp = 0
    with tempfile.TemporaryDirectory() as tmp:
        for task in tuning_set.TUNING_REFERENCES:
            for pb, u, log, sched, cfg, model in problems(task, Path(tmp), args.trials):
                n_qp += 1
                ref = None
                for c in names:
                    dt, att = attempt(c, pb)
                    s = stats[c]
                    s["times"].append(dt)
                    s["iters"].append(att.iterations)
                    if att.result != "solved":
                        s["unsolved"] += 1
                        continue
                    checks, _ = check_solution(pb, att.x, u, log, sched, cfg, model)
                    s["check"] = max(s["check"], max(checks.values()))
                    ref = att.x if ref is None else ref
                    s["dz"] = max(s["dz"], float(np.abs(att.x[: pb.layout.nu] - ref[: pb.layout.nu]).max()))
                print(f"{task} QP {n_qp} (stage {pb.stage}): " + ", ".join(
                    f"{c} {1e3 * stats[c]['times'][-1]:.0f} ms" for c in names), flush=True)
    out = {"qps": n_qp, "tasks": list(tuning_set.TUNING_REFERENCES), "trials": args.trials}
    for c in names:
        s = stats[c]
        out[c] = {"median_ms": round(1e3 * statistics.median(s["times"]), 1), "max_ms": round(1e3 * max(s["times"]), 1),
                  "median_iter": statistics.median(s["iters"]), "unsolved": s["unsolved"],
                  "max_check": float(f"{s['check']:.3g}"), "max_force_diff_N": float(f"{s['dz']:.3g}")}
        print(f"{c:30s} median {out[c]['median_ms']:7.1f} ms  max {out[c]['max_ms']:7.1f} ms  "
              f"iterations {out[c]['median_iter']}  unsolved {s['unsolved']}/{n_qp}  check {s['check']:.1e}  "
              f"|du - du_first| {s['dz']:.2e} N")
    return record("qp_solvers", out)


if __name__ == "__main__":
    main()
