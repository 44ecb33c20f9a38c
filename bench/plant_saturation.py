"""Where the motors clip in a learning run: the fraction of each stance phase with a motor's command above what it gave.

Issue 15: on the ``paper`` surrogate the boxes end with z at N 3-8 cm low, and a step from the
surrogate-learned 40 cm jump overshoots (forward 50 cm: the pitch moved 3x the SRB model's prediction
at the first update). This script reads run folders' trial logs (what the learner sees: the commanded
torque and the drivers' torque estimate, :func:`jumpilc_core.ilc.constraints.clipped_motors`) and
prints, for trial 1 and the run's last trial, per stance phase (all-leg, rear-only) and joint kind,
the fraction of the phase's instants where that motor clipped (both sides of the robot counted) and
the mean |commanded - given| torque there. A force change the QP asks at a clipped instant does not
reach the robot unless it exceeds that excess, so the SRB model's prediction of the step is off by
what the step asks there.

    .venv/bin/python bench/plant_saturation.py RUN_FOLDER [RUN_FOLDER ...]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from jumpilc_core import trial
from jumpilc_core.ilc import Schedule, constraints
from jumpilc_core.ilc.runfolder import load_command, trial_path

KINDS = {"front thigh": (1, 4), "front calf": (2, 5), "rear thigh": (7, 10), "rear calf": (8, 11)}
"""Joint kind -> its two motors (left and right), :data:`jumpilc_core.robot.JOINT_NAMES` order."""


def census(log: trial.TrialLog, sched: Schedule) -> dict[str, tuple[float, float]]:
    """Per "phase kind": (fraction of the phase's motor-instants clipped, mean excess there, N*m)."""
    clipped = constraints.clipped_motors(log, sched.n_c)
    excess = np.abs(np.asarray(log.tau_cmd[: sched.n_c]) - np.asarray(log.tau_applied[: sched.n_c]))
    out = {}
    for phase, rows, legs in (("all-leg", slice(0, sched.n_dc), ("front", "rear")),
                              ("rear-only", slice(sched.n_dc, sched.n_c), ("rear",))):
        for kind, motors in KINDS.items():
            if kind.split()[0] not in legs:
                continue
            c, e = clipped[rows][:, motors] != 0, excess[rows][:, motors]
            out[f"{phase} {kind}"] = (float(c.mean()), float(e[c].mean()) if c.any() else 0.0)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    args = ap.parse_args()
    for run in map(Path, args.runs):
        sched = Schedule.of(load_command(run, 1))
        last = len(json.loads((run / "summary.json").read_text())["trials"])
        print(f"{run}")
        for k in sorted({1, last}):
            cells = census(trial.TrialLog.load(trial_path(run, k)), sched)
            print(f"  trial {k:2d}: " + "; ".join(f"{name} {100 * f:.0f} % ({e:.1f} N*m)"
                                                  for name, (f, e) in cells.items()))


if __name__ == "__main__":
    main()
