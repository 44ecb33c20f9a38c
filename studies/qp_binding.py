"""Which of the learner's constraints holds an update back? One update re-solved without each family.

Rebuilds the update after trial K of a run folder from the folder's own files (trial K's log and command,
the update report's step scale and asked final error, the run's ILC settings) and solves it again as the
learner did, then with one family of constraints dropped or widened at a time: the stance trust region,
the leg reach and knee clearance rows, the motors' torque and voltage limits at 1.5x, all three, and Q^u
at a hundredth. Prints, per variant, the QP's predicted change of (x, z, pitch) at N and the rows at their
bound (``active_rows`` of the update report, :meth:`jumpilc_core.ilc.QPProblem.active_rows`),
next to what the update asked for. A variant that gives what was asked names the family that holds the
learner's model back; nothing here changes a run.

RUN_FOLDER is any learning run's folder (simulated, surrogate or hardware: ``config.json``, ``updates.json`` and
trial K's log and command); a folder made before a learner switch was removed is refused by
:meth:`jumpilc_core.ilc.ILCConfig.from_dict` if the switch was on. Seconds. Results: ``studies/results/qp_binding.md``
(the last folder and K it was run on).

    .venv/bin/python studies/qp_binding.py RUN_FOLDER K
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

from jumpilc_core import ilc  # noqa: E402
from jumpilc_core.ilc import ILCConfig, Schedule  # noqa: E402
from jumpilc_core.io import trial_log  # noqa: E402
from jumpilc_core.model import robot, srb  # noqa: E402
from studies import results_file  # noqa: E402

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; every tuned value is chosen by make tuning on the tuning set)."""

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
    asked_txt = "(the errors)" if asked is None else str(tuple(float(v) for v in np.round(asked * CM_DEG, 2)))
    print(f"{a.run} after trial {a.k}: asked at N", asked_txt)
    rows = []
    for name, (c, params) in variants(cfg).items():
        try:
            _, r = ilc.ilc_update(log, u, body, sched, cfg.stage(a.k), c, model, params,
                                  step_scale=np.asarray(rep["step_scale"]), final_error=asked)
        except ilc.ILCError as exc:
            print(f"  {name:24s} failed: {exc}")
            rows.append({"variant": name, "predicted change at N (cm, cm, deg)": f"failed: {exc}", "rows at their bound": ""})
            continue
        change = np.round(np.array(r["predicted_final_change"][:3]) * CM_DEG, 2)
        print(f"  {name:24s} predicted change at N (cm, cm, deg) {change}; rows at their bound {r['active_rows']}")
        rows.append({"variant": name, "predicted change at N (cm, cm, deg)": str(tuple(float(v) for v in change)),
                     "rows at their bound": ", ".join(f"{k} {v}" for k, v in r["active_rows"].items())
                     if isinstance(r["active_rows"], dict) else str(r["active_rows"])})
    t = config["target"]
    results_file.write(__file__, __doc__, f"Run folder `{a.run}` (target {t}, start {config['start'].get('kind')}), the "
                       f"update after trial {a.k} (stage {cfg.stage(a.k)}). Asked at N (cm, cm, deg): {asked_txt}.\n\n"
                       + results_file.table(rows), source=results_file.run_source(a.run))

if __name__ == "__main__":
    main()
