"""Probe: does a commanded force change become a ground-force change in the plant? (ILC diagnosis)

For the forward 60 cm reference (3D plant, hard ground), add a force step to the first trial's profile
(:data:`PROBES`) and compare, at the evaluation instant t = N:
* the actual change of (x, z, pitch) in MuJoCo,
* the SRB model's prediction from the commanded change (what the ILC assumes),
* the SRB model's prediction from the *measured* ground-force change (foot forces in the log),
and the measured mean force change against the commanded one; then the same probe with the
joint reference following the SRB prediction (``ilc.joint_reference_change``, the learner's default).
The joint PD gain is the controller's (``ControllerConfig.kp``, the paper's Kp = 100 N*m/rad);
``--kp K1,K2`` repeats the probes with other gains for the whole trial. Simulation; a few seconds per gain.
Results: ``studies/results/ilc_sensitivity.md``.

    .venv/bin/python studies/ilc_sensitivity.py [--kp 100]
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
from jumpilc_core.model import srb  # noqa: E402
from studies import results_file  # noqa: E402

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; every tuned value is chosen by make tuning on the tuning set)."""

PROBES = (("rear z +10 N, rear-leg phase", 3, 400, 600, 10.0), ("front z +10 N, last 100 ms of all-leg", 1, 300, 400, 10.0),
          ("rear x +10 N, rear-leg phase", 2, 400, 600, 10.0))
"""(label, column of u: front x, front z, rear x, rear z; first and last ms; force step, N)."""


def pair_forces(log) -> np.ndarray:
    """(N, 4) measured ground force per 2D leg (front x, front z, rear x, rear z), N."""
    f = log.foot_force
    return np.stack([f[:, 0, 0] + f[:, 1, 0], f[:, 0, 2] + f[:, 1, 2], f[:, 2, 0] + f[:, 3, 0], f[:, 2, 2] + f[:, 3, 2]], 1)


def probe(kps=(control.ControllerConfig().kp,)) -> dict:
    """Run the probes; return {kp: [{probe, commanded_N, measured_N, actual, srb_commanded, srb_measured, ...}]}."""
    start = ilc.Start.from_reference(experiments.REFERENCES / "fwd60.npz")  # the committed reference
    sched = ilc.Schedule.of(start.command)
    model = srb.SRBParams.from_robot(start.command.q_ref[0])
    plant = sim.Plant(sim.plant_for(ilc.Target(0.6)))
    u0 = start.command.u[: sched.n_c]
    out = {}
    for kp in kps:
        cc = dataclasses.replace(control.ControllerConfig(), kp=kp)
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
            print(f"Kp {kp:5.1f}  {name:38s} force change measured {row['measured_N']:+6.2f} N "
                  f"(commanded {df:+.0f})  d(x, z, pitch) actual {row['actual']}  SRB(commanded) "
                  f"{row['srb_commanded']}  SRB(measured) {row['srb_measured']}  | reference following: force "
                  f"{row['measured_followed_N']:+6.2f} N, d(x, z, pitch) {row['actual_followed']}", flush=True)
            rows.append(row)
        out[str(kp)] = rows
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kp", default=str(control.ControllerConfig().kp),
                    help="joint PD gains (N*m/rad) for the whole trial, comma-separated (default: the controller's)")
    a = ap.parse_args()
    out = probe(tuple(float(k) for k in a.kp.split(",")))
    cm_deg = np.array([100.0, 100.0, np.rad2deg(1.0)])

    def move(v) -> tuple:
        return tuple(round(float(x), 2) for x in np.asarray(v) * cm_deg)

    rows = [{"Kp (N*m/rad)": kp, "probe": r["probe"], "commanded (N)": r["commanded_N"], "measured (N)": r["measured_N"],
             "actual d(x, z, pitch) at N": move(r["actual"]), "SRB from commanded": move(r["srb_commanded"]),
             "SRB from measured": move(r["srb_measured"]), "measured, reference following (N)": r["measured_followed_N"],
             "actual, reference following": move(r["actual_followed"])}
            for kp, rs in out.items() for r in rs]
    results_file.write(__file__, __doc__, "Forward 60 cm, trial 1 of its TO reference, nominal plant, hard ground. "
                       "Force changes: mean over the probe's window; body changes at N in (cm, cm, deg).\n\n"
                       + results_file.table(rows) + "\n\nRaw (m, m, rad):\n\n" + results_file.json_block(out))


if __name__ == "__main__":
    main()
