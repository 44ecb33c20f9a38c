"""Table II (simulation): each task from scratch and from its learned simple jump; SRB-MPC against the ILC."""

from __future__ import annotations

from pathlib import Path

from .. import ilc, sim
from ..ilc import transfer
from ..io import files
from .cache import REFERENCES, simple_skill
from .results import _row_of, _slug
from .runner import _job_logging, _trial_line, run_tasks
from .tasks import EXP_TASKS, TABLE2_TASKS, Task


def task_run(out: str | Path, task: Task, kind: str, max_trials: int = 20, stop_when_reached: bool = True,
             skills: str | Path | None = None) -> dict:
    """One simulated learning run of a task: ``kind`` "scratch" (its TO reference), "skill" (Stage III, what the
    skill transfers as ``ILCConfig.transfer`` says) or "skill_paper" (Stage III, the paper's transfer, at the Q^u
    for a skill's own command, ``ILCConfig.skill_qu``).

    The skill is ``skills/<task.skill>.npz`` (default: ``out/skill_<task.skill>.npz``).
    """
    out = Path(out)
    folder = out / f"{kind}_{_slug(task.name)}"
    if kind in ("skill", "skill_paper"):
        skill = Path(skills) / f"{task.skill}.npz" if skills else out / f"skill_{task.skill}.npz"
        start, cfg = ilc.Start.from_skill(skill), ilc.ILCConfig(stages="goal")
        if kind == "skill_paper":
            cfg = transfer.paper_transfer(cfg)
    else:
        start, cfg = ilc.Start.from_reference(REFERENCES / task.reference), ilc.ILCConfig()
    plant = sim.plant_for(task.target, payload_kg=task.payload_kg)
    s = sim.learn(start, task.target, folder, plant, cfg=cfg, max_trials=max_trials,
                  stop_when_reached=stop_when_reached, on_trial=_trial_line(folder.name))
    return {**_row_of(s), "folder": str(folder)}


def _table2_sim_job(args) -> tuple[str, str, dict]:
    out, task, kind, max_trials, skills = args
    _job_logging()
    try:
        return task.name, kind, task_run(out, task, kind, max_trials, skills=skills)
    except ilc.ILCError as exc:  # reported in the table; the run folder keeps the trials done
        return task.name, kind, {"reached_at": None, "trials": None, "bad_landings": None, "error": str(exc)}


def table2(out: str | Path, max_trials: int = 20, tasks: tuple[Task, ...] = TABLE2_TASKS, workers: int = 2,
           scheduler: str | None = None, skills: str | Path | None = None, from_scratch: bool = True) -> list[dict]:
    """Table II in simulation: each task from its TO reference and from its learned simple jump.

    ``skills``: a folder holding ``fwd40.npz`` / ``fwd60.npz`` (e.g. :data:`SKILLS` via
    :func:`cached_skill`); default: learn them into ``out`` first. Then every (task, start) runs in
    parallel (:func:`run_tasks`). Rows carry the paper's counts next to ours; ``out/table2.json``.
    """
    out = Path(out)
    if skills is None:
        for name in sorted({t.skill for t in tasks}):
            simple_skill(out, name, max_trials)
    kinds = ("scratch", "skill", "skill_paper") if from_scratch else ("skill", "skill_paper")
    if ilc.ILCConfig().transfer == "skill":  # the learner's own transfer is the paper's
        kinds = tuple(k for k in kinds if k != "skill_paper")
    jobs = [(out, t, kind, max_trials, skills) for t in tasks for kind in kinds]
    by = {(n, k): r for n, k, r in run_tasks(_table2_sim_job, jobs, workers, scheduler)}
    rows = []
    for t in tasks:
        sc, sk = by.get((t.name, "scratch")), by[(t.name, "skill")]
        rows.append({"task": t.name, "tag": t.paper_source, "plant": "MuJoCo (simulation)", "skill": t.skill,
                     "paper_from_scratch": t.paper_from_scratch,
                     "ours_from_scratch": None if sc is None else sc["reached_at"],
                     "paper_from_skill": t.paper_from_skill, "ours_from_skill": sk["reached_at"],
                     "max_trials": max_trials, "from_scratch": sc, "from_skill": sk,
                     "from_skill_paper": by.get((t.name, "skill_paper"))})
    files.atomic_write_json(out / "table2.json", rows, overwrite=True)
    return rows


def mpc_vs_ilc(out: str | Path, max_trials: int = 20, skills: str | Path | None = None) -> dict:
    """Box (50, 20) cm: the SRB-MPC baseline tracking the TO reference, and the proposed ILC from the 40 cm skill.

    Returns {"mpc": its summary row (with ``mpc_solve_ms``), "ilc": the learning run's row, folders}.
    """
    from ..baselines import srb_mpc

    out = Path(out)
    task = EXP_TASKS[2]
    m = srb_mpc.run(ilc.Start.from_reference(REFERENCES / task.reference), task.target, out / "srb_mpc")
    if skills is None:
        simple_skill(out, "fwd40", max_trials)
    ilc_row = task_run(out, task, "skill", max_trials, skills=skills)
    return {"mpc": m["trials"][0], "mpc_folder": str(out / "srb_mpc"), "ilc": ilc_row}


