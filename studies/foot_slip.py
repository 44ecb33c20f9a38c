"""How far the stance feet slide on trial 1 of each TO reference, at three floor frictions (issue 15).

The TO and the learner keep every planned force inside the paper's friction cone, mu = 0.6, which the
paper enforces "to prevent slippery". A plan on that cone may slide on a floor whose own friction is
also 0.6. Per reference (``data/references``; the tables' and the tuning set's), trial 1 on the
nominal plant (hard ground) with the floor's friction at each of :data:`FRICTIONS` (0.8 is ``sim.Ground``'s):
the largest slide of a foot while its leg is in scheduled stance (cm, from where it touched), the planned
peak |f_x| / f_z, the errors at N (cm, cm, deg), crash and bad landing. Simulation; a few seconds.
Results: ``studies/results/foot_slip.md``.

    .venv/bin/python studies/foot_slip.py
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpilc_core import experiments, ilc, sim, to  # noqa: E402
from studies import results_file  # noqa: E402

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; every tuned value is chosen by make tuning on the tuning set)."""

REFERENCES = {"fwd40": (0.4, 0.0), "fwd50": (0.5, 0.0), "fwd55": (0.55, 0.0), "fwd60": (0.6, 0.0),
              "box45x15": (0.45, 0.15), "box50x20": (0.5, 0.2), "box60x10": (0.6, 0.1),
              "box50x40": (0.5, 0.4), "box60x30": (0.6, 0.3)}
FRICTIONS = (0.6, 0.8, 2.0)


def stance_slide(name: str, friction: float) -> dict:
    """Trial 1 of reference ``name`` on the nominal plant with the floor's ``friction``."""
    x, z = REFERENCES[name]
    path = experiments.REFERENCES / f"{name}.npz"
    start, ref = ilc.Start.from_reference(path), to.Reference.load(path)
    target = ilc.Target(x, z)
    base = sim.plant_for(target)
    plant = sim.Plant(dataclasses.replace(base, ground=dataclasses.replace(base.ground, friction=friction)))
    feet = []
    log = sim.run_trial(plant, start.command, compiled=False,
                        on_step=lambda k, t, s, c: feet.append(plant.foot_positions()))
    sched = ilc.Schedule.of(start.command)
    p = np.array(feet)
    slide = 0.0
    for leg, end in ((0, sched.n_dc), (1, sched.n_dc), (2, sched.n_c), (3, sched.n_c)):
        slide = max(slide, float(np.abs(p[:end, leg, 0] - p[0, leg, 0]).max()))
    f = ref.force_1ms()
    ratio = float(max(np.max(np.abs(f[:, 2 * i]) / np.maximum(f[:, 2 * i + 1], 1e-9)) for i in (0, 1)))
    e = -ilc.body_errors(log, start.target_state(target), sched.n)[sched.n, :3] * [100, 100, np.rad2deg(1)]
    return {"reference": name, "friction": friction, "slide_cm": round(100 * slide, 1), "planned_ratio": round(ratio, 2),
            "e_N": [round(float(v), 1) for v in e], "crashed": bool(log.crashed), "bad_landing": bool(log.bad_landing)}


def main() -> None:
    rows = [stance_slide(n, mu) for n in REFERENCES for mu in FRICTIONS]
    for r in rows:
        print(f"{r['reference']:9s} floor mu {r['friction']:.1f}  stance slide {r['slide_cm']:5.1f} cm  planned |f_x|/f_z "
              f"{r['planned_ratio']:.2f}  trial 1 at N {r['e_N']}  crash {r['crashed']}  bad landing {r['bad_landing']}")
    table = [{"reference": r["reference"], "floor mu": r["friction"], "stance slide (cm)": r["slide_cm"],
              "planned peak abs(f_x)/f_z": r["planned_ratio"], "trial 1 error at N (cm, cm, deg)": tuple(r["e_N"]),
              "crash": r["crashed"], "bad landing": r["bad_landing"]} for r in rows]
    results_file.write(__file__, __doc__, "Trial 1 of each reference on the nominal plant, hard ground, per floor "
                       "friction (the planners' cone is mu = 0.6).\n\n" + results_file.table(table))


if __name__ == "__main__":
    main()
