"""Which input directions the learner's SRB model gets right: probe a trial's command on the plant, per leg and phase.

The learner's step is a force change Delta_u with the joint-reference change that follows it
(``ilc.joint_reference_change``). Here each probe is one such step along one direction -- a 2D leg's
normal or tangential force, +A N over one phase (all-leg stance 0..N_dc, rear-only stance N_dc..N_c)
-- added to trial k's command of a learning run, run on the plant, and compared at N (the learner's
errors, :func:`jumpilc_core.ilc.learning_errors`) with the SRB model's prediction; also the force
change alone, without the reference change. Run: forward 55 cm from the learned 40 cm jump (a
tuning task), trial k = 3, on the nominal plant and on the ``paper`` surrogate's plant (simulation
state, no MoCap).

What it showed (2026-12-18, 1 N; change at N as (x cm, z cm, pitch deg); 5 s), measured against the SRB model:

* nominal plant: front f_z in all-leg stance (-0.6, +3.2, -12.8) against (0, +2.3, -11.4) -- right;
  rear f_x in rear-only stance (+0.8, -0.1, -5.6) against (+0.7, 0, -4.7) -- right; f_x of either leg
  in all-leg stance (+5.5, -4.3, -4.6) against (+2.3, 0, -9.4) -- x twice, an unpredicted z, half the
  pitch; **rear f_z in all-leg stance (-0.8, +2.6, -3.7) against (0, +2.3, +7.9): the pitch has the
  wrong sign**; rear f_z in rear-only stance (+0.1, +0.7, +1.0) against (0, +0.7, +2.4).
* ``paper`` surrogate: front f_z in all-leg stance (+0.6, +1.4, -10.8) against (0, +2.3, -11.6) --
  right; rear f_x in rear-only stance half the model's pitch (-2.3 against -4.6); **rear f_z in all-leg
  stance (-3.2, -0.8, +0.8) against (0, +2.3, +7.6): z of the wrong sign and a tenth of the pitch**;
  rear f_z in rear-only stance (-0.2, +0.1, +0.6) against (0, +0.7, +2.2).
* The forces alone move almost nothing but the rear f_x in rear-only stance (nominal -4.1 deg): the
  joint PD pins the stance kinematics (bench/ilc_sensitivity.py), the reference change is the input
  that acts. In all-leg stance the body follows the predicted motion instant by instant (checked up
  to the front lift-off); the differences arise in the rear-only stance that follows.

* The rear legs' force along foot -> CoM, which the model says turns nothing: nominal rear-only stance
  (+0.6, +0.6, -3.1) against (+0.3, +0.7, 0) -- an unpredicted pitch; on the surrogate (0.0, 0.0, +0.1)
  against (+0.3, +0.7, 0): **in the rear-only stance the surrogate's rear legs have no authority left**.
  Its rear calf at 550 / 590 ms is commanded 35.2 / 58.4 N*m and gives 21.4 / 16.5 (motor limit 85 %,
  the battery at 19.5 V, the back-EMF at 7-12 rad/s), where the model's band (33.5 N*m, 21.5 V) still
  has room; the nominal plant's calf is never clipped there. (These are the plant's joint torques, after
  the gear losses; since 2026-12-18 the surrogate's robot log reports the drivers' current-based estimate
  instead, as an A1 does, ``hardware.motor_torque_estimate``.)

* ``--sources gear_efficiency,latency_s`` (the model with one source alone): with the gear losses the f_x
  of either leg in all-leg stance turns the pitch the wrong way (+3.6 against -9.4) and the rear f_x in
  rear-only stance loses its pitch (+0.7 against -4.7); with the 3 ms latency the f_x in all-leg stance
  gives +7.9 / +8.8 against -9.4 and the rear f_z in rear-only stance -2.7 against +2.6. (That was with
  the plant delaying the PD's feedback too. Since the drivers close the PD on the present joint state,
  :mod:`jumpilc_core.sim`, rerun 2026-12-18: the latency's f_x in all-leg stance gives -0.7 / +1.1
  against -9.4 and its rear f_z in rear-only stance +2.9 against +2.4; the gear losses' rows are as
  above to within 0.1; on the full surrogate the rear calf at 550 / 590 ms is commanded 38.1 / 62.8 N*m
  and gives 21.4 / 17.4.)

The rear normal force in all-leg stance is the model's cheapest pitch lever, and a pitch correction
spent there is lost or reversed: the "pitch answering against the model" of the surrogate runs.

    .venv/bin/python bench/srb_directions.py [--amplitude 1.0] [--trial 3] [--sources gear_efficiency,latency_s]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import tempfile
from pathlib import Path

import numpy as np

from jumpilc_core import experiments, ilc, sim
from jumpilc_core.io import trial_log
from jumpilc_core.model import srb
from jumpilc_core.sim import surrogate

TASK = (0.55, 0.0)  # forward 55 cm, a tuning-set target (jumpilc_core.experiments.tuning_set.TUNING_TASKS)
DIRECTIONS = (("front f_z, all-leg stance", 1, "all"), ("front f_x, all-leg stance", 0, "all"),
              ("rear f_z, all-leg stance", 3, "all"), ("rear f_x, all-leg stance", 2, "all"),
              ("rear f_z, rear-only stance", 3, "rear"), ("rear f_x, rear-only stance", 2, "rear"),
              ("rear, through the CoM, all-leg stance", "com", "all"),
              ("rear, through the CoM, rear-only stance", "com", "rear"))
"""(label, column of u: front x, front z, rear x, rear z, or "com": the rear legs' force along foot -> CoM,
which the SRB model says turns nothing; phase)."""
SCALE = np.array([100.0, 100.0, np.rad2deg(1.0)])


def probe(run: Path, k: int, plant: sim.Plant, target: ilc.Target, amplitude: float) -> list[dict]:
    """Measured and predicted change at N of each direction's step added to trial k's command of ``run``."""
    start = ilc.Start.from_skill(experiments.cached_skill("fwd40"))
    body = start.target_state(target)
    cmd = ilc.load_command(run, k)
    log = trial_log.TrialLog.load(ilc.trial_path(run, k))
    sched = ilc.Schedule.of(cmd)
    n, n_c = sched.n, sched.n_c
    model = srb.SRBParams.from_robot(cmd.q_ref[0])
    B = srb.input_matrices(log, n_c, model, sched.dt)
    u = np.asarray(cmd.u)

    def at_n(c) -> np.ndarray:
        return -ilc.learning_errors(sim.run_trial(plant, c, 1.1), body, n)[n, :3] * SCALE

    base = at_n(cmd)
    rows = []
    for label, col, phase in DIRECTIONS:
        du = np.zeros((n_c, 4))
        when = slice(0, sched.n_dc) if phase == "all" else slice(sched.n_dc, n_c)
        if col == "com":
            r = np.stack([log.x[:n_c], log.z[:n_c]], axis=1) - srb.foot_positions(log)[:n_c, 1]
            du[when, 2:] = amplitude * (r / np.linalg.norm(r, axis=1, keepdims=True))[when]
        else:
            du[when, col] = amplitude
        du *= sched.stance_mask()
        forces = cmd.with_u(np.r_[u[:n_c] + du, u[n_c:]])
        step = forces.with_joint_offset(ilc.joint_reference_change(log, du, sched, model))
        rows.append({"direction": label, "predicted": (srb.predict_state_change(B, du, n, sched.dt)[n, :3] * SCALE).tolist(),
                     "measured": (at_n(step) - base).tolist(), "forces_only": (at_n(forces) - base).tolist()})
    return rows


def rear_calf_torques(run: Path, k: int) -> list[tuple[int, float, float]]:
    """Trial k's rear-right calf torque, (ms, commanded N*m, applied N*m), at a few stance instants."""
    log = trial_log.TrialLog.load(ilc.trial_path(run, k))
    return [(t, float(log.tau_cmd[t, 8]), float(log.tau_applied[t, 8])) for t in (100, 300, 450, 550, 590)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--amplitude", type=float, default=1.0, help="N per 2D leg over the phase")
    ap.add_argument("--trial", type=int, default=3)
    ap.add_argument("--sources", default="",
                    help="comma-separated paper-level sources: also probe the model with each one alone (e.g. gear_efficiency)")
    a = ap.parse_args()
    target = ilc.Target(*TASK)
    ideal, paper = surrogate.level("ideal"), surrogate.level("paper")
    plants = [("nominal", sim.plant_for(target)), ("paper surrogate", paper.plant_config(target))]
    plants += [(f"model + {k}", dataclasses.replace(ideal, **{k: getattr(paper, k)}).plant_config(target))
               for k in filter(None, a.sources.split(","))]
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, pc in plants:
            run = Path(tmp) / name.replace(" ", "_").replace("+", "plus")
            sim.learn(ilc.Start.from_skill(experiments.cached_skill("fwd40")), target, run, pc,
                      ilc.ILCConfig(stages="goal"), max_trials=a.trial)
            out[name] = probe(run, a.trial, sim.Plant(pc), target, a.amplitude)
            print(f"{name} (trial {a.trial}, +{a.amplitude:g} N; change at N in cm, cm, deg)")
            for r in out[name]:
                f = lambda v: "(" + ", ".join(f"{x:+6.2f}" for x in v) + ")"  # noqa: E731
                print(f"  {r['direction']:40s} measured {f(r['measured'])}  SRB {f(r['predicted'])}  forces only {f(r['forces_only'])}")
            calf = rear_calf_torques(run, a.trial)
            print("  rear calf torque, commanded / applied (N*m): " + ", ".join(f"{t} ms {c:.1f} / {p:.1f}" for t, c, p in calf))
            out[name + " rear calf"] = calf
    print(json.dumps(out))


if __name__ == "__main__":
    main()
