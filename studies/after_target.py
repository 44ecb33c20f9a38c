"""What the proposed ILC does once it has reached the target, if it goes on learning: the tuning set's lab references.

Issue 41: from the paper's lab's own references our learner reached forward 60 cm and then left it, its pitch
growing trial by trial to bad landings. This study measures that on the tuning set only (the lab's files the tables
do not use: flat jumps of 20, 30 and 80 cm, ``../shared/data/drcl_a1_references``, converted by
:func:`jumpilc_core.to.mat_import.from_mat`; hard ground, and 30 cm with the unknown 2 kg payload), 20 trials each,
twice: learning on after every trial (``learn_at_target``, the tables' protocol before issue 41) and holding the
command at the target (the paper's schedule, Stage III "until the robot reaches the target": the code's default).
Per run: the trial that reached the target and, if it left it, the first after it outside the tolerances
(:func:`jumpilc_core.analysis.response.leaves`); over the Stage III updates before the first unsafe trial, the
plant's gain per component (:func:`jumpilc_core.analysis.response.gain`: 1 is the SRB model's prediction, < 0 the plant
moving against the learner) and the take-off delay against the schedule from the first Stage III trial to the last
before that unsafe one. It chooses nothing. Simulation.

    .venv/bin/python studies/after_target.py [--workers 2]

About 1 min on 2 workers; run folders in ``build/studies/after_target/code-<key>`` (reused while the code is).
Results: ``studies/results/after_target.md``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpilc_core import experiments, ilc, sim  # noqa: E402
from jumpilc_core.analysis import response  # noqa: E402
from jumpilc_core.experiments import runner  # noqa: E402
from jumpilc_core.model import world  # noqa: E402
from studies import results_file  # noqa: E402

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; every tuned value is chosen by make tuning on the tuning set)."""

OUT = results_file.BUILD / "after_target"
TASKS = (("forward 20 cm", "h00_d20", 0.2, 0.0), ("forward 30 cm", "h00_d30", 0.3, 0.0),
         ("forward 80 cm", "h00_d80", 0.8, 0.0), ("forward 30 cm, 2 kg payload", "h00_d30", 0.3, 2.0))
"""(task, the lab's file, x (m), payload (kg)): the tuning set's lab references (none is a table's)."""


def _reference(out: Path, lab: str) -> Path:
    from jumpilc_core.to import mat_import

    path = out / "references" / f"lab_{lab}.npz"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        mat_import.import_reference(experiments.LAB_REFERENCES / f"jumpingFull_A1_1ms_{lab}_interp.mat", path)
    return path


def _job(args) -> dict:
    out, (task, lab, x, payload), go_on = args
    runner._job_logging()
    folder = Path(out) / f"{lab}_{payload:g}kg_{'learn' if go_on else 'hold'}"
    target = ilc.Target(x)
    plant = sim.plant_for(target, ground=world.Ground.hard(), payload_kg=payload)
    s = sim.learn(ilc.Start.from_reference(_reference(Path(out), lab)), target, folder, plant, max_trials=20,
                  stop_when_reached=False, learn_at_target=go_on, on_trial=runner._trial_line(folder.name))
    unsafe = [r["k"] for r in s["trials"] if r["bad_landing"] or r["crashed"]]
    first_stage3 = next((r["k"] for r in s["trials"] if r["stage"] == 3), None)
    first_bad = next((k for k in unsafe if first_stage3 is not None and k > first_stage3), None)
    made = [m for m in response.moves(folder) if m["stage"] == 3 and (first_bad is None or m["k"] + 1 < first_bad)]
    stage3 = {c: response.gain([m["asked"][i] for m in made], [m["answered"][i] for m in made]) if made else None
              for i, c in enumerate(response.COMPONENTS)}
    delay = {r["k"]: r.get("takeoff_delay_ms") for r in s["trials"]}
    return {"task": task, "protocol": "learning on at the target" if go_on else "holding at the target",
            "reached_at": s["reached_at_trial"], "unsafe": unsafe, "left": response.leaves(folder),
            "stage3": stage3, "stage3_updates": len(made), "first_bad": first_bad,
            "delays": [delay.get(first_stage3), delay.get((first_bad or len(s["trials"]) + 1) - 1)],
            "last": [round(s["trials"][-1][k], 1) for k in ("e_x_cm", "e_z_cm", "e_theta_deg")]}


def _gains(g: dict | None) -> str:
    return "—" if not g else ", ".join("—" if v is None else f"{v:+.2f}" for v in g.values())


def _row(r: dict) -> dict:
    g = r["left"]
    d = r["delays"]
    return {"task": r["task"], "protocol": r["protocol"], "reached at": r["reached_at"] or "not in 20",
            "left at": g["left_at"] if g else "—",
            "Stage III updates before the first unsafe trial": r["stage3_updates"],
            "their gain x, z, pitch": _gains(r["stage3"]),
            "take-off delay (ms), first Stage III trial -> before unsafe":
                "—" if None in d else f"{d[0]:+.0f} -> {d[1]:+.0f}",
            "after reaching: gain x, z, pitch": _gains(g["gain"]) if g else "—",
            "unsafe trials": len(r["unsafe"]), "last trial (cm, cm, deg)": ", ".join(f"{v:g}" for v in r["last"])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=None, help="run folders (default: build/studies/after_target/code-<key>)")
    a = ap.parse_args()
    if not experiments.LAB_REFERENCES.is_dir():
        raise SystemExit(f"{experiments.LAB_REFERENCES}: the lab's references are not here; this study needs them")
    out = a.out or OUT / f"code-{experiments.code_key()}"
    out.mkdir(parents=True, exist_ok=True)
    for _, lab, _, _ in TASKS:  # converted once, before the workers read them
        _reference(out, lab)
    rows = experiments.run_tasks(_job, [(out, t, go) for t in TASKS for go in (True, False)], a.workers)
    table = [_row(r) for r in rows]
    for r in table:
        print(r)
    results_file.write(__file__, __doc__, "The proposed ILC from the lab's flat references of the tuning set, hard "
                       "ground (and the 30 cm jump with an unknown 2 kg payload), 20 trials, the nominal URDF plant. "
                       "\"gain\": least-squares share of the learner's predicted move at N the plant gave (1: as the SRB "
                       "model predicts; < 0: against it), over the Stage III updates before the first unsafe trial, and "
                       "(a run that reached and left the target) over those from the reaching trial on. Take-off delay: "
                       "the measured take-off after the scheduled end of contact.\n\n"
                       + results_file.table(table))


if __name__ == "__main__":
    main()
