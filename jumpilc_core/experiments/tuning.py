"""The studies that choose every tuned value on the declared tuning set (:mod:`.tuning_set`), and nothing else.

Tuned values and the study that chooses each, on :data:`~.tuning_set.TUNING_TASKS` only:

* :func:`ilc_study`, coordinate descent with the proposed learner's cost: the controller's ``swing_lead``,
  ``kd_land``, ``kp_land`` (:class:`jumpilc_core.control.ControllerConfig`), then ``ILCConfig.transfer``, the stage
  lengths of a run from scratch (``stage1_trials``, ``stage2_trials``; the paper's are 5 and 5), ``qu`` (Q^u),
  ``stance_trust``, ``reach_margin``, ``knee_margin``, the history-corrected sensitivity's ``history_trials``,
  ``history_ridge``, ``history_max_gain`` and Stage III's ``goal_gain``; each swept at the values chosen before it, so
  the last sweep's winner is a combination that has been run as it is; every method then runs on the chosen
  controller;
* :func:`paper_transfer_study`: the Q^u of a run from a skill's own command (the paper's transfer, ``skill_qu``);
* :func:`pd_ilc_study`: the PD-type ILC's learning gains ``PDILCConfig.lp`` / ``ld``;
* :func:`mpc_study`: the SRB-MPC's position weight and force weight ``MPCConfig.q[:3]`` / ``r``.

Criterion (ILC studies, :func:`~.tuning_set.choice_margin`): a candidate's cost is the sum over the tuning tasks of
the trials to the target (the task's cap + 5 when not reached) plus 3 per bad-landing or crash trial; the lowest wins
only if it beats the value the code has by more than the study's measured noise, 1.0 x sqrt(tasks) (the spread of a
task's cost difference over seeded perturbed copies of the plants, :func:`~.tuning_set.perturbed`; measured on tuning
tasks only); otherwise, and on a tie, the code's value stays, so rerunning the study after adopting its choice
chooses the same values. PD-type ILC: the lowest mean joint-tracking error at the last trial among the gains with no
bad landing. SRB-MPC: the lowest worst error relative to the learner's tolerances over the tuning references.
Results: ``figures/tuning.md`` and ``tuning.json`` (``make tuning``); a test checks that the code's defaults are the
values the last study chose. What the tuning set lacks, and the values tried and dropped: ``docs/decisions.md``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path


from . import cache, results, runner
from .. import control, ilc, sim
from ..io import files
from .tuning_set import (BAD_TRIAL_PENALTY, BASELINE_TASKS, CONTROLLER_CANDIDATES, ILC_CANDIDATES, MPC_WEIGHTS,
                         PD_GAINS, QU_CANDIDATES, SKILL, SKILL_TASKS, STAGE_CANDIDATES, TRANSFER_CANDIDATES,
                         TUNED_ILC_FIELDS, TUNING_TASKS, TuningTask, UNREACHED_PENALTY, _plant, choice_margin, configs,
                         perturbed, split_controller)


def chosen_values(result: dict) -> dict:
    """A study's chosen values by group: "controller", "ilc", "pd_ilc", "mpc" (``figures/tuning.json``'s "chosen")."""
    ctrl, ilc_values = split_controller(result["ilc"]["chosen"])  # the controller's are swept with the learner's
    return {"controller": ctrl, "ilc": ilc_values, "paper_transfer": (result.get("paper_transfer") or {}).get("chosen", {}),
            "pd_ilc": result["pd_ilc"]["chosen"], "mpc": result["mpc"]["chosen"]}


def text(v) -> str:
    """A tuned value as text: a number in ``%g``, a word as it is, a tuple's numbers joined by "-"."""
    if isinstance(v, (tuple, list)):
        return "-".join(text(x) for x in v)
    if isinstance(v, bool):
        return "on" if v else "off"
    return v if isinstance(v, str) else "none" if v is None else f"{v:g}"


SLUG_KEYS = {"takeoff_guard": "tg", "swing_lead": "lead", "kd_land": "kdl", "kp_land": "kpl", "transfer": "tr", "skill_prior": "sp",
             "stage1_trials": "s1", "stage2_trials": "s2", "qu": "qu", "stance_trust": "trust", "reach_margin": "reach",
             "knee_margin": "knee", "history_trials": "ht", "history_ridge": "hr", "history_max_gain": "hg",
             "goal_gain": "gg", "skill_qu": "squ"}
"""Short names of the tuned fields in a candidate's folder name (the full names overran the file system's 255
characters; the folder's ``config.json`` files carry every value by its name)."""


def _slug(changes: dict) -> str:
    """Folder of a candidate: every tuned value it runs with, by :data:`SLUG_KEYS` (equal configurations share one)."""
    c, cc = configs(changes)
    parts = [_controller_folder(cc)] + [f"{SLUG_KEYS[k]}{text(getattr(c, k))}" for k in TUNED_ILC_FIELDS + ("skill_qu",)]
    if c.formulation != "1ms":  # the update's QP (not a tuned value; named only where it is not the 1 ms QP)
        parts.append(c.formulation)
    return "_".join(parts)


def _controller_folder(cc: control.ControllerConfig) -> str:
    """A run folder's name part for a controller: its tuned fields, by :data:`SLUG_KEYS` (the start of a candidate's
    folder, :func:`_slug`, and the baselines' studies' folder of the controller they run on)."""
    return "_".join(f"{SLUG_KEYS[k]}{text(getattr(cc, k))}" for k in CONTROLLER_CANDIDATES)


def _task_slug(t: TuningTask) -> str:
    return results._slug(t.name)


def _folder(out, changes: dict, copy: int = 0) -> Path:
    """A candidate's run folder (on plant copy ``copy``: :func:`perturbed`)."""
    return Path(out) / (_slug(changes) + (f"_copy{copy}" if copy else ""))


# ============================================================================================
# ILC values
# ============================================================================================
def _skill_job(args) -> str:
    """Learn the forward 40 cm jump with a candidate's settings; export it; its path."""
    out, changes, max_trials, copy = args
    runner._job_logging()
    cfg, cc = configs(changes)
    folder = _folder(out, changes, copy)
    target = ilc.Target(0.4)
    plant = perturbed(sim.plant_for(target), copy) if copy else None  # None: learn's own plant for the target
    sim.learn(ilc.Start.from_reference(cache.REFERENCES / f"{SKILL}.npz"), target, folder / SKILL, plant,
              cfg=cfg, controller_config=cc, max_trials=max_trials,
              on_trial=runner._trial_line(f"{folder.name}/{SKILL}"))
    return str(ilc.export_skill(folder / SKILL, folder / f"skill_{SKILL}.npz"))


def _plant_skill_job(args) -> str:
    """Learn the forward 40 cm jump again on a gap plant from a candidate's skill (Stage III); export it; its path."""
    out, changes, plant, max_trials, copy = args
    runner._job_logging()
    cfg, cc = configs(changes, ilc.ILCConfig(stages="goal"))
    folder = _folder(out, changes, copy)
    task = TuningTask(f"forward 40 cm on {plant}", 0.4, 0.0, "skill", plant=plant)
    run = folder / f"{SKILL}_{plant}"
    sim.learn(ilc.Start.from_skill(folder / f"skill_{SKILL}.npz"), task.target, run, _plant(task, copy), cfg=cfg,
              controller_config=cc, max_trials=max_trials, on_trial=runner._trial_line(f"{folder.name}/{run.name}"))
    return str(ilc.export_skill(run, folder / f"skill_{SKILL}_{plant}.npz"))


def _task_job(args) -> dict:
    """One tuning run of a candidate: its row (reached_at, trials, bad trials, cost)."""
    out, changes, task, copy = args
    runner._job_logging()
    folder = _folder(out, changes, copy)
    cfg, cc = configs(changes, ilc.ILCConfig() if task.start == "reference" else ilc.ILCConfig(stages="goal"))
    start = {"skill": lambda: ilc.Start.from_skill(folder / f"skill_{SKILL}.npz"),
             "plant_skill": lambda: ilc.Start.from_skill(folder / f"skill_{SKILL}_{task.plant}.npz"),
             "reference": lambda: ilc.Start.from_reference(cache.REFERENCES / f"{task.reference}.npz")}[task.start]()
    run = folder / f"{task.start}_{_task_slug(task)}"
    s = sim.learn(start, task.target, run, _plant(task, copy), cfg=cfg, controller_config=cc, max_trials=task.max_trials,
                  on_trial=runner._trial_line(f"{folder.name}/{run.name}"))
    return {**results._row_of(s), "task": task.name, "cost": run_cost(s, task.max_trials)}


def run_cost(summary: dict, cap: int) -> int:
    """A run's cost (module docstring): trials to target (cap + 5 if not reached) + 3 per bad or crash trial."""
    rows = summary["trials"]
    reached = summary["reached_at_trial"]
    bad = sum(1 for r in rows if r["bad_landing"] or r["crashed"])
    return (reached if reached else cap + UNREACHED_PENALTY) + BAD_TRIAL_PENALTY * bad


SKILL_TRIALS = 20
"""Trial cap of each candidate's forward 40 cm learning run."""


def _candidates_run(out: Path, candidates: list[dict], tasks, workers: int, scheduler,
                    skill_trials: int = SKILL_TRIALS, copy: int = 0) -> list[dict]:
    """Each candidate's skill, then every (candidate, task) run, on plant copy ``copy`` (:func:`perturbed`; 0: the
    tuning set's plants); one row per candidate with its cost."""
    if any(t.start != "reference" for t in tasks):
        runner.run_tasks(_skill_job, [(out, c, skill_trials, copy) for c in candidates], workers, scheduler)
    plants = sorted({t.plant for t in tasks if t.start == "plant_skill"})
    if plants:
        runner.run_tasks(_plant_skill_job, [(out, c, p, skill_trials, copy) for c in candidates for p in plants],
                              workers, scheduler)
    jobs = [(out, c, t, copy) for c in candidates for t in tasks]
    runs = runner.run_tasks(_task_job, jobs, workers, scheduler)
    rows = []
    for i, c in enumerate(candidates):
        mine = runs[i * len(tasks):(i + 1) * len(tasks)]
        rows.append({"changes": c, "cost": sum(r["cost"] for r in mine), "runs": mine})
    return rows


def first_default(values, default) -> tuple:
    """``values`` with the code's current value first (added if missing): ties keep it."""
    return (default,) + tuple(v for v in values if v != default)


def choose(rows: list[dict], margin: float = 0.0) -> dict:
    """The lowest-cost row if its cost is lower than the first row's (the code's current value) by more than
    ``margin``; otherwise the first row (a tie keeps it)."""
    best = min(rows, key=lambda r: r["cost"])  # min keeps the first of equal keys
    return best if best["cost"] < rows[0]["cost"] - margin else rows[0]


def ilc_study(out: str | Path, tasks=TUNING_TASKS, qu=QU_CANDIDATES, others=ILC_CANDIDATES, workers: int = 2,
              scheduler: str | None = None, skill_trials: int = SKILL_TRIALS,
              controller=CONTROLLER_CANDIDATES, transfer=TRANSFER_CANDIDATES, stages=STAGE_CANDIDATES) -> dict:
    """The controller's values, then the transfer, then the stage lengths, then Q^u, then each other ILC value, each
    at the values chosen so far (the first field at the code's); {field: rows, ..., "chosen": {...}}."""
    out = Path(out)
    now_cfg, now_cc = ilc.ILCConfig(), control.ControllerConfig()
    now = lambda f: getattr(now_cc if f in CONTROLLER_CANDIDATES else now_cfg, f)  # noqa: E731
    result, chosen = {}, {}
    for field, values in {**controller, **transfer, **stages, "qu": qu, **others}.items():
        cands = [{**chosen, field: v} for v in first_default(values, now(field))]
        result[field] = _candidates_run(out, cands, tasks, workers, scheduler, skill_trials)
        chosen[field] = choose(result[field], choice_margin(len(tasks)))["changes"][field]
    result["chosen"] = chosen
    return result


def paper_transfer_study(out: str | Path, chosen: dict, tasks=SKILL_TASKS, qu=QU_CANDIDATES, workers: int = 2,
                         scheduler: str | None = None, skill_trials: int = SKILL_TRIALS) -> dict:
    """``ILCConfig.skill_qu``, the Q^u of a run that learns from a skill's own command (the paper's transfer; Table
    II's second from-the-simple-jump column), on the tuning set's skill tasks with the paper's transfer, at the
    other values ``chosen`` by :func:`ilc_study`; {"skill_qu": rows, "chosen": {"skill_qu": ...}}."""
    cands = [{**chosen, "transfer": "skill", "skill_qu": v} for v in first_default(qu, ilc.ILCConfig().skill_qu)]
    rows = _candidates_run(Path(out), cands, tasks, workers, scheduler, skill_trials)
    return {"skill_qu": rows, "chosen": {"skill_qu": choose(rows, choice_margin(len(tasks)))["changes"]["skill_qu"]}}


# ============================================================================================
# Baselines
# ============================================================================================
def _pd_job(args) -> dict:
    out, lp, ld, task, cc = args
    from ..ilc import pd_type

    runner._job_logging()
    run = Path(out) / _controller_folder(cc) / f"lp{lp:g}_ld{ld:g}" / _task_slug(task)
    s = sim.learn(ilc.Start.from_reference(cache.REFERENCES / f"{task.reference}.npz"), task.target, run,
                  _plant(task), controller_config=cc, method="pd-ilc", pd_config=pd_type.PDILCConfig(lp=lp, ld=ld),
                  max_trials=20, stop_when_reached=False)
    last = s["trials"][-1]
    return {"lp": lp, "ld": ld, "task": task.name, "eps_last": last["joint_err_rad"],
            "bad_landings": int(sum(r["bad_landing"] for r in s["trials"]))}


def pd_ilc_study(out: str | Path, tasks=BASELINE_TASKS, gains=PD_GAINS, workers: int = 2,
                 scheduler: str | None = None, controller: control.ControllerConfig | None = None) -> dict:
    """The PD-type ILC's (L_p, L_d) on the tuning references, on ``controller`` (the ILC study's choice; None: the
    code's; criterion: module docstring)."""
    from ..ilc import pd_type

    now, cc = pd_type.PDILCConfig(), controller or control.ControllerConfig()
    gains = first_default(gains, (now.lp, now.ld))
    runs = runner.run_tasks(_pd_job, [(Path(out), lp, ld, t, cc) for lp, ld in gains for t in tasks], workers,
                                 scheduler)
    rows = []
    for lp, ld in gains:
        mine = [r for r in runs if (r["lp"], r["ld"]) == (lp, ld)]
        eps = sum(sum(r["eps_last"]) / 4 for r in mine) / len(mine)
        rows.append({"lp": lp, "ld": ld, "mean_eps_last": eps, "bad_landings": sum(r["bad_landings"] for r in mine),
                     "runs": mine})
    ok = [r for r in rows if r["bad_landings"] == 0] or rows
    best = min(ok, key=lambda r: r["mean_eps_last"])  # a tie keeps the code's gains (listed first)
    return {"rows": rows, "chosen": {"lp": best["lp"], "ld": best["ld"]}}


def _mpc_job(args) -> dict:
    out, wp, r, task, cc = args
    from ..baselines import srb_mpc

    runner._job_logging()
    base = srb_mpc.MPCConfig()
    cfg = dataclasses.replace(base, q=(wp, wp, wp / 2, *base.q[3:]), r=r)
    run = Path(out) / _controller_folder(cc) / f"wp{wp:g}_r{r:g}" / _task_slug(task)
    row = srb_mpc.run(ilc.Start.from_reference(cache.REFERENCES / f"{task.reference}.npz"), task.target, run,
                  _plant(task), cfg, controller_config=cc)["trials"][0]
    score = max(abs(row["e_x_cm"]) / 1.0, abs(row["e_z_cm"]) / 2.0, abs(row["e_theta_deg"]) / 2.0)
    return {"position_weight": wp, "r": r, "task": task.name, "score": score,
            "errors": [row["e_x_cm"], row["e_z_cm"], row["e_theta_deg"]]}


def mpc_study(out: str | Path, tasks=BASELINE_TASKS, weights=MPC_WEIGHTS, workers: int = 2,
              scheduler: str | None = None, controller: control.ControllerConfig | None = None) -> dict:
    """The SRB-MPC's (position weight, R) on the tuning references, on ``controller`` (the ILC study's choice;
    None: the code's; criterion: module docstring)."""
    from ..baselines import srb_mpc

    now, cc = srb_mpc.MPCConfig(), controller or control.ControllerConfig()
    weights = first_default(weights, (now.q[0], now.r))
    runs = runner.run_tasks(_mpc_job, [(Path(out), wp, r, t, cc) for wp, r in weights for t in tasks], workers,
                                 scheduler)
    rows = []
    for wp, r in weights:
        mine = [x for x in runs if (x["position_weight"], x["r"]) == (wp, r)]
        rows.append({"position_weight": wp, "r": r, "score": max(x["score"] for x in mine), "runs": mine})
    best = min(rows, key=lambda x: x["score"])  # a tie keeps the code's weights (listed first)
    return {"rows": rows, "chosen": {"position_weight": best["position_weight"], "r": best["r"]}}


def _as_json(v):
    """A tuned value as JSON holds it (a tuple as a list), to compare with a saved study."""
    return list(v) if isinstance(v, tuple) else v


def current_defaults() -> dict:
    """The tuned values as the code has them now (to compare with what the study chose)."""
    from ..baselines import srb_mpc
    from ..ilc import pd_type

    c, pd, m, cc = ilc.ILCConfig(), pd_type.PDILCConfig(), srb_mpc.MPCConfig(), control.ControllerConfig()
    return {"controller": {k: getattr(cc, k) for k in CONTROLLER_CANDIDATES},
            "ilc": {k: _as_json(getattr(c, k)) for k in TUNED_ILC_FIELDS},
            "paper_transfer": {"skill_qu": c.skill_qu},
            "pd_ilc": {"lp": pd.lp, "ld": pd.ld}, "mpc": {"position_weight": m.q[0], "r": m.r}}


def study(out: str | Path, workers: int = 2, scheduler: str | None = None, quick: bool = False) -> dict:
    """Every study on the tuning set (``quick``: only the code's values, on two short tasks: a smoke run)."""
    out = Path(out)
    if quick:
        tasks = (dataclasses.replace(TUNING_TASKS[0], max_trials=2), dataclasses.replace(BASELINE_TASKS[0], max_trials=2))
        res = {"ilc": ilc_study(out / "ilc", tasks, (), {}, workers, scheduler, skill_trials=2, controller={},
                                transfer={}, stages={}),
               "paper_transfer": paper_transfer_study(out / "ilc", {}, tasks[:1], (), workers, scheduler, 2),
               "pd_ilc": pd_ilc_study(out / "pd_ilc", tasks[1:], (), workers, scheduler),
               "mpc": mpc_study(out / "mpc", tasks[1:], (), workers, scheduler)}
    else:
        ilc_res = ilc_study(out / "ilc", workers=workers, scheduler=scheduler)
        cc = configs(ilc_res["chosen"])[1]  # every method runs on the chosen controller
        res = {"ilc": ilc_res,
               "paper_transfer": paper_transfer_study(out / "ilc", ilc_res["chosen"], workers=workers, scheduler=scheduler),
               "pd_ilc": pd_ilc_study(out / "pd_ilc", workers=workers, scheduler=scheduler, controller=cc),
               "mpc": mpc_study(out / "mpc", workers=workers, scheduler=scheduler, controller=cc)}
    res["defaults_in_code"] = current_defaults()
    res["tasks"] = [dataclasses.asdict(t) for t in TUNING_TASKS]
    res["quick"] = quick
    return res


def save(result: dict, path: str | Path) -> Path:
    """Write a study's result as JSON."""
    return files.atomic_write_json(path, result, overwrite=True)


def summary(result: dict) -> dict:
    """``figures/tuning.json``: the chosen values, the code's values when the study ran, every candidate's cost."""
    ilc_res = result["ilc"]
    return {"chosen": chosen_values(result),
            "defaults_in_code": result["defaults_in_code"], "tasks": [t["name"] for t in result["tasks"]],
            "costs": {field: {text(row["changes"][field]): row["cost"] for row in ilc_res[field]}
                      for field in ilc_res if field != "chosen"},
            "paper_transfer_costs": {text(row["changes"]["skill_qu"]): row["cost"]
                                     for row in (result.get("paper_transfer") or {}).get("skill_qu", [])}}
