"""Which of the learner's constraints holds an update back? One update re-solved without each family.

Rebuilds the update after trial K of a run folder from the folder's own files (trial K's log and command,
the update report's step scale and asked final error, the run's ILC settings) and solves it again as the
learner did, then with one family of constraints dropped or widened at a time: the stance trust region,
the leg reach and knee clearance rows, the motors' torque and voltage limits at 1.5x, all three, and Q^u
at a hundredth. Prints, per variant, the QP's predicted change of (x, z, pitch) at N and the rows at their
bound (``active_rows`` of the update report, :meth:`jumpilc_core.ilc.QPProblem.active_rows`),
next to what the update asked for. A variant that gives what was asked names the family that holds the
learner's model back; nothing here changes a run.

What it showed (2026-12-20, the learner of stop 31; the ``paper`` surrogate's box (60, 10) cm from scratch,
Table II, the update after trial 19, where the run creeps at (-1.7, -3.0, 0.0) cm, cm, deg): asked
(+1.4, +3.7, -0.2), as run the QP predicts (-0.2, +0.2, -0.8) with 168 rows of the rear calves at their
torque/voltage bound, one leg-reach row (the rear leg at the last stance instant: fully extended at lift-off)
and one knee-clearance row (a front knee at t = 341 ms, the deepest crouch); without the stance trust region
+1.0 cm of z; without the reach and knee rows +3.2 cm of z (and x +0.6 cm); with 1.5x the torque and voltage
limits +0.7 cm; all three +3.3 cm; Q^u / 100 +1.9 cm. So the learned jump already uses the legs' whole stroke
(crouch to the knee limit, push to full extension) with the rear calves at their limit: more height needs a
jump of another shape, which a local step from this one does not reach.

    .venv/bin/python bench/qp_binding.py RUN_FOLDER K
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import numpy as np

from jumpilc_core import ilc
from jumpilc_core.io import trial_log
from jumpilc_core.model import robot, srb
from jumpilc_core.ilc import ILCConfig, Schedule

CM_DEG = np.array([100.0, 100.0, np.degrees(1.0)])


def variants(cfg: ILCConfig) -> dict[str, tuple[ILCConfig, robot.RobotParams | None]]:
    """Name -> (the learner's settings, the model's robot parameters or None for the run's)."""
    base = robot.RobotParams.default()
    strong = base.replace(torque_limit=tuple(1.5 * t for t in base.torque_limit), battery_voltage=1.5 * base.battery_voltage)
    free = dataclasses.replace(cfg, reach_margin=None, knee_margin=None)
    return {"as run": (cfg, None), "no stance trust": (dataclasses.replace(cfg, stance_trust=0.0), None),
            "no reach or knee rows": (free, None), "torque and voltage x1.5": (cfg, strong),
            "all three": (dataclasses.replace(free, stance_trust=0.0), strong),
            "Q^u / 100": (dataclasses.replace(cfg, qu=cfg.qu / 100), None)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("k", type=int)
    a = ap.parse_args()
    config = json.loads((a.run / "config.json").read_text())
    cfg, start, target = ILCConfig.from_dict(config["ilc"]), ilc.Start.from_run(a.run), ilc.Target(**config["target"])
    cmd, log = ilc.load_command(a.run, a.k), trial_log.TrialLog.load(a.run / "trials" / f"trial_{a.k:03d}.npz")
    sched = Schedule.of(cmd)
    body = start.target_state(target, cfg.target_velocity_shift)
    model = srb.SRBParams.from_robot(start.command.q_ref[0], start.robot_params.nominal())
    rep = json.loads((a.run / "updates.json").read_text())[str(a.k)]
    asked = np.asarray(rep["asked_final_error"]) if "asked_final_error" in rep else None
    u = np.asarray(cmd.u)[: sched.n_c]
    print(f"{a.run} after trial {a.k}: asked at N", "(the errors)" if asked is None else np.round(asked * CM_DEG, 2))
    for name, (c, params) in variants(cfg).items():
        try:
            _, r = ilc.ilc_update(log, u, body, sched, cfg.stage(a.k), c, model, params,
                                  step_scale=np.asarray(rep["step_scale"]), final_error=asked)
        except ilc.ILCError as exc:
            print(f"  {name:24s} failed: {exc}")
            continue
        print(f"  {name:24s} predicted change at N (cm, cm, deg) {np.round(np.array(r['predicted_final_change'][:3]) * CM_DEG, 2)};"
              f" rows at their bound {r['active_rows']}")


if __name__ == "__main__":
    main()
