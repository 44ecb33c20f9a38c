"""Probe: does a commanded force change become a ground-force change in the plant? (ILC diagnosis)

For the forward 60 cm reference (3D plant, hard ground) and several stance-leg PD stiffnesses, add a
force step to the first trial's profile and compare, at the evaluation instant t = N:
* the actual change of (x, z, pitch) in MuJoCo,
* the SRB model's prediction from the commanded change (what the ILC assumes),
* the SRB model's prediction from the *measured* ground-force change (foot forces in the log),
and print the measured mean force change against the commanded one; then the same probe with the
joint reference following the SRB prediction (``ilc.joint_reference_change``, the learner's default).
Last line: one JSON object.
Run from the repo root: ``.venv/bin/python bench/ilc_sensitivity.py``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

try:
    from jumpilc_core import control, ilc, sim
    from jumpilc_core.model import srb
except ImportError:  # run from a checkout without the editable install
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from jumpilc_core import control, ilc, sim
    from jumpilc_core.model import srb

PROBES = (("rear z +10 N, rear-leg phase", 3, 400, 600, 10.0), ("front z +10 N, last 100 ms of all-leg", 1, 300, 400, 10.0),
          ("rear x +10 N, rear-leg phase", 2, 400, 600, 10.0))


def pair_forces(log) -> np.ndarray:
    """(N, 4) measured ground force per 2D leg (front x, front z, rear x, rear z), N."""
    f = log.foot_force
    return np.stack([f[:, 0, 0] + f[:, 1, 0], f[:, 0, 2] + f[:, 1, 2], f[:, 2, 0] + f[:, 3, 0], f[:, 2, 2] + f[:, 3, 2]], 1)


def main(stance_kp=(100.0, 20.0, 0.0)) -> dict:
    """Run the probes; return {kp: [{probe, measured_N, commanded_N, actual, srb_commanded, srb_measured}]}."""
    # the committed reference (tests check it is current); a bench never writes tracked files
    start = ilc.Start.from_reference(Path(__file__).resolve().parents[1] / "data" / "references" / "fwd60.npz")
    sched = ilc.Schedule.of(start.command)
    model = srb.SRBParams.from_robot(start.command.q_ref[0])
    plant = sim.Plant(sim.plant_for(ilc.Target(0.6)))
    u0 = start.command.u[: sched.n_c]
    out = {}
    for kp in stance_kp:
        cc = control.ControllerConfig(kp_stance=kp)
        base = sim.run_trial(plant, start.command, 1.5, cc)
        B = srb.input_matrices(base, sched.n_c, model)
        rows = []
        for name, col, t0, t1, df in PROBES:
            du = np.zeros_like(u0)
            du[t0:t1, col] = df
            log = sim.run_trial(plant, start.command.with_u(u0 + du), 1.5, cc)
            d = pair_forces(log) - pair_forces(base)
            actual = (log.body_state()[sched.n] - base.body_state()[sched.n])[:3]
            pred_cmd = srb.predict_state_change(B, du, sched.n)[-1][:3]
            pred_meas = srb.predict_state_change(B, d[: sched.n_c], sched.n)[-1][:3]
            dq = ilc.joint_reference_change(base, du, sched, model)
            fol = sim.run_trial(plant, start.command.with_u(u0 + du).with_joint_offset(dq), 1.5, cc)
            d_fol = pair_forces(fol) - pair_forces(base)
            actual_fol = (fol.body_state()[sched.n] - base.body_state()[sched.n])[:3]
            row = {"probe": name, "commanded_N": df, "measured_N": round(float(d[t0:t1, col].mean()), 2),
                   "measured_followed_N": round(float(d_fol[t0:t1, col].mean()), 2),
                   "actual_followed": np.round(actual_fol, 4).tolist(),
                   "actual": np.round(actual, 4).tolist(), "srb_commanded": np.round(pred_cmd, 4).tolist(),
                   "srb_measured": np.round(pred_meas, 4).tolist()}
            print(f"stance Kp {kp:5.1f}  {name:38s} force change measured {row['measured_N']:+6.2f} N "
                  f"(commanded {df:+.0f})  d(x, z, pitch) actual {row['actual']}  SRB(commanded) "
                  f"{row['srb_commanded']}  SRB(measured) {row['srb_measured']}  | reference following: force "
                  f"{row['measured_followed_N']:+6.2f} N, d(x, z, pitch) {row['actual_followed']}")
            rows.append(row)
        out[str(kp)] = rows
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
