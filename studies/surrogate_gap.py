"""How the ``paper`` surrogate level was chosen (issue 15): trial 1 of the 40 cm jump learned in simulation.

The issue asks for a gap of the size the paper met on hardware, from named physical sources only:
the forward 40 cm jump learned in simulation should land at 15-25 cm on its first surrogate trial
(the paper's figure). This study gives, for the level's values and for a grid around the sources that
matter most (gear efficiency, motor torque scale, latency, joint friction), where that first jump
lands (simulation state, no MoCap), its errors at N and whether it landed badly or crashed. Each source
alone is in ``figures/surrogate_sources.md`` (notebook 06, :func:`jumpilc_core.experiments.gap_sources`).
Simulation; a few seconds (plus learning the 40 cm skill once if it is not cached).
Results: ``studies/results/surrogate_gap.md``.

    .venv/bin/python studies/surrogate_gap.py [--skill data/skills/fwd40.npz]
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpilc_core import experiments, ilc  # noqa: E402
from jumpilc_core.sim import surrogate  # noqa: E402
from studies import results_file  # noqa: E402

GRID = {"gear_efficiency": (0.8, 0.75, 0.7), "motor_torque_scale": (0.85, 0.8), "latency_s": (0.003, 0.004),
        "joint_friction_nm": (0.3, 0.5)}
"""The grid around the ``paper`` level: field -> values."""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skill", default=None, help="learned 40 cm skill (default: the cached one, learned if missing)")
    args = ap.parse_args()
    skill = args.skill or experiments.cached_skill("fwd40")
    start, target = ilc.Start.from_skill(skill), ilc.Target(0.4)
    paper = surrogate.level("paper")

    def land(label: str, spec) -> dict:
        r = experiments.first_trial(start, target, spec.plant_config(target))
        row = {"plant": label, "lands (cm)": round(40 + r["e_x_cm"], 1), "e_z (cm)": round(r["e_z_cm"], 1),
               "e_theta (deg)": round(r["e_theta_deg"], 1), "bad landing": bool(r["bad_landing"]),
               "crash": bool(r["crashed"])}
        print(f"{label:60s} lands {row['lands (cm)']:6.1f} cm  e_z {row['e_z (cm)']:+5.1f}  e_th {row['e_theta (deg)']:+5.1f}"
              f"{'  BAD LANDING' if row['bad landing'] else ''}{'  CRASH' if row['crash'] else ''}", flush=True)
        return row

    rows = [land("paper level", paper)]
    for values in itertools.product(*GRID.values()):
        change = dict(zip(GRID, values))
        label = ", ".join(f"{k} {v:g}" for k, v in change.items())
        rows.append(land(label, dataclasses.replace(paper, **change)))
    results_file.write(__file__, __doc__, f"Trial 1 of the simulation-learned forward 40 cm jump (`{Path(skill).name}`) "
                       "on the `paper` level and on a grid around it (every other field the level's); simulation "
                       "state, no MoCap. The target is 40 cm.\n\n" + results_file.table(rows))


if __name__ == "__main__":
    main()
