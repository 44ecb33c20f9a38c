"""Which of the ``paper`` surrogate's sources stops the learner: Stage III runs with one source removed or added alone.

Forward 55 cm from the learned forward 40 cm jump (a tuning task), 15 trials, the code's learner, on:
the ``paper`` surrogate's plant with one source set back to the model's value ("paper minus"), and
the model (``ideal``) with only that source ("model plus"); simulation state, no MoCap (like
:meth:`jumpilc_core.sim.surrogate.Surrogate.plant_config`). Per run: the trial that reached the target,
the unsafe (bad-landing or crash) trials, and e_theta of the first trials. ``figures/surrogate_sources.md``
shows each source's effect on the first trial of the 40 cm jump; this shows its effect on learning.

What it showed (2026-12-18, 25 s): paper minus ``gear_efficiency`` reached at trial 4 with no unsafe
trial, and paper minus ``motor_torque_scale`` at 6 (1 unsafe). Removing any other single source left
it at 10-13 trials or not reached, with 2-8 unsafe trials. Alone, every source but ``latency_s`` is
learned within 3-8 trials with no unsafe trial; the 3 ms latency alone is not learned in 15. The gear
losses (75 % of the torque while driving) and the latency are what turn the model's pitch levers
around (``bench/srb_directions.py --sources gear_efficiency,latency_s``).

That latency finding was the plant's, not the learner's: the plant delayed the whole torque the
controller computed, PD feedback included, and 3 ms made the swing legs' PD nearly unstable (the
handset jump crashed with it; 2 ms did not). On a Unitree robot the motor drivers close the PD
on their own encoders with the set-points of a late LowCmd, and so does the plant since
2026-12-18 (:mod:`jumpilc_core.sim`). Rerun then (17 s): alone, every source is learned in 3-8
trials with no unsafe trial, the 3 ms latency in 4 (its e_theta 11.0, 5.0, 0.2, -1.9 deg); paper
minus one source: ``gear_efficiency`` 6 (0 unsafe), ``motor_torque_scale`` 6 (0), ``latency_s`` 11
(3), ``ground_k_npm`` 11 (2), ``joint_friction_nm`` 12 (2), ``battery_voltage_v`` 13 (3),
``calf_length_delta_m`` 14 (6), and not in 15 without ``trunk_mass_scale`` (1), ``joint_damping_nms``
(6) or ``ground_d_nspm`` (5). The full ``paper`` surrogate is still not learned well (the gear
losses and the motor limit matter most).

    .venv/bin/python bench/surrogate_learning.py
"""

from __future__ import annotations

import dataclasses
import json
import tempfile
from pathlib import Path

from jumpilc_core import experiments, ilc, sim
from jumpilc_core.sim import surrogate

TASK = (0.55, 0.0)
MAX_TRIALS = 15


def _job(args) -> dict:
    out, mode, name = args
    ideal, paper = surrogate.level("ideal"), surrogate.level("paper")
    spec = (dataclasses.replace(paper, **{name: getattr(ideal, name)}) if mode == "paper minus"
            else dataclasses.replace(ideal, **{name: getattr(paper, name)}))
    target = ilc.Target(*TASK)
    start = ilc.Start.from_skill(experiments.cached_skill("fwd40"))
    s = sim.learn(start, target, Path(out) / f"{mode.replace(' ', '_')}_{name}", spec.plant_config(target),
                  ilc.ILCConfig(stages="goal"), max_trials=MAX_TRIALS)
    return {"mode": mode, "source": name, "reached_at": s["reached_at_trial"],
            "unsafe_trials": sum(bool(r["bad_landing"] or r["crashed"]) for r in s["trials"]),
            "e_theta_deg": [round(r["e_theta_deg"], 1) for r in s["trials"]][:6]}


def main() -> None:
    ideal, paper = surrogate.level("ideal"), surrogate.level("paper")
    names = [k for k in surrogate.PAPER_SOURCES if getattr(ideal, k) != getattr(paper, k)]
    experiments.cached_skill("fwd40")
    with tempfile.TemporaryDirectory() as tmp:
        rows = experiments.run_tasks(_job, [(tmp, m, n) for m in ("paper minus", "model plus") for n in names], 2)
    for r in rows:
        print(f"{r['mode']:12s} {r['source']:22s} reached {r['reached_at'] or '-':>3}  unsafe {r['unsafe_trials']:2d}  "
              f"e_theta {r['e_theta_deg']}")
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
