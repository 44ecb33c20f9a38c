"""How much of a Table II count is the task, how much the one plant it ran on? Rows on perturbed copies.

Table II is one learning run per row on one plant. Small changes to the learner moved single rows a lot
(box (50, 40) cm from the 60 cm jump: 6 trials with the learner of stop 30, 19 with that of stop 31). This
script runs chosen rows again on K seeded copies of the nominal plant (trunk mass +-3 %, ground stiffness
+-15 %: :data:`learner_variants.PERTURBATION`, :func:`learner_variants.plant_copy`), with the code's
learner and the tables' starts (the TO reference; the simple jump of ``data/skills/``, learned on the
nominal plant), 20 trials each. It chooses nothing: it says whether a row's count is what the task
costs this learner or one draw of it. Simulation.

    .venv/bin/python bench/table2_spread.py [--tasks "box (50, 40) cm"] [--kinds skill,scratch] [--copies 4]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from jumpilc_core import experiments, ilc, sim

sys.path.insert(0, str(Path(__file__).resolve().parent))
import learner_variants  # noqa: E402  (bench/: the perturbed copies' one definition)

OUT = Path("build/bench/table2_spread")


def _job(args) -> dict:
    out, task, kind, i = args
    experiments._job_logging()
    if kind == "skill":
        start, cfg = ilc.Start.from_skill(experiments.SKILLS / f"{task.skill}.npz"), ilc.ILCConfig(stages="goal")
    else:
        start, cfg = ilc.Start.from_reference(experiments.REFERENCES / task.reference), ilc.ILCConfig()
    plant = learner_variants.plant_copy("nominal", task.target, i)
    if task.payload_kg:
        plant = dataclasses.replace(plant, payload=sim.Payload(task.payload_kg))
    folder = out / f"{kind}_{experiments._slug(task.name)}_copy{i}"
    s = ilc.learn(start, task.target, folder, plant, cfg=cfg, max_trials=20, on_trial=experiments._trial_line(folder.name))
    return {"task": task.name, "kind": kind, "copy": i, **experiments._row_of(s)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", default="box (50, 40) cm", help="Table II task names, comma-separated")
    ap.add_argument("--kinds", default="skill")
    ap.add_argument("--copies", type=int, default=4, help="perturbed copies besides the plant itself")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    names = [n.strip() for n in a.tasks.split(";")] if ";" in a.tasks else [a.tasks]
    tasks = [t for t in experiments.TABLE2_TASKS if t.name in names]
    if len(tasks) != len(names):
        raise SystemExit(f"--tasks {a.tasks!r}: Table II's tasks are {[t.name for t in experiments.TABLE2_TASKS]}")
    out = OUT / f"code-{experiments.code_key()}"
    jobs = [(out, t, k, i) for t in tasks for k in a.kinds.split(",") for i in range(a.copies + 1)]
    rows = experiments.run_tasks(_job, jobs, a.workers)
    for r in sorted(rows, key=lambda r: (r["task"], r["kind"], r["copy"])):
        print(f"{r['task']:>22} {r['kind']:>7} copy {r['copy']}: reached at {r.get('reached_at')}, "
              f"bad landings {r.get('bad_landings')}, crash trials {r.get('crash_trials')}")


if __name__ == "__main__":
    main()
