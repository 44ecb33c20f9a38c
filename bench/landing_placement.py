"""Does placing the feet by the trunk's pitch save the bad landings? Replays trials with ``land_pitch_gain``.

Issue 15: the bad landings left are nose-down touch-downs (tuning set: +30 and +48 deg at trial 1 from the
40 cm jump on the ``tuning`` gap plant; Table II's mild surrogate boxes from scratch: +21.5 deg at trial 1,
the TO reference's own trial), after which the robot vaults over its front feet. The landing controller
holds a crouch in the trunk frame, so a trunk pitched nose-down by theta puts the front feet theta behind
where the crouch means them. ``ControllerConfig.land_pitch_gain`` g turns the held posture's thighs by
-g x theta (frozen at touch-down; :func:`jumpilc_core.control.kernels._place_feet`).

This script replays the commands of given trials of tuning run folders (the task's plant from the folder
name, :data:`jumpilc_core.experiments.tuning_set.TUNING_TASKS`; simulation state) with each gain and prints, per trial and
gain: the landing pitch, the largest |pitch| after touch-down, bad landing, crash and the errors at N. A
replay is no learning run (the learner would answer each trial), only the landing's own answer.

What it showed (2026-12-20, the trials of stop 31's runs, 6 s for four trials at four gains; landing pitch at
touch-down -> largest |pitch| after it, for g = 0 / 0.5 / 1 / 1.5):

* tuning gap, box (45, 15) cm from the 40 cm jump learned on it, trial 1: +30 deg -> 156 / 118 / 84 / 76 deg, bad at
  every gain (crash only at 0);
* tuning gap, box (45, 15) cm from the 40 cm jump, trial 1: +48 -> 117 / 199 / 183 / 144 deg, bad at every gain;
* ``--level mild``, box (50, 20) cm from scratch, trial 1 (Table II's: the table suggested the candidates): +21 ->
  118 / 84 / 48 / 46 deg, saved from g = 1 (landing pitch +21.2 -> +25.2 deg at g = 1: the thighs turned against
  the pitch turn the trunk further the same way, the legs' reaction);
* the same, box (60, 10) cm: +14 -> 176 / 171 / 161 / 160 deg, bad at every gain.

A first design that turned the thighs only in the held posture (the last ``swing_lead`` of the flight) and froze
-g x the pitch at touch-down made all four worse (up to 180-205 deg). In learning runs (``make tuning``,
``figures/tuning.md``) the gain costs 57 / 60 / 81 / 96: at 1 the flat jumps get crash trials they did not have
(forward 55 cm from the 40 cm jump on soft ground, the payload jump, the tuning gap's forward 45 cm from the jump
and forward 55 cm from scratch) and come slower (forward 55 and 70 cm from the jump 1 -> 3 trials), and no bad
landing of the tuning set goes away. It stays 0 (off).

    .venv/bin/python bench/landing_placement.py RUN:K [RUN:K ...] [--gains 0,0.5,1]
    .venv/bin/python bench/landing_placement.py TABLE2_SURROGATE_RUN:1 --level mild
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import numpy as np

from jumpilc_core import control, ilc, sim
from jumpilc_core.experiments import tuning, tuning_set
from jumpilc_core.sim import surrogate


def task_of(run: Path) -> tuning_set.TuningTask:
    """The tuning task whose run folder ``run`` is (by its name)."""
    for t in tuning_set.TUNING_TASKS:
        if run.name == f"{t.start}_{tuning._task_slug(t)}":
            return t
    raise SystemExit(f"{run}: not a tuning task's run folder (names: {[t.name for t in tuning_set.TUNING_TASKS]})")


def plant_of(run: Path, level: str | None) -> sim.PlantConfig:
    """A tuning run's plant, or with ``level`` that surrogate level's plant for the run's target (simulation state)."""
    if level is None:
        return tuning_set._plant(task_of(run))
    tgt = json.loads((run / "summary.json").read_text())["target"]
    return surrogate.level(level).plant_config(ilc.Target(tgt["x"], tgt["z"]))


def replay(run: Path, k: int, gain: float, level: str | None = None) -> dict:
    """Trial k's command of ``run`` on its plant with the run's controller and landing pitch gain ``gain``."""
    cfg = json.loads((run / "config.json").read_text())
    cc = dataclasses.replace(control.ControllerConfig.from_dict(cfg["controller"]), land_pitch_gain=gain)
    cmd = ilc.load_command(run, k)
    log = sim.run_trial(sim.Plant(plant_of(run, level)), cmd, 1.5, cc)
    td, after = log.meta.get("landing_pitch"), log.meta.get("max_abs_pitch_after_touchdown")
    return {"landing_pitch_deg": None if td is None else np.degrees(td),
            "max_pitch_after_td_deg": None if after is None else np.degrees(after),
            "bad": log.bad_landing, "crash": log.crashed}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("trials", nargs="+", help="RUN_FOLDER:K")
    ap.add_argument("--gains", default="0,0.5,1")
    ap.add_argument("--level", default=None, help="replay on this surrogate level (a Table II surrogate run folder)")
    args = ap.parse_args()
    gains = [float(g) for g in args.gains.split(",")]
    for spec in args.trials:
        run, k = spec.rsplit(":", 1)
        print(f"{run} trial {k}")
        for g in gains:
            r = replay(Path(run), int(k), g, args.level)
            lp = "none" if r["landing_pitch_deg"] is None else f"{r['landing_pitch_deg']:+.1f}"
            mx = "none" if r["max_pitch_after_td_deg"] is None else f"{r['max_pitch_after_td_deg']:.1f}"
            print(f"  gain {g:g}: landing pitch {lp} deg, max |pitch| after {mx} deg, bad {r['bad']}, crash {r['crash']}")


if __name__ == "__main__":
    main()
