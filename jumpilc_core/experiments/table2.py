"""Table II (simulation): each task from scratch and from its learned simple jump; SRB-MPC against the ILC."""

from __future__ import annotations

from pathlib import Path

from .. import ilc, sim
from ..ilc import transfer
from ..io import files
from . import regimes
from .cache import REFERENCES, simple_skill
from .results import _row_of, _slug
from .runner import _job_logging, _trial_line, run_tasks
from .tasks import EXP_TASKS, TABLE2_TASKS, Task


KINDS = {"scratch": f"from its reference, our stages ({ilc.ILCConfig().stage1_trials} / {ilc.ILCConfig().stage2_trials} "
                    "trials; the tuning set's)",
         "scratch_paper": "from its reference, the paper's stages (5 / 5 trials)",
         "skill": "from the simple jump, ours: its learned correction on the task's own TO reference (a new TO), "
                  "trial 1 already an update from the skill's own trial (the skill prior)",
         "skill_paper": "from the simple jump, the paper's protocol: the skill's own command and joint reference "
                        "(no new TO), trial 1 the skill's command (no skill prior)"}
"""Table II's starts (issue 41, item 5): per start what the run starts from and what it adds to the paper's protocol;
every run is our learner, Stage III only from a skill. A task's reference is the simulation regime's (:mod:`.tasks`:
the lab's file, or our TO on the lab's fitted model); the simple jumps are the lab's, learned in simulation, on the
lab's 1 ms grid, so ``skill``'s correction (a new TO on the 10 ms grid) does not apply and the run says why
(``transfer`` in its row): it is the paper's protocol plus the skill prior."""


def start_config(kind: str) -> ilc.ILCConfig:
    """The learner's settings of a start of :data:`KINDS`: ours (the code's defaults; Stage III only from a skill),
    or the paper's protocol (its stages 5 / 5 from scratch; its transfer without the skill prior from a skill)."""
    import dataclasses

    if kind not in KINDS:
        raise ValueError(f"unknown Table II start {kind!r}: one of {', '.join(KINDS)}")
    cfg = ilc.ILCConfig(stages="goal") if kind.startswith("skill") else ilc.ILCConfig()
    if kind == "skill_paper":
        return dataclasses.replace(transfer.paper_transfer(cfg), skill_prior=False)
    if kind == "scratch_paper":
        lit = cfg.paper_literal()
        return dataclasses.replace(cfg, stage1_trials=lit.stage1_trials, stage2_trials=lit.stage2_trials)
    return cfg


def task_run(out: str | Path, task: Task, kind: str, max_trials: int = 20, stop_when_reached: bool = True,
             skills: str | Path | None = None, copy: int = 0) -> dict:
    """One simulated learning run of a task from start ``kind`` (:data:`KINDS`) on plant copy ``copy``
    (:func:`.regimes.sim_copy`; 0: the task's nominal plant).

    The skill is ``skills/<task.skill>.npz`` (default: ``out/skill_<task.skill>.npz``).
    """
    cfg = start_config(kind)
    out = Path(out)
    folder = out / f"{kind}_{_slug(task.name)}{f'_copy{copy}' if copy else ''}"
    if kind in ("skill", "skill_paper"):
        skill = Path(skills) / f"{task.skill}.npz" if skills else out / f"skill_{task.skill}.npz"
        start = ilc.Start.from_skill(skill)
    else:
        start = ilc.Start.from_reference(REFERENCES / task.reference)
    plant = regimes.sim_copy(sim.plant_for(task.target, payload_kg=task.payload_kg), copy)
    s = sim.learn(start, task.target, folder, plant, cfg=cfg, max_trials=max_trials,
                  stop_when_reached=stop_when_reached, on_trial=_trial_line(folder.name))
    moved = files.read_json(folder / "config.json").get("transfer") if (folder / "config.json").exists() else None
    return {**_row_of(s), "folder": str(folder), "copy": copy, "transfer": moved}


def _table2_sim_job(args) -> tuple[str, str, int, dict]:
    out, task, kind, max_trials, skills, copy = args
    _job_logging()
    try:
        return task.name, kind, copy, task_run(out, task, kind, max_trials, skills=skills, copy=copy)
    except ilc.ILCError as exc:  # reported in the table; the run folder keeps the trials done
        return task.name, kind, copy, {"reached_at": None, "trials": None, "bad_landings": None, "error": str(exc),
                                       "copy": copy}


ROW_KEYS = {"scratch": "from_scratch", "scratch_paper": "from_scratch_paper", "skill": "from_skill",
            "skill_paper": "from_skill_paper"}
"""Start -> the key of its copy-0 run in a Table II row."""


def table2(out: str | Path, max_trials: int = 20, tasks: tuple[Task, ...] = TABLE2_TASKS, workers: int = 2,
           scheduler: str | None = None, skills: str | Path | None = None, from_scratch: bool = True,
           copies: int = 1, kinds: tuple[str, ...] | None = None) -> list[dict]:
    """Table II in simulation: each task from each start of :data:`KINDS` (``from_scratch`` False: the skill's only),
    on ``copies`` seeded copies of its plant (:mod:`.regimes`; copy 0 the nominal plant).

    ``skills``: a folder holding ``fwd40.npz`` / ``fwd60.npz`` (e.g. :data:`SKILLS` via
    :func:`cached_skill`); default: learn them into ``out`` first. Then every (task, start, copy) runs in
    parallel (:func:`run_tasks`). Rows (one per task) carry the paper's counts, copy 0's run per start (``from_scratch``,
    ``from_scratch_paper``, ``from_skill``, ``from_skill_paper``) and ``population``: per start the
    :func:`.regimes.population` of its copies; ``out/table2.json``.
    """
    out = Path(out)
    if copies < 1:
        raise ValueError(f"copies must be >= 1, got {copies}")
    if skills is None:
        for name in sorted({t.skill for t in tasks}):
            simple_skill(out, name, max_trials)
    kinds = kinds or (tuple(KINDS) if from_scratch else ("skill", "skill_paper"))
    jobs = [(out, t, kind, max_trials, skills, i) for t in tasks for kind in kinds for i in range(copies)]
    by: dict[tuple[str, str], list[dict]] = {}
    for n, k, i, r in run_tasks(_table2_sim_job, jobs, workers, scheduler):
        by.setdefault((n, k), []).append(r)
    rows = []
    for t in tasks:
        first = {ROW_KEYS[k]: next((r for r in by.get((t.name, k), []) if r.get("copy", 0) == 0), None) for k in kinds}
        sc, sk = first.get("from_scratch"), first.get("from_skill")
        rows.append({"task": t.name, "tag": t.paper_source, "plant": "MuJoCo (simulation)", "skill": t.skill,
                     "paper_from_scratch": t.paper_from_scratch,
                     "ours_from_scratch": None if sc is None else sc["reached_at"],
                     "paper_from_skill": t.paper_from_skill, "ours_from_skill": None if sk is None else sk["reached_at"],
                     "max_trials": max_trials, "from_scratch": sc, "from_skill": sk,
                     "from_skill_paper": first.get("from_skill_paper"), "from_scratch_paper": first.get("from_scratch_paper"),
                     "copies": copies,
                     "population": {ROW_KEYS[k]: regimes.population(_pop_rows(by.get((t.name, k), [])), max_trials)
                                    for k in kinds}})
    files.atomic_write_json(out / "table2.json", rows, overwrite=True)
    return rows


def _pop_rows(runs: list[dict]) -> list[dict]:
    """Table II runs in the fields :func:`.regimes.population` reads (trials run, all errors)."""
    return [r if "error" in r else {**r, "trials_run": r.get("trials") or 0, "all_errors": r.get("errors") or []}
            for r in runs]


def mpc_vs_ilc(out: str | Path, max_trials: int = 20, skills: str | Path | None = None, copies: int = 1) -> dict:
    """Box (50, 20) cm: the SRB-MPC baseline tracking the task's reference, and the proposed ILC from the 40 cm skill.

    The SRB-MPC jumps once on each of ``copies`` seeded plant copies (:func:`.regimes.sim_copy`; copy 0 the nominal
    plant, whose run the figures show). Returns {"mpc": copy 0's summary row (with ``mpc_solve_ms``),
    "mpc_population": every copy's row (copy, e_x, e_z, e_θ cm/deg, crashed), "ilc": the learning run's row,
    folders}.
    """
    from ..baselines import srb_mpc

    out = Path(out)
    task = EXP_TASKS[2]
    start = ilc.Start.from_reference(REFERENCES / task.reference)
    plant = sim.plant_for(task.target)
    rows = []
    for c in range(copies):
        t = srb_mpc.run(start, task.target, out / f"srb_mpc{f'_copy{c}' if c else ''}", regimes.sim_copy(plant, c))
        rows.append(t["trials"][0])
    if skills is None:
        simple_skill(out, task.skill, max_trials)
    ilc_row = task_run(out, task, "skill", max_trials, skills=skills)
    pop = [{"copy": c, "e_x_cm": r["e_x_cm"], "e_z_cm": r["e_z_cm"], "e_theta_deg": r["e_theta_deg"],
            "crashed": bool(r.get("crashed"))} for c, r in enumerate(rows)]
    return {"mpc": rows[0], "mpc_population": pop, "mpc_folder": str(out / "srb_mpc"), "ilc": ilc_row}


