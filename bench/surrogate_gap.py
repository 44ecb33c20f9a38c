"""How the ``paper`` surrogate level was chosen (issue 15): trial 1 of the 40 cm jump learned in simulation.

The issue asks for a gap of the size the paper met on hardware, from named physical sources only:
the forward 40 cm jump learned in simulation should land at 15-25 cm on its first surrogate trial
(paper: 19 cm). This script prints, for the level's values and for a grid around the sources that
matter most (gear efficiency, motor torque scale, latency, joint friction), where that first jump
lands (simulation state, no MoCap). Each source alone is in ``figures/surrogate_sources.md``
(notebook 06, :func:`jumpilc_core.experiments.gap_sources`).

What it showed (2026-12-16): peak torque (down to 0.7) and battery sag (down to 18 V) alone barely
move the jump; 3 ms latency alone lands at 30 cm but 4 ms or more crashes (a cliff, not a level);
gear efficiency is the smooth lever (0.85: 35 cm, 0.75: 29 cm, 0.70: 24 cm alone). The chosen set
(0.75 efficiency, 0.85 torque, 19.5 V, 3 ms, 0.5 N*m friction, +10 % trunk, no CoM shift) lands at
23.7 cm with no bad landing; a forward CoM shift or 0.70 efficiency lands nose-down (bad landings).

Since 2026-12-18 the latency delays the command row's set-points and feed-forward while the motor
drivers close the joint PD on the present joint state (:mod:`jumpilc_core.sim`, as on a Unitree
robot); before, the whole torque was delayed, PD feedback included, which made the swing legs' PD
nearly unstable and was the cliff above. Rerun then (4 s): the level lands at 24.3 cm (was 22.2 cm
at that commit) with no bad landing, still inside 15-25 cm, so the levels were not re-chosen; 3 and
4 ms now land alike in every row of the grid (e.g. 0.75 / 0.85 / 0.5 N*m: 24.3 cm both).

    .venv/bin/python bench/surrogate_gap.py [--skill data/skills/fwd40.npz]
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools

from jumpilc_core import experiments, ilc
from jumpilc_core.sim import surrogate


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skill", default=None, help="learned 40 cm skill (default: the cached one, learned if missing)")
    args = ap.parse_args()
    skill = args.skill or experiments.cached_skill("fwd40")
    start, target = ilc.Start.from_skill(skill), ilc.Target(0.4)
    paper = surrogate.level("paper")

    def land(spec) -> str:
        r = experiments.first_trial(start, target, spec.plant_config(target))
        return (f"lands {40 + r['e_x_cm']:6.1f} cm  e_z {r['e_z_cm']:+5.1f}  e_th {r['e_theta_deg']:+5.1f}"
                f"{'  BAD LANDING' if r['bad_landing'] else ''}{'  CRASH' if r['crashed'] else ''}")

    print(f"{'paper level':48s} {land(paper)}")
    for eta, ts, lat, fr in itertools.product((0.8, 0.75, 0.7), (0.85, 0.8), (0.003, 0.004), (0.3, 0.5)):
        spec = dataclasses.replace(paper, gear_efficiency=eta, motor_torque_scale=ts, latency_s=lat, joint_friction_nm=fr)
        print(f"eta {eta:.2f} torque {ts:.2f} latency {lat * 1e3:.0f} ms friction {fr:.1f} N*m   {land(spec)}")


if __name__ == "__main__":
    main()
