"""How the Go1/Go2's nominal crouch was chosen (issue 17): a tuning task, not a reported one (simulation).

Tuning task: the Go2's forward 45 cm from its TO reference (all three stages, nominal plant, hard
ground, 20 trials); notebook 08 reports forward 40, 50, 60 cm and box (50, 20) cm, so 45 cm is disjoint
from it. Candidates (everything else as in the code: the A1's learner settings and controller gains):

* ``a1``: the A1's crouch and pre-landing heights, 0.20 m and 0.26 m;
* ``land_stiff``: the same with stiffer landing gains (Kp 200, Kd 8 instead of 100, 5);
* ``land_high``: a higher landing, 0.30 m;
* ``scaled``: the A1's heights scaled by the leg length (thigh + calf 0.426 m / 0.400 m): 0.213 m, 0.277 m.

Per candidate: the trial that reached the target, the bad landings and crash trials in 20, and trial 1's e_theta.
The rule chosen from this ("the A1's heights scaled by the leg length") is in ``resources/go1.json`` and
``go2.json`` (``crouch_height``, ``landing_height``); the Go1 takes the same rule untuned. Simulation; about 20 s
of CPU. Results: ``studies/results/robot_crouch.md``; run folders and references in ``--out``.

    .venv/bin/python studies/robot_crouch.py [--out DIR] [--robot go2]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpilc_core import control, experiments, ilc, sim, to  # noqa: E402
from jumpilc_core.model import legs, robot  # noqa: E402
from studies import results_file  # noqa: E402

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; every tuned value is chosen by make tuning on the tuning set)."""

TASK_X = 0.45
A1_HEIGHTS = (0.20, 0.26)


def candidates(p: robot.RobotParams) -> dict:
    """name -> (TO crouch height, landing height, controller config)."""
    g = legs.leg_geometry(p)
    scale = (g.thigh_length + g.calf_length) / 0.400
    cc = control.ControllerConfig()
    return {"a1": (*A1_HEIGHTS, cc),
            "land_stiff": (*A1_HEIGHTS, dataclasses.replace(cc, kp_land=200.0, kd_land=8.0)),
            "land_high": (A1_HEIGHTS[0], 0.30, cc),
            "scaled": (round(A1_HEIGHTS[0] * scale, 3), round(A1_HEIGHTS[1] * scale, 3), cc)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None, help="run folders (default: build/studies/robot_crouch/code-<key>)")
    ap.add_argument("--robot", default="go2", choices=robot.ROBOTS)
    a = ap.parse_args()
    out = a.out or results_file.BUILD / "robot_crouch" / f"code-{experiments.code_key()}"
    p = robot.RobotParams.load(a.robot)
    rows = []
    for name, (crouch, land, cc) in candidates(p).items():
        cfg = to.TOConfig(start_height=crouch, landing_height=land)
        ref_path = out / f"{a.robot}_fwd45_{name}.npz"
        ref_path.parent.mkdir(parents=True, exist_ok=True)
        to.reference(TASK_X, 0.0, out=ref_path, config=cfg, params=p)
        target = ilc.Target(TASK_X)
        s = sim.learn(ilc.Start.from_reference(ref_path, robot_name=a.robot), target, out / name,
                      sim.plant_for(target, params=p), controller_config=cc, max_trials=20)
        t = s["trials"]
        rows.append({"candidate": name, "crouch_m": crouch, "landing_m": land, "reached_at": s["reached_at_trial"],
                     "bad_landings": sum(r["bad_landing"] for r in t), "crash_trials": sum(r["crashed"] for r in t),
                     "trial1_e_theta_deg": t[0]["e_theta_deg"]})
        print(json.dumps(rows[-1]))
    (out / "rows.json").write_text(json.dumps(rows, indent=1))
    results_file.write(__file__, __doc__, f"The {a.robot}'s forward {100 * TASK_X:g} cm from its TO reference, all three "
                       "stages, nominal plant, hard ground, up to 20 trials (\"-\": not reached).\n\n"
                       + results_file.table(rows))


if __name__ == "__main__":
    main()
