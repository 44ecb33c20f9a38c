"""How much Table II's trial counts move with the QP solver alone: the same runs with PIQP, PIQP at 10x looser
tolerance, and Clarabel (every one a valid solve of the same QP, fully checked).

Issue 14 replaced Clarabel by PIQP; the QP (its matrices) is unchanged, so every change in a table is the
solvers' difference: both stop within their tolerance of the one optimum, and their solutions differ by a
little (``benchmarks/qp_solvers.py``: ``max_force_diff_N``). A learning run feeds
each solution to the next trial, so where a run sits near a threshold (a band row relaxed or not, a
tolerance met at trial k or k+1) such differences can move its count. This study reruns the Table II
tasks whose counts moved (:data:`SIM_TASKS`, :data:`SIM_SKILL_TASKS`, :data:`SURROGATE_TASKS`) under each solver
variant (``--variants``), in this process (the variants patch :func:`jumpilc_core.ilc.solve.call_solver`), into a
temporary folder, and gives reached-at per variant. Simulation and surrogate (simulation); several minutes at
``--max-trials 20``. Results: ``studies/results/solver_sensitivity.md``.

    .venv/bin/python studies/solver_sensitivity.py [--max-trials 20] [--variants piqp clarabel]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import warnings
from contextlib import contextmanager
from pathlib import Path

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpilc_core import experiments  # noqa: E402
from jumpilc_core.ilc import solve  # noqa: E402
from studies import results_file  # noqa: E402

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; every tuned value is chosen by make tuning on the tuning set)."""

warnings.filterwarnings("ignore", category=UserWarning)

VARIANTS = {"piqp": {}, "piqp, tolerance 1e-8": {"eps_abs": 1e-8, "eps_rel": 1e-8}, "clarabel": None}
"""Name -> PIQP settings to override (None: Clarabel first, PIQP as its fallback)."""

SIM_TASKS = ("box (50, 40) cm", "box (60, 30) cm")
SIM_SKILL_TASKS = ("forward 60 cm",)
SURROGATE_TASKS = ("forward 50 cm", "forward 60 cm", "box (50, 20) cm")
"""The tasks whose Table II counts moved in issue 14 (from scratch in simulation; from the simple jump in
simulation; from scratch and from the 40 cm jump on the surrogate)."""


@contextmanager
def variant(name: str):
    """Solve every QP of the ``with`` block with solver variant ``name``."""
    real, settings = solve.call_solver, VARIANTS[name]
    saved = dict(solve.PIQP_SETTINGS)
    if settings is None:
        swap = {"piqp": "clarabel", "clarabel": "piqp"}
        solve.call_solver = lambda solver, pb, h: real(swap.get(solver, solver), pb, h)
    else:
        solve.PIQP_SETTINGS.update(settings)
    try:
        yield
    finally:
        solve.call_solver = real
        solve.PIQP_SETTINGS.clear()
        solve.PIQP_SETTINGS.update(saved)


def task(name: str, tasks) -> experiments.Task:
    return next(t for t in tasks if t.name == name)


def run_variant(out: Path, max_trials: int) -> dict:
    """Reached-at (or the error) of every probed run, in folder ``out``."""
    res = {}
    for name in SIM_SKILL_TASKS:  # the simple jump learned under the same variant: out/sim/skill_<name>.npz
        experiments.simple_skill(out / "sim", task(name, experiments.TABLE2_TASKS).skill, max_trials)
    for kind, names in (("scratch", SIM_TASKS), ("skill", SIM_SKILL_TASKS)):
        for name in names:
            t = task(name, experiments.TABLE2_TASKS)
            try:
                r = experiments.task_run(out / "sim", t, kind, max_trials)
                res[f"sim, {kind}: {name}"] = r["reached_at"] if r["reached_at"] else f"not in {r['trials']}"
            except Exception as exc:  # noqa: BLE001 - a failed run is a result here
                res[f"sim, {kind}: {name}"] = f"failed: {str(exc)[:60]}"
    rows = experiments.table2_exp(out / "surrogate", max_trials, tuple(task(n, experiments.EXP_TASKS) for n in SURROGATE_TASKS),
                                  workers=1)
    for r in rows:
        res[f"surrogate, scratch: {r['task']}"] = r["ours_from_scratch"]
        res[f"surrogate, skill: {r['task']}"] = r["ours_from_skill"]
    return res


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-trials", type=int, default=20)
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    args = ap.parse_args()
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.variants:
            with variant(name):
                out[name] = run_variant(Path(tmp) / name.replace(" ", "_").replace(",", ""), args.max_trials)
            print(name, out[name], flush=True)
    for run in out[args.variants[0]]:
        print(f"{run:40s} " + "  ".join(f"{v}: {out[v][run]}" for v in args.variants))
    table = [{"run": run, **{v: out[v][run] for v in args.variants}} for run in out[args.variants[0]]]
    results_file.write(__file__, __doc__, f"Reached-at of each probed Table II run per solver variant, up to "
                       f"{args.max_trials} trials (\"not in N\": not reached; a surrogate cell as Table II shows it).\n\n"
                       + results_file.table(table))
    return out


if __name__ == "__main__":
    main()
