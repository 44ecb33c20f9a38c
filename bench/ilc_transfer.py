"""Trials to target from learned simple jumps, for one or more Q^u values (simulation, 3D, hard ground).

For each Q^u: learn forward 40 cm and forward 60 cm from their TO references (all three stages),
export both as skills, then learn every transfer task below from its skill (Stage III only, no new
TO). The task set is the acceptance set of issue 4 (forward 50, 60 cm and box (50, 20) cm from the
40 cm skill) and the held-out tasks the default Q^u was chosen on (forward 45 and 55 cm, box (60, 10)
cm, forward 60 cm on soft ground from the 40 cm skill; box (60, 30) and (50, 40) cm and 2 kg payload
from the 60 cm skill), plus forward 70 cm as a stress case. Runs go to ``--out`` (resumed if present).

Prints one line per run and, last, one JSON object {qu: {task: {reached_at, trials, bad_landings,
crashes, final}}}. Run from the repo root, e.g.
``.venv/bin/python bench/ilc_transfer.py --qu 3e-6 1e-5 --out build/bench_transfer``
(about 3 min per Q^u value on 2 cores).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

try:
    from jumpilc_core import ilc, sim
except ImportError:  # run from a checkout without the editable install
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from jumpilc_core import ilc, sim

REFERENCES = Path(__file__).resolve().parents[1] / "data" / "references"
SIMPLE = {"fwd40": (0.4, 0.0), "fwd60": (0.6, 0.0)}
# name: (skill, x, z, ground, payload_kg, paper's count or None)
TASKS = {
    "fwd50": ("fwd40", 0.5, 0.0, "hard", 0.0, 3),
    "fwd60": ("fwd40", 0.6, 0.0, "hard", 0.0, 7),
    "box50x20": ("fwd40", 0.5, 0.2, "hard", 0.0, 9),
    "fwd45": ("fwd40", 0.45, 0.0, "hard", 0.0, None),
    "fwd55": ("fwd40", 0.55, 0.0, "hard", 0.0, None),
    "box60x10": ("fwd40", 0.6, 0.1, "hard", 0.0, 8),
    "fwd60_soft": ("fwd40", 0.6, 0.0, "soft", 0.0, None),
    "fwd70": ("fwd40", 0.7, 0.0, "hard", 0.0, None),
    "box60x30": ("fwd60", 0.6, 0.3, "hard", 0.0, 4),
    "box50x40": ("fwd60", 0.5, 0.4, "hard", 0.0, 5),
    "payload2kg_fwd60": ("fwd60", 0.6, 0.0, "hard", 2.0, 9),
}


def _simple(args) -> str:
    qu, name, out = args
    x, z = SIMPLE[name]
    run = Path(out) / f"qu{qu:g}" / "simple" / name
    ilc.learn(ilc.Start.from_reference(REFERENCES / f"{name}.npz"), ilc.Target(x, z), run,
              ilc.plant_for(ilc.Target(x, z)), cfg=dataclasses.replace(ilc.ILCConfig(), qu=qu), max_trials=20)
    return str(ilc.export_skill(run, run.parent.parent / f"skill_{name}.npz"))


def _transfer(args) -> tuple[str, dict]:
    qu, name, out, max_trials = args
    skill, x, z, ground, payload, paper = TASKS[name]
    target = ilc.Target(x, z)
    base = Path(out) / f"qu{qu:g}"
    plant = ilc.plant_for(target, ground=sim.Ground.soft() if ground == "soft" else None, payload_kg=payload)
    cfg = dataclasses.replace(ilc.ILCConfig(stages="goal"), qu=qu)
    try:
        s = ilc.learn(ilc.Start.from_skill(base / f"skill_{skill}.npz"), target, base / "transfer" / name, plant, cfg=cfg,
                      max_trials=max_trials)
    except ilc.ILCError as exc:  # reported, not hidden: the run folder keeps the trials done so far
        return name, {"error": str(exc), "paper": paper}
    rows = s["trials"]
    last = rows[-1]
    return name, {"reached_at": s["reached_at_trial"], "trials": len(rows), "paper": paper,
                  "bad_landings": sum(r["bad_landing"] for r in rows), "crashes": sum(r["crashed"] for r in rows),
                  "final": [round(last["e_x_cm"], 2), round(last["e_z_cm"], 2), round(last["e_theta_deg"], 2)]}


def main(qus, out: str, workers: int = 2, max_trials: int = 20, tasks=None) -> dict:
    """Run the study; return {qu: {task: result}}."""
    tasks = list(tasks or TASKS)
    result = {}
    with ProcessPoolExecutor(workers) as ex:
        for qu in qus:
            list(ex.map(_simple, [(qu, n, out) for n in SIMPLE]))
            rows = dict(ex.map(_transfer, [(qu, n, out, max_trials) for n in tasks]))
            for n in tasks:
                print(f"Q^u {qu:g}  {n:18s} {json.dumps(rows[n])}", flush=True)
            result[f"{qu:g}"] = rows
    return result


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--qu", type=float, nargs="+", default=[ilc.ILCConfig().qu])
    p.add_argument("--out", default="build/bench_transfer")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--tasks", nargs="*", default=None, choices=sorted(TASKS))
    a = p.parse_args()
    print(json.dumps(main(a.qu, a.out, a.workers, tasks=a.tasks)))
