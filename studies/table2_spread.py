"""How much of a Table II count is the task, how much the one plant it ran on? Rows on perturbed copies.

Table II is one learning run per row on one plant, and small changes to the learner have moved single rows a
lot (``docs/decisions.md``). This study runs chosen rows again on K seeded copies of the nominal plant
(:func:`jumpilc_core.experiments.tuning_set.perturbed`: trunk mass and ground stiffness drawn within
:data:`jumpilc_core.experiments.tuning_set.PERTURBATION`; copy 0 is the plant itself), with the code's learner and the
tables' starts (``--kinds``: ``scratch``, the task's TO reference; ``skill``, the simple jump of ``data/skills/``,
learned on the nominal plant, :func:`jumpilc_core.experiments.cached_skill`), 20 trials each. It chooses nothing: it
says whether a row's count is what the task costs this learner or one draw of it. ``--set FIELD=VALUE`` changes the
learner (an :class:`jumpilc_core.ilc.ILCConfig` field) for a diagnosis: which part of the learner a slow row comes
from; a value so found is no tuned value. ``--workers``: local Dask workers (1: in this process; the results do not
depend on it). Simulation; about 1 min on 2 workers for five runs (run folders kept under ``build/studies/`` and
reused while the code is). Results: ``studies/results/table2_spread.md``.

    .venv/bin/python studies/table2_spread.py [--tasks "box (50, 40) cm"] [--kinds skill,scratch] [--copies 4]
    .venv/bin/python studies/table2_spread.py --copies 2 --set "goal_gain=(1.0,1.0,1.0)"
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpilc_core import experiments, ilc, sim  # noqa: E402
from jumpilc_core.experiments import results, runner, tuning_set  # noqa: E402
from jumpilc_core.model import world  # noqa: E402
from studies import results_file  # noqa: E402

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; every tuned value is chosen by make tuning on the tuning set)."""

OUT = results_file.BUILD / "table2_spread"


def _job(args) -> dict:
    out, task, kind, i, changes = args
    runner._job_logging()
    if kind == "skill":
        start, cfg = ilc.Start.from_skill(experiments.cached_skill(task.skill)), ilc.ILCConfig(stages="goal")
    else:
        start, cfg = ilc.Start.from_reference(experiments.REFERENCES / task.reference), ilc.ILCConfig()
    cfg = dataclasses.replace(cfg, **changes)
    plant = tuning_set.perturbed(sim.plant_for(task.target), i)
    if task.payload_kg:
        plant = dataclasses.replace(plant, payload=world.Payload(task.payload_kg))
    tag = "".join(f"_{k}{v}" for k, v in changes.items()).replace(" ", "").replace(",", "-")
    folder = out / f"{kind}_{results._slug(task.name)}{tag}_copy{i}"
    s = sim.learn(start, task.target, folder, plant, cfg=cfg, max_trials=20, on_trial=runner._trial_line(folder.name))
    return {"task": task.name, "kind": kind, "copy": i, **results._row_of(s)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", default="box (50, 40) cm", help="Table II task names, semicolon-separated")
    ap.add_argument("--kinds", default="skill", help="skill, scratch or both, comma-separated")
    ap.add_argument("--copies", type=int, default=4, help="perturbed copies besides the plant itself")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                    help="an ILCConfig change for a diagnosis (a Python literal), e.g. history_trials=0")
    a = ap.parse_args()
    changes = {k: ast.literal_eval(v) for k, v in (c.split("=", 1) for c in a.set)}
    names = [n.strip() for n in a.tasks.split(";")]
    tasks = [t for t in experiments.TABLE2_TASKS if t.name in names]
    if len(tasks) != len(names):
        raise SystemExit(f"--tasks {a.tasks!r}: Table II's tasks are {[t.name for t in experiments.TABLE2_TASKS]}")
    kinds = a.kinds.split(",")
    if set(kinds) - {"skill", "scratch"}:
        raise SystemExit(f"--kinds {a.kinds!r}: skill, scratch or both")
    for t in tasks if "skill" in kinds else ():
        experiments.cached_skill(t.skill)  # once, before the runs share it
    out = OUT / f"code-{experiments.code_key()}"
    jobs = [(out, t, k, i, changes) for t in tasks for k in kinds for i in range(a.copies + 1)]
    rows = sorted(experiments.run_tasks(_job, jobs, a.workers), key=lambda r: (r["task"], r["kind"], r["copy"]))
    for r in rows:
        print(f"{r['task']:>22} {r['kind']:>7} copy {r['copy']}: reached at {r.get('reached_at')}, "
              f"bad landings {r.get('bad_landings')}, crash trials {r.get('crash_trials')}")
    table = [{"task": r["task"], "start": r["kind"], "copy": r["copy"], "reached at": r["reached_at"],
              "bad landings": r["bad_landings"], "crash trials": ", ".join(map(str, r["crash_trials"])) or "none",
              "final error (cm, cm, deg)": tuple(r["final_cm_cm_deg"])} for r in rows]
    learner = ("the code's learner" if not changes else
               "the code's learner with " + ", ".join(f"`{k}={v!r}`" for k, v in changes.items()) + " (a diagnosis)")
    results_file.write(__file__, __doc__, f"Table II rows on copies 0-{a.copies} of the nominal plant (copy 0: the "
                       f"plant itself), {learner}, up to 20 trials (\"-\": not reached).\n\n" + results_file.table(table))


if __name__ == "__main__":
    main()
