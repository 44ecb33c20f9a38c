"""What the MoCap measurement costs the learner: a tuning task on a surrogate level through MoCap files, with the
level's MoCap noise and without parts of it (simulation; the surrogate is simulation too; chooses nothing).

The tuning set's gap tasks run in simulation state (:mod:`jumpilc_core.experiments.tuning`: the learner reads the simulator's
trunk state), Table II's surrogate rows through MoCap files (the trunk from a simulated Motive take: 240 Hz, 0.5 mm
and 0.2 deg of noise, 0.5 % occluded frames; :mod:`jumpilc_core.sim.surrogate`). This script learns one tuning
reference from scratch on a level through MoCap files (``experiments.surrogate_run``), with the level's MoCap as it
is and with the position noise, the rotation noise or the occlusions alone, none of them, and other noise seeds,
then prints each run's trials and ``jumpilc diagnose``'s verdict of its end.

What it showed (2026-12-21, code of 93de3e3, about 25 s a run; forward 55 cm from scratch on the ``tuning`` level):

* through MoCap files as the level is: reached at **17**; at 16 with the position noise alone, and 17 with noise
  seeds 1 and 2;
* with no noise, with the rotation noise alone, with the occlusions alone, and with no noise at 1 kHz: reached at
  **4**, as in simulation state (the tuning set's own run of this task, ``figures/tuning.md``).

So 0.5 mm of position noise, well within a Motive system's, moves the run by 12-13 trials: it shifts trials 2 and 3
by about a millimetre, trial 4 lands at (+1.53, +0.84, +0.70) cm, cm, deg instead of (+0.95, +1.21, +0.77), just
outside the x tolerance (the position-noise run), and from there Stage III creeps: the learner asks for a third to
a half of the x error (its own model expects 0.9 tolerances left) and the plant answers 0.08 of what it asks in x
and z over trials 8-15 (``jumpilc diagnose RUN --last 8``), 0.18 and 0.14 over the last five before the reach
(0.22 and 0.14 in the run with the level's MoCap as it is). The noise itself is not the stall: the no-noise run was within tolerance at trial 4 and
stopped there. The tuning set's gap tasks, in simulation state, do not see this kind of run.

With the history map fitted on normalised pairs (ridge 1, capped per component; the switch of
``bench/patches/issue15_stage2_unsafe_history_normalized_goal_qe.diff`` as the default, in a scratch clone): forward
55 cm through MoCap files as the level is at 14 (plant gains over the last five trials 0.37 in x, 0.21 in z), box
(45, 15) cm not reached either way (bad landings in trials 2-3 with the code's learner).

    .venv/bin/python bench/mocap_noise.py [--level tuning] [--task fwd55|box45x15] [--variants as_is,no_noise,...]
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from jumpilc_core import experiments, ilc
from jumpilc_core.analysis import response
from jumpilc_core.experiments import results
from jumpilc_core.sim import surrogate

OUT = Path("build/bench/mocap_noise")
TASKS = {"fwd55": (0.55, 0.0), "box45x15": (0.45, 0.15)}
"""The tuning set's TO references (:data:`jumpilc_core.experiments.tuning_set.TUNING_REFERENCES`), by name -> target (m)."""
QUIET = dict(mocap_noise_pos_m=0.0, mocap_noise_rot_deg=0.0, mocap_occlusion_rate=0.0)
VARIANTS = {"as_is": {}, "no_noise": QUIET, "pos_only": dict(mocap_noise_rot_deg=0.0, mocap_occlusion_rate=0.0),
            "rot_only": dict(mocap_noise_pos_m=0.0, mocap_occlusion_rate=0.0),
            "occl_only": dict(mocap_noise_pos_m=0.0, mocap_noise_rot_deg=0.0),
            "seed1": dict(seed=1), "seed2": dict(seed=2), "1khz_no_noise": {**QUIET, "mocap_rate_hz": 1000.0}}
"""MoCap variants: changes on the level's spec."""


def run(level: str, task: str, variant: str) -> dict:
    """One learning run from scratch through MoCap files; its result row."""
    x, z = TASKS[task]
    spec = dataclasses.replace(surrogate.level(level), **VARIANTS[variant])
    out = OUT / f"code-{experiments.code_key()}" / f"{level}_{task}_{variant}"
    start = ilc.Start.from_reference(experiments.REFERENCES / f"{task}.npz")
    row = results._row_of(experiments.surrogate_run(out, start, ilc.Target(x, z), 20, spec))
    return {**row, "folder": str(out)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--level", default="tuning")
    ap.add_argument("--task", default="fwd55", choices=sorted(TASKS))
    ap.add_argument("--variants", default=",".join(VARIANTS))
    a = ap.parse_args()
    for v in a.variants.split(","):
        row = run(a.level, a.task, v)
        print(f"{a.task} from scratch on {a.level} through MoCap files, {v}: reached at {row['reached_at']}, "
              f"bad landings {row['bad_landing_trials']}")
        for k, e in enumerate(row["errors"], 1):
            print(f"  trial {k:2d}: e_x {e[0]:+6.2f} cm  e_z {e[1]:+6.2f} cm  e_theta {e[2]:+7.2f} deg")
        s = response.stall(row["folder"])
        for c in s["stalled"] if row["reached_at"] is None or row["reached_at"] > 5 else ():
            print(f"  {c} over the last {len(s['last_trials'])} trials before the end: {s['components'][c]['verdict']}")


if __name__ == "__main__":
    main()
