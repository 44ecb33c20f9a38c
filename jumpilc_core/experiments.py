"""The paper's experiments as functions of their parameters that write (and resume) their own run folders.

Design: each experiment is a function ``f(out, **parameters) -> rows`` that creates one run folder
per learning run under ``out`` (simulated runs through :func:`jumpilc_core.ilc.learn`, hardware-path
runs through :mod:`jumpilc_core.hardware`), skips the work a previous call already finished
(every run folder resumes), and returns plain rows (dicts) for tables and plots. The notebooks call
these functions and plot; they hold no algorithm.

Hardware path on the surrogate (issue 6): the learner runs the file-driven hardware loop, so it reads
each trial only from a Motive CSV and a robot log, as on the robot. The files are produced by
:class:`jumpilc_core.hardware.Surrogate`, a deliberately mis-modelled simulated A1. All its rows are
labelled ``plant = "surrogate (simulation)"``; nothing here is a hardware result.
"""

from __future__ import annotations

import dataclasses
import hashlib
import logging
import sys
import time
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from . import files, hardware, ilc
from . import surrogate as surrogates

ROOT = Path(__file__).resolve().parents[1]
REFERENCES = ilc.transfer.REFERENCES  # data/references (the learner's transfer looks there first)
"""The trajectory-optimised references of a checkout (``make references``)."""
SKILLS = ROOT / "data" / "skills"
"""The cache of learned simple jumps (``make skills``; rebuilt when the code or the references change)."""

log = logging.getLogger("jumpilc.experiments")
"""Progress: one line per trial and per finished run (forwarded from Dask workers to the caller)."""


PRESENTATION = ("cli", "findings.py", "manifest.py", "plots.py", "readme.py", "render.py", "report", "response.py",
                "saturation.py", "site.py", "grid_plots.py", "reference_plots.py", "story_plots.py", "video.py")
"""Package parts that only present results (command line, tables, plots): not in :func:`code_key`."""


def code_key(extra: tuple[Path, ...] = ()) -> str:
    """A 12-hex content hash of the package sources, the robot config and the references (and ``extra`` files).

    The sources that only present results (:data:`PRESENTATION`) are left out: they change no run.

    Experiment run folders live under ``<out>/code-<key>``: the same code and references resume the
    same folders, while any change to them starts fresh ones (nothing stale is reused, nothing is
    overwritten).
    """
    h = hashlib.sha256()
    pkg = ROOT / "jumpilc_core"
    code = [p for p in sorted(pkg.rglob("*.py")) if p.relative_to(pkg).parts[0] not in PRESENTATION]
    paths = code + sorted((pkg / "resources").glob("*.json")) + sorted(REFERENCES.glob("*.npz"))
    for path in [*paths, *map(Path, extra)]:
        h.update(str(path.relative_to(ROOT) if path.is_relative_to(ROOT) else path.name).encode())
        h.update(hashlib.sha256(path.read_bytes()).digest())
    return h.hexdigest()[:12]


def run_root(out: str | Path) -> Path:
    """``out/code-<code_key()>``, created: where an experiment writes (and resumes) its run folders."""
    root = Path(out) / f"code-{code_key()}"
    root.mkdir(parents=True, exist_ok=True)
    return root


def show_progress(stream=None) -> None:
    """Print this package's progress lines (``jumpilc.*`` loggers, INFO) to ``stream`` (default stdout), once."""
    root = logging.getLogger("jumpilc")
    if not any(getattr(h, "_jumpilc", False) for h in root.handlers):
        h = logging.StreamHandler(stream or sys.stdout)
        h.setFormatter(logging.Formatter("%(message)s"))
        h._jumpilc = True
        root.addHandler(h)
    root.setLevel(logging.INFO)


def _trial_line(run: str):
    def on_trial(row: dict) -> None:
        stage = row.get("stage")
        log.info(f"{run}: trial {row['k']:2d} stage {stage if stage is not None else '-'}  "
                 f"e_x {row['e_x_cm']:+6.2f} cm  e_z {row['e_z_cm']:+6.2f} cm  e_th {row['e_theta_deg']:+6.2f} deg"
                 f"{'  BAD LANDING' if row.get('bad_landing') else ''}")
    return on_trial


@contextmanager
def dask_client(workers: int = 2, scheduler: str | None = None):
    """A Dask client of the cluster at ``scheduler``, else of a local cluster of ``workers`` single-threaded processes.

    A local cluster is started for the ``with`` block and closed after it.
    """
    from distributed import Client, LocalCluster

    if scheduler:
        with Client(scheduler) as client:
            yield client
        return
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=40) as cluster, Client(cluster) as client:
        yield client


def run_tasks(fn, jobs: list, workers: int = 2, scheduler: str | None = None,
              on_done: Callable[[int, int, dict], None] | None = None) -> list:
    """``[fn(job) for job in jobs]`` in parallel on Dask: an existing cluster or a local one.

    ``scheduler`` (e.g. ``tcp://host:8786``) uses that cluster; otherwise a local cluster of
    ``workers`` single-threaded processes is started for the call (``workers <= 1``: in this
    process, no Dask). Tasks are pure functions of their job that write their own run folders, so
    a rerun skips what is done. A task whose worker dies is rescheduled by the Dask scheduler on
    another worker (up to its ``distributed.scheduler.allowed-failures`` deaths, default 3) and
    resumes the run folder the dead worker left; a task that raises is rerun once (``retries=1``).
    Results come back in the order of ``jobs``. ``on_done(done, total, result)`` (optional) is called
    in this process after each finished job, in the order they finish (progress reporting).
    """
    jobs = list(jobs)
    if not jobs:
        return []
    t0 = time.perf_counter()
    if scheduler is None and (workers <= 1 or len(jobs) == 1):
        results = []
        for i, j in enumerate(jobs):
            results.append(fn(j))
            log.info(f"[{i + 1}/{len(jobs)} done, {time.perf_counter() - t0:.0f} s]")
            if on_done is not None:
                on_done(i + 1, len(jobs), results[-1])
        return results
    from distributed import as_completed

    with dask_client(workers, scheduler) as client:
        client.forward_logging("jumpilc", level=logging.INFO)  # workers' progress lines reach this process
        futures = client.map(fn, jobs, pure=False, retries=1)
        for i, future in enumerate(as_completed(futures)):
            log.info(f"[{i + 1}/{len(jobs)} done, {time.perf_counter() - t0:.0f} s]")
            if on_done is not None:
                on_done(i + 1, len(jobs), future.result())
        return client.gather(futures)


@dataclass(frozen=True)
class Task:
    """A jump target with the reference it is optimised in and the paper's Table II counts (trials)."""

    name: str
    x: float  # m forward
    z: float  # m, landing surface height
    reference: str  # file name in :data:`REFERENCES`
    paper_from_scratch: int | None
    paper_from_skill: int | None
    skill: str = "fwd40"  # the simple jump it starts from: "fwd40" or "fwd60"
    payload_kg: float = 0.0  # unknown to the learner
    paper_source: str = "Exp"  # Table II's tag: "Exp" (hardware) or "Sim"

    @property
    def target(self) -> ilc.Target:
        """The learner's target."""
        return ilc.Target(self.x, self.z)


# Table II's [Exp] rows (paper, hardware): trials to the target from scratch and from the learned 40 cm jump
EXP_TASKS = (
    Task("forward 50 cm", 0.5, 0.0, "fwd50.npz", 15, 3),
    Task("forward 60 cm", 0.6, 0.0, "fwd60.npz", 19, 7),
    Task("box (50, 20) cm", 0.5, 0.2, "box50x20.npz", 19, 9),
    Task("box (60, 10) cm", 0.6, 0.1, "box60x10.npz", 18, 8),
)
PAPER_SIM_TO_HW = {"first_jump_cm": 19.0, "more_trials": 9}
"""Paper: the 40 cm jump learned in simulation first reaches 19 cm on hardware, then 9 more trials to 40 cm."""


def _slug(name: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in name).strip("_").replace("__", "_")


def _row_of(summary: dict) -> dict:
    """A learning run's result row: trials to target, bad landings, errors per trial, QP times and statuses."""
    rows = summary["trials"]
    last = rows[-1] if rows else {}
    return {"reached_at": summary["reached_at_trial"], "trials": len(rows),
            "bad_landings": int(sum(r["bad_landing"] for r in rows)),
            "bad_landing_trials": [r["k"] for r in rows if r["bad_landing"]],
            "bad_landing_angle_trials": [r["k"] for r in rows if r.get("bad_landing_angle")],
            "crash_trials": [r["k"] for r in rows if r.get("crashed")],
            "end_z_m": [r.get("end_z_m") for r in rows],
            "final_cm_cm_deg": [round(last.get(k, float("nan")), 2) for k in ("e_x_cm", "e_z_cm", "e_theta_deg")],
            "errors": [[r["e_x_cm"], r["e_z_cm"], r["e_theta_deg"]] for r in rows],
            "qp_solve_s": [r.get("qp_solve_s") for r in rows], "qp_status": [r.get("qp_status") for r in rows],
            "qp_status_counts": summary.get("qp_status_counts", {}), "stopped": summary.get("stopped"),
            "last": last}


def surrogate_run(out: str | Path, start: ilc.Start, target: ilc.Target, max_trials: int = 20,
                  surrogate: hardware.Surrogate | None = None, seed: int = 0) -> dict:
    """One hardware-path learning run on the surrogate in folder ``out`` (created or resumed); its summary."""
    out = Path(out)
    if not (out / "config.json").exists():
        hardware.init(out, start, target)
    return hardware.surrogate_loop(out, max_trials, surrogate, seed=seed, on_trial=_trial_line(out.name))


def sim_to_surrogate(out: str | Path, max_trials: int = 20, sim_max_trials: int = 20,
                     surrogate: hardware.Surrogate | None = None, sim_out: str | Path | None = None) -> dict:
    """Forward 40 cm learned in simulation (from its TO reference), then moved to the surrogate (Stage III).

    Writes ``sim_fwd40/`` (simulated learning run) and ``skill_sim_fwd40.npz`` into ``sim_out``
    (default ``out``; several surrogate levels can share one simulated run), ``surrogate_fwd40/``
    (hardware-path run on the surrogate) and ``skill_surrogate_fwd40.npz`` (the surrogate-learned
    40 cm jump, the start of :func:`table2_exp`) into ``out``. Returns {"simulation": row, "surrogate": row}.
    """
    out = Path(out)
    sim_out = out if sim_out is None else Path(sim_out)
    target = ilc.Target(0.4)
    sim = ilc.learn(ilc.Start.from_reference(REFERENCES / "fwd40.npz"), target, sim_out / "sim_fwd40",
                    max_trials=sim_max_trials, on_trial=_trial_line("sim_fwd40"))
    skill = ilc.export_skill(sim_out / "sim_fwd40", sim_out / "skill_sim_fwd40.npz")
    hw = surrogate_run(out / "surrogate_fwd40", ilc.Start.from_skill(skill), target, max_trials, surrogate)
    if hw["trials"]:
        ilc.export_skill(out / "surrogate_fwd40", out / "skill_surrogate_fwd40.npz")
    return {"simulation": {**_row_of(sim), "plant": "MuJoCo (simulation)", "folder": str(sim_out / "sim_fwd40")},
            "surrogate": {**_row_of(hw), "plant": "surrogate (simulation)", "folder": str(out / "surrogate_fwd40")}}


def first_trial(start: ilc.Start, target: ilc.Target, plant_config) -> dict:
    """Trial 1 of ``start`` on a plant (simulation state, no MoCap): its summary row (errors at t = N)."""
    from . import sim

    sched = ilc.Schedule.of(start.command)
    log = sim.run_trial(sim.Plant(plant_config), start.command.with_u(start.command.u[: sched.n_c], trial=1), 1.5)
    return ilc.summary_row(1, 1, log, start.target_state(target), sched.n, None)


def gap_sources(skill: str | Path, level: str = "paper") -> list[dict]:
    """Each physical source of a surrogate level alone, then all of them: trial 1 of ``skill`` (forward 40 cm).

    Trial 1 runs on the nominal plant (hard ground, :meth:`Surrogate.plant_config` of the ``ideal``
    level) with one field set to the level's value; simulation state, no MoCap. Rows: source, value,
    why (the level's reason, :data:`jumpilc_core.surrogate.PAPER_SOURCES`), landing x (cm; the
    target is 40 cm), errors at N and whether it landed badly or crashed; and the same trial on the
    level with every source but that one (``without_*``: what the source adds to the others, which
    differs from its effect alone where sources interact).
    """
    start, target = ilc.Start.from_skill(skill), ilc.Target(0.4)
    ideal, spec = surrogates.level("ideal"), surrogates.level(level)
    why = {k: w for k, (_, w) in surrogates.PAPER_SOURCES.items()} if level == "paper" else {}

    def row(source: str, value, sur) -> dict:
        r = first_trial(start, target, sur.plant_config(target))
        return {"source": source, "value": value, "why": why.get(source, ""), "landing_x_cm": 40.0 + r["e_x_cm"],
                **{k: r[k] for k in ("e_x_cm", "e_z_cm", "e_theta_deg", "bad_landing", "crashed")}}

    def without(name: str) -> dict:
        r = first_trial(start, target, dataclasses.replace(spec, **{name: getattr(ideal, name)}).plant_config(target))
        return {"without_landing_x_cm": 40.0 + r["e_x_cm"], "without_e_z_cm": r["e_z_cm"],
                "without_e_theta_deg": r["e_theta_deg"]}

    rows = [row("none (the model)", None, ideal)]
    values = spec.to_dict()
    for name in surrogates.PAPER_SOURCES:
        if getattr(spec, name) != getattr(ideal, name):
            rows.append({**row(name, values[name], dataclasses.replace(ideal, **{name: getattr(spec, name)})),
                         **without(name)})
    rows.append(row(f"all ({level})", None, spec))
    return rows


def _job_logging() -> None:
    logging.getLogger("jumpilc").setLevel(logging.INFO)  # in a Dask worker: lines are forwarded to the caller


def _table2_job(args) -> tuple[str, str, dict]:
    out, task, kind, max_trials, surrogate = args
    _job_logging()
    folder = Path(out) / f"{kind}_{_slug(task.name)}"
    start = (ilc.Start.from_skill(Path(out) / "skill_surrogate_fwd40.npz") if kind == "skill"
             else ilc.Start.from_reference(REFERENCES / task.reference))
    try:
        return task.name, kind, {**_row_of(surrogate_run(folder, start, task.target, max_trials, surrogate)),
                                 "folder": str(folder)}
    except (ilc.ILCError, RuntimeError, ValueError) as exc:  # reported in the table, the folder kept
        return task.name, kind, {"reached_at": None, "trials": None, "bad_landings": None, "error": str(exc)}


def table2_exp(out: str | Path, max_trials: int = 20, tasks: tuple[Task, ...] = EXP_TASKS, from_scratch: bool = True,
               workers: int = 2, surrogate: hardware.Surrogate | None = None, scheduler: str | None = None) -> list[dict]:
    """Table II's [Exp] rows on the surrogate: each task from its TO reference and from the surrogate's 40 cm skill.

    Runs :func:`sim_to_surrogate` first if its skill is missing. One row per task with the paper's
    counts next to ours (``ours_*``: trial at which the target was reached, None if not within
    ``max_trials``); also written to ``out/table2_exp.json``.
    """
    out = Path(out)
    if not (out / "skill_surrogate_fwd40.npz").exists():
        sim_to_surrogate(out, max_trials, surrogate=surrogate)
    jobs = [(out, t, kind, max_trials, surrogate) for t in tasks
            for kind in (("scratch", "skill") if from_scratch else ("skill",))]
    results = run_tasks(_table2_job, jobs, workers, scheduler)
    by = {(name, kind): r for name, kind, r in results}
    rows = []
    for t in tasks:
        sk = by[(t.name, "skill")]
        sc = by.get((t.name, "scratch"))
        rows.append({"task": t.name, "plant": "surrogate (simulation)",
                     "paper_from_scratch": t.paper_from_scratch, "ours_from_scratch": None if sc is None else sc["reached_at"],
                     "paper_from_skill": t.paper_from_skill, "ours_from_skill": sk["reached_at"],
                     "max_trials": max_trials, "from_skill": sk, "from_scratch": sc})
    files.atomic_write_json(out / "table2_exp.json", rows, overwrite=True)
    return rows


# ============================================================================================
# Table I: one task (forward 60 cm) under ground and payload uncertainty, three learners (simulation)
# ============================================================================================
CONDITIONS = {"soft ground": ("soft", 0.0), "hard ground": ("hard", 0.0), "2 kg payload": ("hard", 2.0)}
"""Table I's cases: ground (hard/soft, unknown to the learners) and payload (kg, unknown)."""
METHODS = {"PD-type ILC": "pd-ilc", "ILC-MPC": "ilc-mpc", "proposed ILC": "proposed"}
LITERAL = " (paper's QP as written)"
"""Suffix of Table I's extra rows: the method with :meth:`jumpilc_core.ilc.ILCConfig.paper_literal`."""
TABLE1_METHODS = tuple(METHODS) + ("ILC-MPC" + LITERAL, "proposed ILC" + LITERAL)
"""Table I's learners: the paper's three, and the two QP learners with the paper's QP as written."""
REPORT_TRIALS = (1, 5, 10, 15, 20)


def table1_plant(case: str, gap: str = "none"):
    """Table I's plant of ``case`` (forward 60 cm on its ground, with its payload), with the ``gap`` level's
    robot-side sources (plant only) unless ``gap`` is "none"."""
    from . import sim

    ground, payload = CONDITIONS[case]
    plant = ilc.plant_for(ilc.Target(0.6), ground=sim.Ground.named(ground), payload_kg=payload)
    if gap != "none":  # the case's ground and payload, plus the level's robot-side sources
        plant = dataclasses.replace(plant, **surrogates.level(gap).robot_changes())
    return plant


def _table1_job(args) -> tuple[str, str, dict]:
    out, case, method, max_trials, gap = args
    _job_logging()
    target = ilc.Target(0.6)
    plant = table1_plant(case, gap)
    literal = method.endswith(LITERAL)
    name = METHODS[method.removesuffix(LITERAL)]
    folder = Path(out) / f"{'' if gap == 'none' else f'gap-{gap}_'}{_slug(case)}_{name}{'_paper_literal' if literal else ''}"
    cfg = ilc.ILCConfig().paper_literal() if literal else None
    try:
        s = ilc.learn(ilc.Start.from_reference(REFERENCES / "fwd60.npz"), target, folder, plant, cfg,
                      method=name, max_trials=max_trials, stop_when_reached=False,
                      on_trial=_trial_line(folder.name))
    except ilc.ILCError as exc:  # reported in the table; the run folder keeps the trials done
        return case, method, {"error": str(exc)}
    return case, method, {"reached_at": s["reached_at_trial"], "trials": s["trials"], "folder": str(folder),
                          "stopped": s["stopped"], "qp_status_counts": s["qp_status_counts"], "gap": gap}


GAPS = ("none", "paper")
"""Table I's regimes: the nominal plant, and the same plant with the ``paper`` surrogate's robot-side gap."""


def table1(out: str | Path, max_trials: int = 20, cases=tuple(CONDITIONS), methods=TABLE1_METHODS,
           workers: int = 2, scheduler: str | None = None, gaps: tuple[str, ...] = ("none",),
           gap_methods: tuple[str, ...] = tuple(METHODS)) -> list[dict]:
    """Table I (simulation): forward 60 cm from its TO reference, each case x method, ``max_trials`` trials.

    ``gaps``: the regimes (:data:`GAPS`): "none" runs ``methods`` on the case's plant; a surrogate
    level (e.g. "paper") runs ``gap_methods`` on the case's plant (its ground and payload) with the
    level's robot-side sources added (:meth:`Surrogate.robot_changes`: mass, leg, joint losses,
    latency, motors, battery), simulation state without MoCap. Rows carry ``gap``.

    Every run goes on to ``max_trials`` (it does not stop at the target). Rows: case, method,
    (|e_x|, |e_z|, |e_theta|) at trials 1, 5, 10, 15, 20 (cm, cm, deg; only trials that ran), the
    number of bad landings, the first trial within the tolerances, and the PD-type ILC's
    tracking criterion at trials 1 and 20. Written to ``out/table1.json``.
    """
    out = Path(out)
    jobs = [(out, c, m, max_trials, g) for g in gaps for c in cases for m in (methods if g == "none" else gap_methods)]
    results = run_tasks(_table1_job, jobs, workers, scheduler)
    rows = []
    for (_, _, _, _, gap), (case, method, r) in zip(jobs, results):
        row = {"case": case, "method": method, "plant": "MuJoCo (simulation)", "gap": gap}
        if "error" in r:
            rows.append({**row, "error": r["error"]})
            continue
        tr = r["trials"]
        row["errors"] = {k: [abs(tr[k - 1][f]) for f in ("e_x_cm", "e_z_cm", "e_theta_deg")]  # rounded once, by the report
                         for k in REPORT_TRIALS if k <= len(tr)}
        row["bad_landings"] = int(sum(x["bad_landing"] for x in tr))
        row["bad_landing_trials"] = [x["k"] for x in tr if x["bad_landing"]]
        row["bad_landing_angle_trials"] = [x["k"] for x in tr if x.get("bad_landing_angle")]
        row["crash_trials"] = [x["k"] for x in tr if x.get("crashed")]
        row["reached_at"] = r["reached_at"]
        row["all_errors"] = [[x["e_x_cm"], x["e_z_cm"], x["e_theta_deg"]] for x in tr]
        row["qp_solve_s"] = [x.get("qp_solve_s") for x in tr]
        row["qp_status"] = [x.get("qp_status") for x in tr]
        row["qp_status_counts"] = r["qp_status_counts"]
        row["stopped"] = r["stopped"]
        row["folder"] = r["folder"]
        if tr[0].get("joint_err_rad") is not None:
            row["joint_err_rad"] = {"trial_1": tr[0]["joint_err_rad"], f"trial_{len(tr)}": tr[-1]["joint_err_rad"]}
        rows.append(row)
    files.atomic_write_json(out / "table1.json", rows, overwrite=True)
    return rows


# ============================================================================================
# Table II (simulation): all seven tasks, from scratch vs from the learned simple jump
# ============================================================================================
TABLE2_TASKS = EXP_TASKS + (
    Task("box (50, 40) cm", 0.5, 0.4, "box50x40.npz", 20, 5, "fwd60", 0.0, "Sim"),
    Task("box (60, 30) cm", 0.6, 0.3, "box60x30.npz", 18, 4, "fwd60", 0.0, "Sim"),
    Task("2 kg payload, 60 cm", 0.6, 0.0, "fwd60.npz", 20, 9, "fwd60", 2.0, "Sim"),
)
"""Table II's seven rows: [Exp] rows start from the learned forward 40 cm jump, [Sim] rows from 60 cm."""
SIMPLE = {"fwd40": 0.4, "fwd60": 0.6}
"""The simple jumps skills start from: name -> forward distance (m), flat hard ground, from its TO reference."""


def simple_skill(out: str | Path, name: str, max_trials: int = 20) -> Path:
    """Learn a simple forward jump (simulation, hard ground) into ``out/simple_<name>``; export ``out/skill_<name>.npz``."""
    out = Path(out)
    ilc.learn(ilc.Start.from_reference(REFERENCES / f"{name}.npz"), ilc.Target(SIMPLE[name]), out / f"simple_{name}",
              max_trials=max_trials, on_trial=_trial_line(f"simple_{name}"))
    return ilc.export_skill(out / f"simple_{name}", out / f"skill_{name}.npz")


def cached_skill(name: str, max_trials: int = 20, cache: str | Path = SKILLS,
                 runs: str | Path = ROOT / "build" / "skills") -> Path:
    """The learned simple jump ``name`` from the cache ``cache/<name>.npz``, learned first if missing or stale.

    Stale: learned by other code or from other references (:func:`code_key`, recorded in
    ``<name>.json``) or with another trial cap. The learning run is kept in ``runs/code-<key>/``.
    """
    cache, key = Path(cache), code_key()
    path, meta = cache / f"{name}.npz", cache / f"{name}.json"
    if path.exists() and meta.exists():
        m = files.read_json(meta)
        if m.get("code_key") == key and m.get("max_trials") == max_trials:
            return path
    learned = simple_skill(run_root(runs), name, max_trials)
    info = files.read_json(learned.with_suffix(".json"))
    info.update(code_key=key, max_trials=max_trials)
    files.atomic_write_bytes(path, learned.read_bytes(), overwrite=True)
    files.atomic_write_json(meta, info, overwrite=True)
    return path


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
            cfg = ilc.transfer.paper_transfer(cfg)
    else:
        start, cfg = ilc.Start.from_reference(REFERENCES / task.reference), ilc.ILCConfig()
    plant = ilc.plant_for(task.target, payload_kg=task.payload_kg)
    s = ilc.learn(start, task.target, folder, plant, cfg=cfg, max_trials=max_trials,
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
    from . import mpc

    out = Path(out)
    task = EXP_TASKS[2]
    m = mpc.run(ilc.Start.from_reference(REFERENCES / task.reference), task.target, out / "srb_mpc")
    if skills is None:
        simple_skill(out, "fwd40", max_trials)
    ilc_row = task_run(out, task, "skill", max_trials, skills=skills)
    return {"mpc": m["trials"][0], "mpc_folder": str(out / "srb_mpc"), "ilc": ilc_row}


# ============================================================================================
# Notebook helpers: references, limits of a jump, result files
# ============================================================================================
REFERENCE_NAMES = ("fwd40", "fwd50", "fwd60", "box50x20", "box60x10", "box50x40", "box60x30")
"""The paper's jump references (``make references``): forward 40/50/60 cm and the four boxes."""


def reference_summary(name: str) -> dict:
    """A TO reference's task, phase durations (s) and peaks: per-motor torque (N*m), voltage (V), |f_x|/f_z."""
    from . import to

    ref = to.Reference.load(REFERENCES / f"{name}.npz")
    return {"name": name, **_reference_figures(ref), "ipopt_iterations": ref.meta.get("iterations"),
            "solve_s": ref.meta.get("solve_s")}


def _reference_figures(ref) -> dict:
    """Task (cm), phase durations (s), take-off velocity (m/s) and peaks of a reference, under our motor model."""
    import numpy as np

    from . import robot

    tau, volt = ref.motor_torque_voltage(robot.RobotParams.default())
    fz, fx = ref.f[:, [1, 3]], ref.f[:, [0, 2]]
    loaded = fz > 1.0
    task = ref.meta.get("task", {})
    n_c = ref.n_dc + ref.n_sc
    return {"x_cm": 100 * task.get("x", 0.0), "z_cm": 100 * (task.get("box_height") or task.get("z") or 0.0),
            "all_leg_s": ref.n_dc * ref.dt, "rear_leg_s": ref.n_sc * ref.dt, "flight_s": ref.n_fl * ref.dt,
            "takeoff_vx_mps": float(ref.body[n_c, 3]), "takeoff_vz_mps": float(ref.body[n_c, 4]),
            "max_abs_torque_nm": float(np.abs(tau).max()), "max_abs_voltage_v": float(np.abs(volt).max()),
            "max_friction_ratio": float((np.abs(fx[loaded]) / fz[loaded]).max()),
            "peak_rear_fz_n": float(ref.f[:, 3].max())}


LAB_REFERENCES = ROOT.parent / "shared" / "data" / "drcl_a1_references"
"""The paper's lab's MATLAB references (``../shared``, not in the project; :mod:`jumpilc_core.mat_reference`)."""
LAB_PAIRS = (("forward 40 cm", 0.4, 0.0, "jumpingFull_A1_1ms_h00_d40_interp.mat"),
             ("forward 60 cm", 0.6, 0.0, "jumpingFull_A1_1ms_h00_d60_interp.mat"),
             ("box (60, 20) cm", 0.6, 0.2, "jumpingFull_A1_1ms_h20_d60_interp.mat"))
"""Targets both have: task, x (m), surface z (m), the lab's file."""


def lab_comparison(out: str | Path, lab: str | Path = LAB_REFERENCES) -> tuple[list[dict], list[tuple]]:
    """Our TO references next to the lab's at the same targets: rows and (task, ours, lab) Reference pairs.

    Ours: :func:`jumpilc_core.to.reference` (reused from ``out`` when its inputs are unchanged); the
    lab's: converted by :func:`jumpilc_core.mat_reference.from_mat`. Both rows use our motor model
    for voltages. Empty if ``lab`` is absent.
    """
    from . import mat_reference, to

    lab, out = Path(lab), Path(out)
    if not lab.is_dir():
        return [], []
    rows, pairs = [], []
    for task, x, z, fname in LAB_PAIRS:
        ours = to.reference(x, z, out=out / f"ours_{_slug(task)}.npz")
        theirs = mat_reference.from_mat(lab / fname)
        pairs.append((task, ours, theirs))
        for source, ref in (("ours (TO, CasADi)", ours), ("lab (DRCL-USC TO, MATLAB)", theirs)):
            rows.append({"task": task, "source": source, **_reference_figures(ref)})
    return rows, pairs


def jump_limits(log) -> dict:
    """Peaks over the take-off contact phases of a trial log: |tau| (N*m), |V| (V) and |f_t|/f_z per foot."""
    import numpy as np

    from . import trial

    m = log.t <= (log.takeoff_t or log.t[-1])
    return {"max_abs_torque_nm": float(np.abs(log.tau_applied[m]).max()),
            "max_abs_voltage_v": float(np.abs(log.voltage[m]).max()),
            "max_friction_ratio": trial.max_friction_ratio(log.foot_force[m], min_normal=5.0),
            "takeoff_s": None if log.takeoff_t is None else float(log.takeoff_t)}


def trial_logs(folder: str | Path, trials=None) -> dict:
    """A run folder's trial logs, ``{"trial k": TrialLog}`` in trial order (``trials``: which k; default all)."""
    from . import trial

    paths = sorted((Path(folder) / "trials").glob("trial_*.npz"))
    out = {}
    for p in paths:
        k = int(p.stem.split("_")[1])
        if trials is None or k in trials:
            out[f"trial {k}"] = trial.TrialLog.load(p)
    return out


def save_results(results: str | Path, notebook: str, obj: dict) -> Path:
    """Write a notebook's result rows to ``results/<notebook>.json`` (read by :mod:`jumpilc_core.report`)."""
    return files.atomic_write_json(Path(results) / f"{notebook}.json",
                                   {**obj, "notebook": notebook, "code_version": files.code_version(),
                                    "code_key": code_key()}, overwrite=True)


def target_point(folder: str | Path) -> tuple[float, float]:
    """A learning run's trunk CoM target at the evaluation instant: (x from the start, z), m."""
    cfg = files.read_json(Path(folder) / "config.json")
    start = ilc.Start.from_run(folder)
    body = start.target_state(ilc.Target(**cfg["target"]))
    n = ilc.Schedule.of(start.command).n
    return float(body[n, 0]), float(body[n, 1])


def skill_info(path: str | Path) -> dict:
    """A skill's provenance (its ``.json``): source run, trial, ``reached_at`` (None if never reached), target."""
    meta = files.read_json(Path(path).with_suffix(".json"))
    return {**meta, "reached_at": meta["trial"] if meta.get("reached") else None}
