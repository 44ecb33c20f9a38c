"""Why a tall box from a simple jump creeps up by a few mm a trial: the rear calves at their back-EMF limit.

Learns a box target from a learned simple jump (Stage III, nominal plant, simulation) and, for every
trial, reruns its command and prints: the errors at N; the vertical impulse the feet measured and the
one the force profile commanded in three windows of the stance (all-leg 0-400 ms, early and late
rear-leg stance 400-500 and 500-600 ms); the update's predicted z change at N; and at 540 / 560 /
580 ms the rear calf's speed, commanded torque (PD plus feed-forward) and applied torque (after the
motor model's torque and battery band).

What it showed (2026-12-18, sixth session; box (45, 40) cm from the learned forward 60 cm jump, a task of
neither the tuning set nor the tables, 10 trials, 40 s):

* e_z -5.6 -> -3.1 cm over trials 2-10, about 0.3 cm a trial, while each update predicts +2 to +6 cm;
* the commanded vertical impulse of the late rear stance (500-600 ms) grows 22.4 -> 27.8 N*s, the
  measured one stays at 20.6-22.5 N*s; in the all-leg stance the commanded 62.1 -> 64.2 N*s arrives
  (measured 60.5 -> 62.2);
* the rear calf is at its limits through the last 60 ms of the push: at 540 ms the command grows 29 -> 38
  N*m against the 33.5 N*m torque limit; at 560 ms (12 rad/s) it grows 25 -> 34 N*m and 26-28 N*m are
  applied; at 580 ms the calf turns at 16-19 rad/s, where the battery band leaves (V - sigma qd) / rho =
  (21.5 - 1.003 * 18.8) / 0.347 = 7.7 N*m, and while the command grows 18 -> 25 N*m the applied torque
  falls 16 -> 8 N*m (trials 1-10): each trial's extra late force makes the calf faster and so weaker;
* the feedback-headroom variants, a looser or tighter stance trust and a freeze of the force where
  trial k's motor clipped (``bench/patches/issue15_saturation_freeze.diff``, on fd6ca4f; the freeze
  pushes the force into the all-leg stance and trial 7 crashes) do not make it faster.

* the battery band at the joint speeds the update itself predicts (rows sgn (T du + sigma/rho dqd) <= band -
  sgn ff_k, dqd from the predicted body velocity change through the stance leg's Jacobian with the foot
  held, added to the band rows where the band binds; ``bench/patches/issue15_predicted_speed_band.diff``
  on 5e3136e, ``JUMPILC_SPEED_BAND=1``) is worse: the QP then asks for less height (predicted dz -5.7 to
  +1.3 cm) and the run stalls at e_z -8 to -11 cm.

The QP's band is linearised at trial k's joint speeds, and the SRB model has no stroke or power limit:
more height at the same contact schedule needs a longer or lower push, not more force at the end.

2026-12-18, seventh session:

* with the plant's battery band lifted (``--battery-v 99``, the plant only: the TO, the controller and the
  learner keep 21.5 V) the same run (skill transfer, Q^u 1e-7, reach margin 3 mm: that session's values)
  reaches box (45, 40) cm at trial 4 (e_z -3.0, -5.6, -2.7, -1.4 cm); a 1.5 x torque limit
  (``--torque-scale 1.5``) does not help (e_z -2.4 cm after 12 trials). The creep is the back-EMF band;
* so the tuning set chose another transfer (``ILCConfig.transfer = "correction"``,
  ``jumpilc_core.ilc.transfer``): the skill's learned correction on the box's own TO reference, which plans
  the push within the motor model. This script keeps the skill's own command (``--transfer skill``) to show
  the creep; with ``--transfer correction`` on this task trial 1 runs into the box (e_x -108 cm), as the box's
  TO reference itself does from scratch (trial 1 e_x -69 cm): a box front 21 cm ahead of the rear feet and
  40 cm high is no jump the TO plans well.

    .venv/bin/python bench/power_limit.py [--skill fwd60] [--x 0.45] [--z 0.40] [--trials 10] [--out DIR]
        [--transfer skill|correction] [--qu 1e-7] [--reach-margin 0.003] [--battery-v V] [--torque-scale S]
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from jumpilc_core import experiments, ilc, sim
from jumpilc_core.model import robot

WINDOWS_MS = ((0, 400), (400, 500), (500, 600))
PROBES_MS = (540, 560, 580)
REAR_CALF = 8  # motor index of the rear-right calf (robot.JOINT_NAMES order)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skill", default="fwd60")
    ap.add_argument("--x", type=float, default=0.45)
    ap.add_argument("--z", type=float, default=0.40)
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--transfer", choices=("skill", "correction"), default="skill")
    ap.add_argument("--qu", type=float, default=1e-7, help="Q^u (default: the sixth session's choice)")
    ap.add_argument("--reach-margin", type=float, default=0.003, help="m (default: the sixth session's choice)")
    ap.add_argument("--battery-v", type=float, default=None, help="the plant's battery voltage (V; plant only)")
    ap.add_argument("--torque-scale", type=float, default=None, help="the plant's motor torque scale (plant only)")
    a = ap.parse_args()
    tag = f"{a.skill}_{a.x:g}_{a.z:g}_{a.transfer}_qu{a.qu:g}_r{a.reach_margin:g}_v{a.battery_v}_s{a.torque_scale}"
    out = a.out or Path("build/bench/power_limit") / f"code-{experiments.code_key()}" / tag
    target = ilc.Target(a.x, a.z)
    plant_cfg = sim.plant_for(target)
    plant_cfg = dataclasses.replace(plant_cfg, **{k: v for k, v in (("battery_voltage", a.battery_v),
                                                                    ("motor_torque_scale", a.torque_scale)) if v})
    cfg = ilc.ILCConfig(stages="goal", transfer=a.transfer, qu=a.qu, reach_margin=a.reach_margin)
    s = sim.learn(ilc.Start.from_skill(experiments.cached_skill(a.skill)), target, out, plant_cfg, cfg,
                  max_trials=a.trials)
    reports = ilc.load_reports(out)
    plant = sim.Plant(plant_cfg)
    p = robot.RobotParams.default()
    print(f"{a.skill} -> box ({100 * a.x:g}, {100 * a.z:g}) cm; calf band at 580 ms = (V - sigma qd) / rho, "
          f"V = {p.battery_voltage:g} V, sigma = {p.sigma_kind[2]:.3f}, rho = {p.rho_kind[2]:.3f}")
    for r in s["trials"]:
        k = r["k"]
        cmd = ilc.load_command(out, k)
        log = sim.run_trial(plant, cmd, 1.5)
        fz = log.foot_force[:, :, 2].sum(axis=1)
        meas = [fz[i:j].sum() * 1e-3 for i, j in WINDOWS_MS]
        comm = [(cmd.u[i:j, 1] + cmd.u[i:j, 3]).sum() * 1e-3 for i, j in WINDOWS_MS]
        pred = reports.get(str(k), {}).get("predicted_final_change")
        probe = " ".join(f"{t}ms: {log.qd[t, REAR_CALF]:4.1f} rad/s {log.tau_cmd[t, REAR_CALF]:5.1f}/"
                         f"{log.tau_applied[t, REAR_CALF]:5.1f} N*m" for t in PROBES_MS)
        print(f"trial {k:2d} e ({r['e_x_cm']:+5.1f}, {r['e_z_cm']:+5.1f}, {r['e_theta_deg']:+5.1f})  impulse z "
              f"measured {np.round(meas, 1)} commanded {np.round(comm, 1)} N*s  predicted dz "
              f"{'-' if pred is None else f'{100 * pred[1]:+.1f} cm'}  rear calf (speed, cmd/applied) {probe}")


if __name__ == "__main__":
    main()
