"""The knot QP against the 1 ms QP, run by run: where the tables' learning runs of the two formulations part, by how
much the first update that differs moves the forces, and whether the counts that moved are the formulation or the plant.

Issue 40 made the knot QP (:mod:`jumpilc_core.ilc.knots`) the update's default; its optimum is within a few tens of N
of the 1 ms QP's (``tests/test_knots.py``), and a learning run is chaotic in its details. This study runs each
simulated row of the tables that the update's QP enters -- Table I's proposed ILC on each case, on the nominal plant
and with the ``paper`` gap (``experiments.table1_plant``), and Table II's simulated rows (each task from scratch, from
its learned simple jump, and with the paper's transfer, as ``experiments.table2.task_run`` runs them) -- once with each
formulation (``ILCConfig.formulation``, nothing else changed; the simple jumps are learned with the same formulation),
on the table's own plant (copy 0) and on ``--copies`` seeded perturbed copies of it
(:func:`jumpilc_core.experiments.tuning_set.perturbed`: trunk mass, ground stiffness, joint friction). It chooses
nothing: copy 0 is the table's own run (this is the run-by-run account issue 40 asks for), the copies say whether a
count that moved did so because of the formulation or as any small change to the plant moves it.

Per row, on copy 0: each formulation's reached-at, the first trial whose landing differs between the two runs (by more
than 0.1 cm or 0.1 deg in e_x, e_z, e_theta: the trials before it are the same jump), and the first command that
differs: its largest force difference (N) and how long before its leg's lift-off that is. On the copies: how often the
two formulations' reached-at differ by more than one trial, and the mean of knots minus 1 ms (not reached: cap + 1).
The Table II [Exp] rows on the hardware surrogate are not run here (they learn through the file-driven loop).
``--workers``: local Dask workers. Simulation; about 10 min on 2 workers at ``--copies 2`` (run folders kept under
``build/studies/formulation_runs/`` and reused while the code is). Results: ``studies/results/formulation_runs.md``.

    .venv/bin/python studies/formulation_runs.py [--copies 2] [--workers 2] [--only table1|table2]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpilc_core import experiments, ilc, sim  # noqa: E402
from jumpilc_core.experiments import results, runner, tuning_set  # noqa: E402
from jumpilc_core.ilc import transfer  # noqa: E402
from jumpilc_core.model import world  # noqa: E402
from studies import results_file  # noqa: E402

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; every tuned value is chosen by make tuning on the tuning set)."""

OUT = results_file.BUILD / "formulation_runs"
FORMULATIONS = ("knots", "1ms")
SAME_CM_DEG = 0.1
"""Two trials are the same jump when e_x, e_z (cm) and e_theta (deg) agree within this."""


def _skill(out: Path, name: str, formulation: str) -> Path:
    """The simple jump ``name`` learned on the nominal plant with ``formulation`` (as experiments.cached_skill does)."""
    folder = out / f"simple_{name}_{formulation}"
    cfg = ilc.ILCConfig(formulation=formulation)
    sim.learn(ilc.Start.from_reference(experiments.REFERENCES / f"{name}.npz"), ilc.Target(experiments.SIMPLE[name]),
              folder, cfg=cfg, max_trials=20, on_trial=runner._trial_line(folder.name))
    return ilc.export_skill(folder, out / f"skill_{name}_{formulation}.npz")


def _job(args) -> dict:
    """One row's run with one formulation on one copy of its plant."""
    out, table, name, kind, formulation, copy = args
    runner._job_logging()
    if table == "table1":
        case, gap = name, kind
        plant = tuning_set.perturbed(experiments.table1_plant(case, gap), copy)
        start, target = ilc.Start.from_reference(experiments.REFERENCES / "fwd60.npz"), ilc.Target(0.6)
        cfg, stop = ilc.ILCConfig(formulation=formulation), False  # Table I runs all 20 trials
    else:
        task = next(t for t in experiments.TABLE2_TASKS if t.name == name)
        target = task.target
        plant = tuning_set.perturbed(sim.plant_for(target), copy)
        if task.payload_kg:
            plant = dataclasses.replace(plant, payload=world.Payload(task.payload_kg))
        if kind == "scratch":
            start, cfg = ilc.Start.from_reference(experiments.REFERENCES / task.reference), ilc.ILCConfig()
        else:
            start = ilc.Start.from_skill(out / f"skill_{task.skill}_{formulation}.npz")
            cfg = ilc.ILCConfig(stages="goal")
            cfg = transfer.paper_transfer(cfg) if kind == "skill_paper" else cfg
        cfg, stop = dataclasses.replace(cfg, formulation=formulation), True
    folder = out / f"{table}_{results._slug(name)}_{kind}_{formulation}_copy{copy}"
    try:
        s = sim.learn(start, target, folder, plant, cfg=cfg, max_trials=20, stop_when_reached=stop,
                      on_trial=runner._trial_line(folder.name))
    except ilc.ILCError as exc:
        return {"table": table, "name": name, "kind": kind, "formulation": formulation, "copy": copy,
                "error": str(exc), "folder": str(folder)}
    errs = [[t["e_x_cm"], t["e_z_cm"], t["e_theta_deg"]] for t in s["trials"]]
    return {"table": table, "name": name, "kind": kind, "formulation": formulation, "copy": copy,
            "reached_at": s["reached_at_trial"], "errors": errs, "folder": str(folder), "error": None}


def divergence(a: dict, b: dict) -> dict:
    """Where two runs of one row part: the first trial whose landing differs, and the first command that differs
    (its largest force difference, N, and how long before that leg's lift-off, s)."""
    ea, eb = np.asarray(a["errors"], float), np.asarray(b["errors"], float)
    n = min(len(ea), len(eb))
    diff = np.flatnonzero(np.any(np.abs(ea[:n] - eb[:n]) > SAME_CM_DEG, axis=1))
    first = int(diff[0]) + 1 if len(diff) else None
    out = {"first_trial_apart": first, "max_force_diff_n": None, "before_liftoff_s": None, "command": None}
    for k in range(1, n + 1):
        ca, cb = ilc.load_command(a["folder"], k), ilc.load_command(b["folder"], k)
        d = np.abs(ca.u - cb.u)
        if d.max() > 1e-9:
            t, j = np.unravel_index(np.argmax(d), d.shape)
            sched = ilc.Schedule.of(ca)
            stance = np.flatnonzero(sched.stance_mask()[:, j])
            out.update(command=k, max_force_diff_n=float(d.max()),
                       before_liftoff_s=float((stance[-1] - t) * sched.dt) if len(stance) else None)
            break
    return out


CAP = 21
"""A run that did not reach the target in 20 trials counts as this many in the copies' differences."""


def _count(r: dict) -> int | None:
    """A run's reached-at (None: not reached, or the update failed)."""
    return None if r.get("error") else r["reached_at"]


def _moved(k: int | None, m: int | None) -> bool:
    """Two counts more than one trial apart, or one of them not reached."""
    return (k is None) != (m is None) or (k is not None and abs(k - m) > 1)


def summarise(rows: list[tuple], done: dict, copies: int) -> tuple[list[dict], str]:
    """The results table (a row per table row: copy 0's pair traced, the copies' counts) and its summary line, from
    the runs ``done`` ({(table, name, kind, formulation, copy): run})."""
    table, all_d, moved = [], [], 0
    for tb, name, kind in rows:
        k0, m0 = done[(tb, name, kind, "knots", 0)], done[(tb, name, kind, "1ms", 0)]
        moved += _moved(_count(k0), _count(m0))
        row = {"table": "I" if tb == "table1" else "II", "row": name,
               "start / gap": kind.replace("skill_paper", "jump, paper's transfer").replace("skill", "jump"),
               "knots": _count(k0) or "-", "1 ms": _count(m0) or "-"}
        if k0.get("error") or m0.get("error"):
            row["apart from trial"] = "error: " + (k0.get("error") or m0.get("error"))[:60]
        else:
            d = divergence(k0, m0)
            row["apart from trial"] = d["first_trial_apart"] or "never"
            row["first command apart: max force diff (N), before lift-off (s)"] = (
                "none" if d["command"] is None else
                f"command {d['command']}: {d['max_force_diff_n']:.1f} N, {d['before_liftoff_s']:.3f} s")
        pairs = [(_count(done[(tb, name, kind, "knots", c)]), _count(done[(tb, name, kind, "1ms", c)]))
                 for c in range(1, copies + 1)]
        diffs = [(k or CAP) - (m or CAP) for k, m in pairs]
        all_d += diffs
        row[f"copies 1-{copies}: knots / 1 ms"] = ", ".join(f"{k or '-'}/{m or '-'}" for k, m in pairs)
        row["copies apart by > 1"] = sum(abs(x) > 1 for x in diffs)
        row["mean knots - 1 ms (copies)"] = f"{np.mean(diffs):+.1f}" if diffs else ""
        table.append(row)
        print(" | ".join(str(v) for v in row.values()), flush=True)
    summary = (f"Rows whose copy-0 count moved by more than one trial (or reached in one formulation only): "
               f"{moved} of {len(table)}. Over the {len(all_d)} perturbed copies, knots minus 1 ms: mean "
               f"{np.mean(all_d):+.2f} trials, {sum(abs(x) > 1 for x in all_d)} apart by more than one trial "
               f"(not reached counted as {CAP}).")
    return table, summary


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--copies", type=int, default=2, help="perturbed copies besides the table's own plant")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--only", choices=("table1", "table2"), default=None)
    a = ap.parse_args()
    out = OUT / f"code-{experiments.code_key()}"
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    if a.only != "table2":
        rows += [("table1", case, gap) for gap in experiments.GAPS for case in experiments.CONDITIONS]
    if a.only != "table1":
        for f in FORMULATIONS:
            for name in sorted({t.skill for t in experiments.TABLE2_TASKS}):
                if not (out / f"skill_{name}_{f}.npz").exists():
                    _skill(out, name, f)
        rows += [("table2", t.name, k) for t in experiments.TABLE2_TASKS for k in ("scratch", "skill", "skill_paper")]
    jobs = [(out, tb, name, kind, f, c) for tb, name, kind in rows for c in range(a.copies + 1) for f in FORMULATIONS]
    done = {(r["table"], r["name"], r["kind"], r["formulation"], r["copy"]): r
            for r in experiments.run_tasks(_job, jobs, a.workers)}
    (out / "runs.json").write_text(json.dumps(list(done.values()), indent=1))
    table, summary = summarise(rows, done, a.copies)
    print(summary)
    results_file.write(__file__, __doc__, "Each simulated table row with the knot QP and with the 1 ms QP (copy 0: the "
                       "table's own plant; \"-\": not reached in 20 trials).\n\n" + summary + "\n\n"
                       + results_file.table(table))


if __name__ == "__main__":
    main()
