"""How far the stance feet slide on trial 1 of each TO reference, at three floor frictions (issue 15).

The TO and the learner keep every planned force inside the paper's friction cone, mu = 0.6, which the
paper enforces "to prevent slippery". A plan on that cone slides on a floor whose own friction is
also 0.6. Per reference (``data/references``; the tables' and the tuning set's), trial 1 on the
nominal plant (hard ground) with the floor's friction at 0.6, 0.8 (``sim.Ground``'s since
2026-12-18) and 2.0: the largest slide of a foot while its leg is in scheduled stance (cm, from
where it touched), the planned peak |f_x| / f_z, and the errors at N (cm, cm, deg). Simulation.

What it showed (2026-12-18, 6 s): every reference plans some force on the cone (peak |f_x| / f_z =
0.60). At 0.6 the box (50, 40) cm reference's rear feet slide 13.1 cm backwards in the last 150 ms of
the push-off (planned f_x / f_z = 0.60 from 450 to 530 ms) and its trial 1 ends 37.3 cm short and
crashes; box (60, 30) cm slides 1.4 cm and crashes, the others 0.2-0.8 cm. At 0.8 every stance foot
holds within 0.5 cm and no trial 1 crashes (box (50, 40) cm: (-2.1, -0.4, +7.5)); at 2.0 within 0.2 cm.

    .venv/bin/python bench/foot_slip.py
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np

from jumpilc_core import ilc, sim, to

REFERENCES = {"fwd40": (0.4, 0.0), "fwd50": (0.5, 0.0), "fwd55": (0.55, 0.0), "fwd60": (0.6, 0.0),
              "box45x15": (0.45, 0.15), "box50x20": (0.5, 0.2), "box60x10": (0.6, 0.1),
              "box50x40": (0.5, 0.4), "box60x30": (0.6, 0.3)}
FRICTIONS = (0.6, 0.8, 2.0)


def stance_slide(name: str, friction: float) -> dict:
    """Trial 1 of reference ``name`` on the nominal plant with the floor's ``friction``."""
    x, z = REFERENCES[name]
    path = f"data/references/{name}.npz"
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
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
