"""How much of a Table II count is the task, how much the one plant it ran on? Rows on perturbed copies.

Table II is one learning run per row on one plant. Small changes to the learner moved single rows a lot
(box (50, 40) cm from the 60 cm jump: 6 trials with the learner of stop 30, 19 with that of stop 31). This
script runs chosen rows again on K seeded copies of the nominal plant (trunk mass +-3 %, ground stiffness
+-15 %: :data:`learner_variants.PERTURBATION`, :func:`learner_variants.plant_copy`), with the code's
learner and the tables' starts (the TO reference; the simple jump of ``data/skills/``, learned on the
nominal plant), 20 trials each. It chooses nothing: it says whether a row's count is what the task
costs this learner or one draw of it. Simulation. ``--set FIELD=VALUE`` changes the learner for a
diagnosis (which part of the learner a slow row comes from); a value so found is no tuned value.

What it showed (2026-12-20, the learner of stop 31 and this session's code, about 1 min for five runs): box (50, 40)
cm from the 60 cm jump is reached at 19 on the plant itself (the table's count), at 17 / 18 / 6 / 17 on four
copies: the slow row is what the task costs this learner, not one unlucky plant. Diagnoses (``--set``, three runs
each, copies 0-2): ``goal_gain=(1.0,1.0,1.0)`` (no Stage III gain on the pitch) 4 / 4 / 4; ``history_trials=0``
not reached in any (9 bad landings and 10-11 crash trials each); the goal gain inside the history cap (the whole
ask at N at most 2x the error; a scratch change, not kept) 7 / 18 / 17. So the tuned pitch gain 1.5 (chosen on the
tuning set, 57 against 62 for 1) costs this row 13-15 trials; a table row chooses nothing, and it stays.

    .venv/bin/python bench/table2_spread.py [--tasks "box (50, 40) cm"] [--kinds skill,scratch] [--copies 4]
    .venv/bin/python bench/table2_spread.py --copies 2 --set "goal_gain=(1.0,1.0,1.0)"
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import sys
from pathlib import Path

from jumpilc_core import experiments, ilc, sim
from jumpilc_core.experiments import results, runner
from jumpilc_core.model import world

sys.path.insert(0, str(Path(__file__).resolve().parent))
import learner_variants  # noqa: E402  (bench/: the perturbed copies' one definition)

OUT = Path("build/bench/table2_spread")


def _job(args) -> dict:
    out, task, kind, i, changes = args
    runner._job_logging()
    if kind == "skill":
        start, cfg = ilc.Start.from_skill(experiments.SKILLS / f"{task.skill}.npz"), ilc.ILCConfig(stages="goal")
    else:
        start, cfg = ilc.Start.from_reference(experiments.REFERENCES / task.reference), ilc.ILCConfig()
    cfg = dataclasses.replace(cfg, **changes)
    plant = learner_variants.plant_copy("nominal", task.target, i)
    if task.payload_kg:
        plant = dataclasses.replace(plant, payload=world.Payload(task.payload_kg))
    tag = "".join(f"_{k}{v}" for k, v in changes.items()).replace(" ", "").replace(",", "-")
    folder = out / f"{kind}_{results._slug(task.name)}{tag}_copy{i}"
    s = sim.learn(start, task.target, folder, plant, cfg=cfg, max_trials=20, on_trial=runner._trial_line(folder.name))
    return {"task": task.name, "kind": kind, "copy": i, **results._row_of(s)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", default="box (50, 40) cm", help="Table II task names, comma-separated")
    ap.add_argument("--kinds", default="skill")
    ap.add_argument("--copies", type=int, default=4, help="perturbed copies besides the plant itself")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                    help="an ILCConfig change for a diagnosis (a Python literal), e.g. history_trials=0")
    a = ap.parse_args()
    changes = {k: ast.literal_eval(v) for k, v in (c.split("=", 1) for c in a.set)}
    names = [n.strip() for n in a.tasks.split(";")] if ";" in a.tasks else [a.tasks]
    tasks = [t for t in experiments.TABLE2_TASKS if t.name in names]
    if len(tasks) != len(names):
        raise SystemExit(f"--tasks {a.tasks!r}: Table II's tasks are {[t.name for t in experiments.TABLE2_TASKS]}")
    out = OUT / f"code-{experiments.code_key()}"
    jobs = [(out, t, k, i, changes) for t in tasks for k in a.kinds.split(",") for i in range(a.copies + 1)]
    rows = experiments.run_tasks(_job, jobs, a.workers)
    for r in sorted(rows, key=lambda r: (r["task"], r["kind"], r["copy"])):
        print(f"{r['task']:>22} {r['kind']:>7} copy {r['copy']}: reached at {r.get('reached_at')}, "
              f"bad landings {r.get('bad_landings')}, crash trials {r.get('crash_trials')}")


if __name__ == "__main__":
    main()
