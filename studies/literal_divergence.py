"""Why the paper's method as written drifts away, and what makes it converge: the plant's answer to its steps.

Issue 41, item 4. Table I's "paper's method as written" rows (``ILCConfig.paper_literal()``,
``ControllerConfig.paper_literal()``) get worse trial by trial where our learner reaches the target. This study
measures why on the tuning set only: the tuning set's flat and box references from scratch on the nominal URDF plant,
hard ground (our TO's forward 55 cm and box (45, 15) cm, the lab's forward 20, 30 and 80 cm; no table's task, start or
plant), 20 trials each, the command held once within the tolerances (the paper's schedule).

Variants (:func:`variants`): the paper's method as written; it with each of our additions switched on alone (the
:data:`jumpilc_core.ilc.config.ADDITIONS` a run from a reference reads, the controller's swing lead and take-off guard,
our Q^u and our stages); our learner with each switched off alone; and the paper's method with the following joint
reference plus each other addition alone. They run on the tuning plants themselves (copy 0). The chain that turns
one into the other (:data:`CHAIN`: as written, + the following joint reference, + our Q^u, ours) runs on
``--copies`` seeded perturbed copies as well (:func:`jumpilc_core.experiments.tuning_set.perturbed`): a population.

Per run: the trial that reached the target, the last trial's errors, the unsafe trials (a bad landing or a crash);
per variant and stage, the plant's gain on the learner's predicted move at t = N (:func:`jumpilc_core.analysis.
response.gain`, least squares pooled over the runs' updates whose two trials are safe: 1 is the SRB model's
prediction, 0 no move, < 0 a move against it). A learning step whose answer is g times its prediction multiplies
the error by about 1 - g: it converges for 0 < g < 2, stalls at g near 0, drifts away at g < 0 and oscillates with
growing swings at g > 2. It chooses nothing. Simulation.

    .venv/bin/python studies/literal_divergence.py [--copies 4] [--workers 2]

About 8 min on 2 workers at ``--copies 4``; run folders in ``build/studies/literal_divergence/code-<key>`` (reused
while the code is). Results: ``studies/results/literal_divergence.md``.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpilc_core import control, experiments, ilc, sim  # noqa: E402
from jumpilc_core.analysis import response  # noqa: E402
from jumpilc_core.experiments import cache, runner, tuning_set  # noqa: E402
from jumpilc_core.ilc import runfolder  # noqa: E402
from jumpilc_core.ilc.config import ADDITIONS  # noqa: E402
from studies import results_file  # noqa: E402

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; make tuning chooses every tuned value, on the tuning set)."""

OUT = results_file.BUILD / "literal_divergence"
MAX_TRIALS = 20
TASKS = tuple(t for t in tuning_set.TUNING_TASKS
              if t.start == "reference" and t.plant == "nominal" and t.ground == "hard" and t.payload_kg == 0)
"""The tuning set's runs from a reference on the nominal plant, hard ground, no payload."""
SKILL_ONLY = ("skill_prior", "transfer", "skill_qu")
"""Additions a run from a reference does not read (they act on a run from a skill)."""
CONTROLLER = ("swing_lead", "takeoff_guard")
"""The controller's additions (``ControllerConfig.paper_literal`` switches them off)."""
OURS, LITERAL = ilc.ILCConfig(), ilc.ILCConfig().paper_literal()
OURS_CC, LITERAL_CC = control.ControllerConfig(), control.ControllerConfig().paper_literal()
FOLLOW = {"follow_reference": True}
FOLLOWING = "following joint reference"
"""The name of the ``follow_reference`` switch in the variants' names."""
CHAIN = ("as written", f"as written + {FOLLOWING}", f"as written + {FOLLOWING} + Q^u", "ours")
"""The variants run on every copy, in the order that turns the paper's method into ours."""


def _switches() -> dict[str, tuple[dict, dict, dict, dict]]:
    """name -> (ILC changes to ours, to the paper's; controller changes to ours, to the paper's) of each switch."""
    out = {FOLLOWING if f == "follow_reference" else f: ({f: getattr(OURS, f)}, {f: getattr(LITERAL, f)}, {}, {})
           for f in ADDITIONS if f not in SKILL_ONLY and getattr(OURS, f) != getattr(LITERAL, f)}
    out.update({f: ({}, {}, {f: getattr(OURS_CC, f)}, {f: getattr(LITERAL_CC, f)}) for f in CONTROLLER})
    out["Q^u"] = ({"qu": OURS.qu}, {"qu": LITERAL.qu}, {}, {})
    out["stages"] = ({"stage1_trials": OURS.stage1_trials, "stage2_trials": OURS.stage2_trials},
                     {"stage1_trials": LITERAL.stage1_trials, "stage2_trials": LITERAL.stage2_trials}, {}, {})
    return out


def variants() -> dict[str, tuple[str, dict, dict]]:
    """name -> (base "ours" or "literal", ILC changes, controller changes)."""
    sw = _switches()
    v = {"as written": ("literal", {}, {})}
    v.update({f"as written + {k}": ("literal", ours, ours_cc) for k, (ours, _, ours_cc, _) in sw.items()})
    v["ours"] = ("ours", {}, {})
    v.update({f"ours - {k}": ("ours", lit, lit_cc) for k, (_, lit, _, lit_cc) in sw.items()})
    v.update({f"as written + {FOLLOWING} + {k}": ("literal", {**FOLLOW, **ours}, ours_cc)
              for k, (ours, _, ours_cc, _) in sw.items() if k != FOLLOWING})
    return v


def _folder(out: Path, name: str, task, copy: int) -> Path:
    return out / _slug(name) / f"{_slug(task.name)}_copy{copy}"


def _slug(text: str) -> str:
    """A folder name for a variant or task name."""
    return "".join(c if c.isalnum() else "_" for c in text.replace("+", "plus").replace("-", "minus")).strip("_")


def _job(args) -> dict:
    out, name, (base, changes, cc_changes), task, copy = args
    runner._job_logging()
    cfg = dataclasses.replace(OURS if base == "ours" else LITERAL, **changes)
    cc = dataclasses.replace(OURS_CC if base == "ours" else LITERAL_CC, **cc_changes)
    folder = _folder(out, name, task, copy)
    s = sim.learn(ilc.Start.from_reference(cache.REFERENCES / f"{task.reference}.npz"), task.target, folder,
                  tuning_set._plant(task, copy), cfg=cfg, controller_config=cc, max_trials=MAX_TRIALS,
                  stop_when_reached=False)
    unsafe = {r["k"] for r in s["trials"] if r["bad_landing"] or r["crashed"]}
    moves = [{"stage": m["stage"], "error": m["error"], "asked": m["asked"], "answered": m["answered"],
              **step_shape(folder, m["k"])}
             for m in response.moves(folder) if m["k"] not in unsafe and m["k"] + 1 not in unsafe]
    last = s["trials"][-1]
    return {"variant": name, "task": task.name, "copy": copy, "reached_at": s["reached_at_trial"],
            "unsafe": len(unsafe), "trials": len(s["trials"]), "stopped": s["stopped"] is not None,
            "last": [last["e_x_cm"], last["e_z_cm"], last["e_theta_deg"]], "moves": moves}


def _u_at_1ms(cmd, n: int) -> np.ndarray:
    """(n, 4) a command's force profile at 1 ms (a knot formulation's command holds it at 10 ms)."""
    t = np.arange(len(cmd.u)) * cmd.u_dt
    return np.stack([np.interp(np.arange(n) * 1e-3, t, cmd.u[:, j]) for j in range(cmd.u.shape[1])], axis=1)


def step_shape(run: Path, k: int) -> dict:
    """Where update k put its force change: sum of |Delta u|^2 (N^2, 1 ms samples) over the all-leg contact and over
    the whole contact, and sum of |Delta q_ref|^2 (rad^2) over the command with its sample count."""
    a, b = runfolder.load_command(run, k), runfolder.load_command(run, k + 1)
    n_dc, n_c = int(round(a.t_dc / 1e-3)), int(round(a.t_contact / 1e-3))
    du = _u_at_1ms(b, n_c) - _u_at_1ms(a, n_c)
    t = a.t_ref if len(a.t_ref) > len(b.t_ref) else b.t_ref  # the finer of the two grids (10 ms or 1 ms)
    dq = np.stack([np.interp(t, b.t_ref, b.q_ref[:, j]) - np.interp(t, a.t_ref, a.q_ref[:, j])
                   for j in range(a.q_ref.shape[1])], axis=1)
    return {"du2_all_leg": float(np.sum(du[:n_dc] ** 2)), "du2": float(np.sum(du ** 2)),
            "dq2": float(np.sum(dq ** 2)), "dq_n": int(dq.size)}


def _ratio(made: list[dict], a: str, b: str = "error") -> np.ndarray:
    """Per component, least squares sum(m[a] * m[b]) / sum(m[b]^2) over ``made``."""
    x, e = np.array([m[a] for m in made], float), np.array([m[b] for m in made], float)
    return (x * e).sum(axis=0) / np.maximum((e * e).sum(axis=0), 1e-12)


def _components(v) -> str:
    return ", ".join(f"{x:+.2f}" for x in v)


def step_rows(rows: list[dict], stage: int = 2) -> list[dict]:
    """Per :data:`CHAIN` variant, its ``stage`` steps pooled over tasks and copies: the share of the final error the
    step asked for and got, the error's contraction per step (E_k+1 = c E_k, least squares; |c| < 1 converges,
    c < -1 swings with growing amplitude), where the force change went and how far the joint reference moved."""
    out = []
    for name in CHAIN:
        made = [m for r in rows if r["variant"] == name for m in r["moves"] if m["stage"] == stage]
        if not made:
            out.append({"variant": name, "updates": 0})
            continue
        out.append({"variant": name, "updates": len(made),
                    "asked / error (x, z, pitch)": _components(-_ratio(made, "asked")),
                    "got / error": _components(-_ratio(made, "answered")),
                    "contraction c": _components(1 + _ratio(made, "answered")),
                    "force change in all-leg contact (share of sum of squares)":
                        f"{sum(m['du2_all_leg'] for m in made) / sum(m['du2'] for m in made):.2f}",
                    "joint-reference change r.m.s. (mrad)":
                        f"{1e3 * np.sqrt(sum(m['dq2'] for m in made) / sum(m['dq_n'] for m in made)):.1f}"})
    return out


def gains(rows: list[dict], stage: int) -> list[float | None] | None:
    """The plant's gain per component (x, z, pitch) on the predicted move at N, pooled over ``rows``' safe updates of
    ``stage`` (None: no such update)."""
    made = [m for r in rows for m in r["moves"] if m["stage"] == stage]
    if not made:
        return None
    return [response.gain([m["asked"][i] for m in made], [m["answered"][i] for m in made]) for i in range(3)]


def _gain_text(g) -> str:
    return "—" if g is None else ", ".join("—" if v is None else f"{v:+.2f}" for v in g)


def population_rows(rows: list[dict]) -> list[dict]:
    """One row per :data:`CHAIN` variant over every task and copy."""
    out = []
    for name in CHAIN:
        rs = [r for r in rows if r["variant"] == name]
        counts = [r["reached_at"] if r["reached_at"] is not None else MAX_TRIALS + 1 for r in rs]
        within = sum(abs(r["last"][0]) <= 1 and abs(r["last"][1]) <= 2 and abs(r["last"][2]) <= 2 for r in rs)
        out.append({"variant": name, "runs": len(rs), "reached within 20": sum(r["reached_at"] is not None for r in rs),
                    f"median trials to target (not reached: {MAX_TRIALS + 1})": float(np.median(counts)),
                    "trial 20 within tolerance": within,
                    "unsafe trials": sum(r["unsafe"] for r in rs), "stopped (QP)": sum(r["stopped"] for r in rs),
                    **{f"gain Stage {s} (x, z, pitch)": _gain_text(gains(rs, s)) for s in (1, 2, 3)}})
    return out


def ablation_rows(rows: list[dict]) -> list[dict]:
    """One row per variant on copy 0: per task the trial that reached (or the last errors) and the unsafe trials."""
    out = []
    for name in variants():
        rs = {r["task"]: r for r in rows if r["variant"] == name and r["copy"] == 0}
        row = {"variant": name}
        for t in TASKS:
            r = rs[t.name]
            res = (f"trial {r['reached_at']}" if r["reached_at"] is not None else
                   "(" + ", ".join(f"{v:+.1f}" for v in r["last"]) + ")" + (" stopped" if r["stopped"] else ""))
            row[t.name.removesuffix(" from scratch").replace("from the lab's reference", "(lab)")] = \
                res + (f", {r['unsafe']} unsafe" if r["unsafe"] else "")
        row["reached"] = f"{sum(r['reached_at'] is not None for r in rs.values())} of {len(TASKS)}"
        row["gain Stage 2, 3 (x, z, pitch)"] = "; ".join(_gain_text(gains(list(rs.values()), s)) for s in (2, 3))
        out.append(row)
    return out


def body(rows: list[dict], copies: int) -> str:
    """The results file's text from the runs' rows."""
    tasks = "; ".join(t.name for t in TASKS)
    return "\n".join([
        f"Tuning tasks ({tasks}), nominal URDF plant, hard ground, {MAX_TRIALS} trials, the command held once within "
        "the tolerances (1 cm, 2 cm, 2°). \"gain\": least-squares share of the learner's predicted move at N "
        "(x, z, pitch) the plant gave, pooled over the updates whose two trials are safe (1: the SRB model's "
        "prediction; a step multiplies the error by about 1 - gain: 0 < gain < 2 converges, near 0 stalls, < 0 "
        "drifts away, > 2 swings with growing amplitude).", "",
        f"## The chain from the paper's method as written to ours, over copies 0-{copies} of every task's plant", "",
        results_file.table(population_rows(rows)), "",
        "### Their Stage II steps", "",
        "Pooled over the tasks' and copies' Stage II updates whose two trials are safe; components x, z, pitch at N. "
        "\"asked / error\": the share of the final error the step's predicted move removes; \"got / error\": the "
        "share the plant's answer removed; contraction c: the final error after the step is about c times the one "
        "before (|c| < 1 converges, c < -1 swings with growing amplitude).", "",
        results_file.table(step_rows(rows)), "",
        "## Each switch alone (copy 0): on the paper's method, off ours, and on the paper's method with the "
        "following joint reference", "",
        "A cell: the trial that reached the target, or the last trial's errors (cm, cm, deg) when none did; unsafe: "
        "trials with a bad landing or a crash; \"stopped\": an infeasible or unsolved QP ended the run.", "",
        results_file.table(ablation_rows(rows))])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--copies", type=int, default=4, help="perturbed copies besides the plants themselves (CHAIN)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=None,
                    help="run folders (default: build/studies/literal_divergence/code-<key>)")
    a = ap.parse_args()
    out = a.out or OUT / f"code-{experiments.code_key()}"
    out.mkdir(parents=True, exist_ok=True)
    vs = variants()
    jobs = [(out, n, vs[n], t, c) for n in CHAIN for c in range(a.copies + 1) for t in TASKS]
    jobs += [(out, n, s, t, 0) for n, s in vs.items() if n not in CHAIN for t in TASKS]
    rows = experiments.run_tasks(_job, jobs, a.workers)
    print(results_file.table(population_rows(rows)))
    results_file.write(__file__, __doc__, body(rows, a.copies))


if __name__ == "__main__":
    main()
