"""Why a tall box from a simple jump creeps up by a few mm a trial: the rear calves at their back-EMF limit.

Learns a box target from a learned simple jump (Stage III, nominal plant, simulation) and, for every
trial, reruns its command and prints: the errors at N; the vertical impulse the feet measured and the
one the force profile commanded in three windows of the stance (all-leg 0-400 ms, early and late
rear-leg stance 400-500 and 500-600 ms); the update's predicted z change at N; and at 540 / 560 /
580 ms the rear calf's speed, commanded torque (PD plus feed-forward) and applied torque (after the
motor model's torque and battery band).

The defaults are box (45, 40) cm from the learned forward 60 cm jump (a task of neither the tuning set nor the
tables), 10 trials, with the skill's own command as the transfer (``--transfer skill``, the sixth session's learner:
``--qu``, ``--reach-margin``); ``--transfer correction`` is the code's transfer. ``--battery-v`` and
``--torque-scale`` change the plant only (the TO, the controller and the learner keep the model's): a lifted
battery band or a stronger motor says which limit the creep is. Simulation; about 10 s of CPU for 10 trials (plus
learning the skill once if it is not cached; the run folder is kept in ``--out`` and reused while the code is).
Results: ``studies/results/power_limit.md``.

    .venv/bin/python studies/power_limit.py [--skill fwd60] [--x 0.45] [--z 0.40] [--trials 10] [--out DIR]
        [--transfer skill|correction] [--qu 1e-7] [--reach-margin 0.003] [--battery-v V] [--torque-scale S]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpilc_core import experiments, ilc, sim  # noqa: E402
from jumpilc_core.model import robot  # noqa: E402
from studies import results_file  # noqa: E402

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; every tuned value is chosen by make tuning on the tuning set)."""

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
    out = a.out or results_file.BUILD / "power_limit" / f"code-{experiments.code_key()}" / tag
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
    band = (f"calf band at 580 ms = (V - sigma qd) / rho, V = {p.battery_voltage:g} V, sigma = {p.sigma_kind[2]:.3f}, "
            f"rho = {p.rho_kind[2]:.3f}")
    print(f"{a.skill} -> box ({100 * a.x:g}, {100 * a.z:g}) cm; {band}")
    table = []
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
        table.append({"trial": k, "e at N (cm, cm, deg)": f"({r['e_x_cm']:+.1f}, {r['e_z_cm']:+.1f}, {r['e_theta_deg']:+.1f})",
                      **{f"z impulse {i}-{j} ms, measured / commanded (N*s)": f"{m:.1f} / {c:.1f}"
                         for (i, j), m, c in zip(WINDOWS_MS, meas, comm)},
                      "predicted dz at N (cm)": None if pred is None else round(100 * pred[1], 1),
                      **{f"rear calf at {t} ms: rad/s, cmd / applied N*m": f"{log.qd[t, REAR_CALF]:.1f}, "
                         f"{log.tau_cmd[t, REAR_CALF]:.1f} / {log.tau_applied[t, REAR_CALF]:.1f}" for t in PROBES_MS}})
    plant_note = ", ".join(f"{k} {v:g}" for k, v in (("battery", a.battery_v), ("torque scale", a.torque_scale)) if v)
    results_file.write(__file__, __doc__, f"Box ({100 * a.x:g}, {100 * a.z:g}) cm from the learned `{a.skill}` jump, "
                       f"Stage III, transfer `{a.transfer}`, Q^u {a.qu:g}, reach margin {a.reach_margin:g} m, nominal "
                       f"plant{' with ' + plant_note if plant_note else ''}, {len(s['trials'])} trials "
                       f"(reached at {s['reached_at_trial'] or '-'}). Each trial's command rerun; rear-right calf; "
                       f"{band}.\n\n" + results_file.table(table))


if __name__ == "__main__":
    main()
