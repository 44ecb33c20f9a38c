"""Can a plant as weak as a surrogate level make the [Exp] jumps at all? The TO at that plant's actuator limits.

Issue 15: on the ``paper`` surrogate the learner reaches forward 50 and 60 cm but neither box; x and
pitch converge while z at N stays 3-8 cm low, with the motors clipped in every trial. This script asks
whether any command could do better, with the trajectory optimisation of :mod:`jumpilc_core.to` (the
nominal model's dynamics, the same phases, postures and final state) under limits of the plant:

* ``model``: the A1 as the learner knows it (33.5 N*m, 21.5 V);
* ``peak``: the level's peak torque (``motor_torque_scale`` x 33.5 N*m), its battery under load and
  its trunk mass; the gears lossless (an optimistic bound: the plant also loses torque in its gears,
  joints and ground);
* ``driving``: as ``peak`` with the gear efficiency on the torque as well (what reaches a joint while
  it drives, which is what a jump's push is).

An infeasible TO under ``peak`` says the plant cannot make the jump in the model's phases by any
command, up to IPOPT's local search (a local solver's failure is evidence, not proof). Each solve
starts from the same hand-made guess as the tables' references.

``--learn TASK --margins M1,M2`` then learns TASK from scratch on the level (through MoCap files, as
Table II's surrogate rows, 20 trials) from references planned with the motor torque limit at M times
the model's (a reference with an actuator margin, for the nominal robot: the learner's model is
unchanged), into ``build/bench/plant_feasibility/``.

What it showed (2026-12-20, about 1 s a solve; ``--tasks fwd40,fwd50,fwd60,box50x20,box60x10``): every
task is feasible under all three: the model (peak motor torque in the reference: forward 40/50/60 cm
24.8/25.6/26.5 N*m, box (50, 20) cm 33.5, box (60, 10) cm 31.6), ``peak`` (28.5 N*m, 19.5 V, trunk x1.10:
the boxes at 28.5, costs 29.8 / 29.0 against 24.0 / 22.7) and ``driving`` (21.4 N*m: costs 75.3 / 71.9).
So the ``paper`` level's boxes are not beyond its actuators in the model's dynamics and phases: a command
exists that the learner does not find. Learning box (60, 10) cm from scratch on the level from such
references (``--learn box60x10 --margins 0.64,0.75``; 2.5 min a run; the learner of stop 30, before the retune
of 2026-12-20) is worse than from the tables' reference with that learner (not reached, 7 bad landings, x and
pitch converging, z 4-5 cm low): at 0.64 not reached,
bad landings in trials 1-9 and 15, x 20-50 cm short from trial 9 on; at 0.75 not reached, 10 bad
landings (trial 8 at e_theta -252 deg). A reference planned weaker lands shorter on the weak plant
(trial 1 e_x -19.7 cm at 0.64), and the learner has to add the same torque the plant lacks.
With the learner of stop 33 (2026-12-20, fourteenth session; 30 s for both runs): at 0.75 not reached (bad
landings in trials 3-5; from trial 16 within 2-5 cm), at 0.85 **reached at trial 8** (bad landings in trials 2-4;
trial 8 at (+0.6, +0.8, +1.4) cm, cm, deg), where the tables' reference (1.0) is not reached in 20. This is a
Table II task, so it chose nothing: it led to ``TOConfig.torque_margin`` (a reference's actuator margin) and a
study of it on the tuning set, with a box from scratch on its gap plant added
(``bench/patches/issue15_torque_margin_study.diff``): the study chose 0.8 and moved five other values; the tables
gained (nominal box (50, 40) cm from the 60 cm jump 9 -> 5, the paper surrogate's forward 60 cm from its jump
reached at 4) and the generalisation map lost 14 cells (71 -> 57), so the code plans at 1 (the stop note of that
session has every number).

With the learner of stop 33 (2026-12-21, fifteenth session; about 1 min a run): box (50, 20) cm is not reached from
a reference at 0.85 (z 3.9-4.6 cm low from trial 12; bad landings in trials 1, 3-5, 7) nor at 0.8 (z 2.3-3.6 cm low
from trial 8; bad landings in trials 3, 4), and forward 60 cm is reached at 14 from 0.85, as from the tables'
reference. A reference re-planned once at the torque trial 1's log shows would therefore help box (60, 10) cm
alone; it was not built (the stop note of that session).

``--learn TASK --envelope TORQUE_NM,BATTERY_V`` plans TASK's reference within that actuator envelope *and* gives
the learner's QP the same limits (the robot as its own trial-1 log shows it ran: on the ``paper`` level the drivers'
torque estimate tops out at 28.5 N*m and the estimated voltage at 19.5 V in every motor that clips), then learns it
from scratch on the level in simulation state (no MoCap; ``--envelope none``: the tables' reference and learner on
the same path, the baseline). What it showed (2026-12-20, the learner of stop 31, 2.5 min a run):

* box (60, 10) cm, baseline: not reached; bad landings in trials 1, 2, 4, 8, crashes in 1-4 and 6; from trial 13
  it creeps at (-1.6, -2.5, +0.9) (cm, cm, deg), 0.6 cm and 0.5 cm outside the tolerances, by 0.1 cm per trial;
* envelope 28.5 N*m, 19.5 V: the same fixed point (-1.5, -2.5, +1.0) at trial 20; bad landings 2-4 and 7;
* envelope 21.4 N*m (the gear efficiency on top, which no log shows), 19.5 V: z stays 3-5 cm low, 6 bad landings;
* box (50, 20) cm, envelope 28.5 N*m, 19.5 V: not reached, z 3-4 cm low from trial 11.

A reference and a QP that know the plant's limits do not move the fixed point: the learner ends where the
clipped rear calves leave it with either model.

Seventeenth session (2026-12-21, the learner of stop 33, code of 65aa35f). A fourth bound, ``driving_band``: as
``driving`` with the gear loss in the battery band too (the motor turns tau / eta into volts: winding resistance /
eta). Every [Exp] task is still feasible there (box (50, 20) cm cost 101, box (60, 10) cm 38.4, forward 60 cm
19.8). References planned at the margins 0.64 and 0.7 (``--margins 0.64,0.7``, 45 s) do not reach box (50, 20) cm
either: z at N 2.6-4.5 cm low in trials 14-20 at both. ``--learn TASKS --bound B`` learns from a reference planned
at one of the bounds, the plant's own figures (trunk mass, peak torque, gear loss, battery under load), which no
learner is given: an oracle that says what a reference the plant can execute would be worth (Table II tasks, so
it chose nothing). From scratch on ``paper`` through MoCap files (about 25 s a run; the tables' reference, for
comparison: box (50, 20) cm not reached with 5 bad landings, forward 60 cm 14 with 4, box (60, 10) cm not with 4):

* ``driving_band``: box (50, 20) cm **reached at 19 with no bad landing** (trial 1 at (-2.8, -3.1, +2.7) cm, cm,
  deg, where the tables' reference's trial 1 is at (-30.5, -26.7, +88.8)); forward 60 cm at 6 (1 bad landing);
  box (60, 10) cm not reached (1 bad landing; z at N 3.0-3.4 cm low from trial 9); forward 50 cm at 4 (1);
* ``driving_band_model_mass`` (the same with the model's trunk mass): box (50, 20) cm not (1 bad landing), forward
  60 cm at 8 (1), box (60, 10) cm not (none);
* ``logged`` (only what a robot log shows: the drivers' 28.5 N*m and the battery's 19.5 V under load, the model's
  mass and gears): box (50, 20) cm not (6 bad landings), forward 60 cm at 13 (4), box (60, 10) cm at 8 (3).

On the tuning set's own gap level (``--level tuning --learn fwd55,box45x15``, the tuning references' targets,
through MoCap files): the code's reference (``--bound model``) reaches forward 55 cm at 17 (bad landings none) and
box (45, 15) cm not at all (2), ``logged`` at 6 and not (1), ``driving_band`` at 6 and **5** (none).

So the reference, planned for the model's actuators, is most of what keeps the learner from the paper surrogate's
boxes: with the plant's own figures the first trial lands near the box and one of the two boxes is reached. Which
figures matter changes from task to task, and the two a log cannot show (the gear loss and the trunk mass) matter
most; a reference re-planned from trial 1's log would need them estimated from the motion, and the trunk-only
momentum of a trial (``log.body_state``) is no measure of them: the impulse of the logged torques through the legs'
Jacobians matched the trunk's momentum change to 0.46 (x) and 1.14 (z) on the nominal plant itself. Not built.

    .venv/bin/python bench/plant_feasibility.py [--level paper] [--tasks fwd50,fwd60,box50x20,box60x10]
    .venv/bin/python bench/plant_feasibility.py --tasks "" --learn box60x10 --margins 0.64,0.75
    .venv/bin/python bench/plant_feasibility.py --tasks "" --learn box60x10 --envelope 28.5,19.5
    .venv/bin/python bench/plant_feasibility.py --tasks "" --learn box50x20,fwd60 --bound driving_band
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pathlib import Path

from jumpilc_core import experiments, ilc, sim, to
from jumpilc_core.experiments import results
from jumpilc_core.model import robot
from jumpilc_core.sim import surrogate

OUT = Path("build/bench/plant_feasibility")

TASKS = {"fwd50": (0.5, 0.0), "fwd60": (0.6, 0.0), "box50x20": (0.5, 0.2), "box60x10": (0.6, 0.1),
         "box50x40": (0.5, 0.4), "box60x30": (0.6, 0.3), "fwd40": (0.4, 0.0),
         "fwd55": (0.55, 0.0), "box45x15": (0.45, 0.15)}  # the last two: the tuning set's references' targets


def bounds(level: str) -> dict[str, robot.RobotParams]:
    """The model's params and the level's two plant bounds (module docstring)."""
    base = robot.RobotParams.default()
    sur = surrogate.level(level)
    peak = base.replace(torque_limit=tuple(sur.motor_torque_scale * t for t in base.torque_limit),
                        battery_voltage=sur.battery_voltage_v, mass_scale=(("trunk", sur.trunk_mass_scale),))
    drive = peak.replace(torque_limit=tuple(sur.gear_efficiency * t for t in peak.torque_limit))
    band = drive.replace(winding_resistance=drive.winding_resistance / sur.gear_efficiency)
    logged = base.replace(torque_limit=peak.torque_limit, battery_voltage=peak.battery_voltage)
    return {"model": base, "peak": peak, "driving": drive, "driving_band": band,
            "driving_band_model_mass": band.replace(mass_scale=()), "logged": logged}


def learn_from(ref, name: str, task: str, level: str, what: str) -> dict:
    """Learn ``task`` from scratch on the level (through MoCap files, as Table II's surrogate rows, 20 trials) from the
    reference ``ref`` (for the nominal robot: only its planner saw other limits), saved as ``OUT/<name>_reference.npz``
    into run folder ``OUT/<name>``; print its trials (``what``: how the reference was planned) and return its row."""
    x, z = TASKS[task]
    ref.meta["robot"] = robot.RobotParams.default().to_dict()
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / f"{name}_reference.npz"
    ref.save(path)
    row = results._row_of(experiments.surrogate_run(OUT / name, ilc.Start.from_reference(path), ilc.Target(x, z),
                                                        20, surrogate.level(level)))
    print(f"{task} from scratch on {level}, reference {what}: reached at {row['reached_at']}, "
          f"bad landings {row['bad_landing_trials']}, crashes {row['crash_trials']}")
    for k, e in enumerate(row["errors"], 1):
        print(f"  trial {k:2d}: e_x {e[0]:+6.1f} cm  e_z {e[1]:+6.1f} cm  e_theta {e[2]:+7.1f} deg")
    return row


def learn_with_margin(task: str, margin: float, level: str) -> dict:
    """Learn ``task`` from scratch on the level from a reference planned at ``margin`` times the torque limit."""
    x, z = TASKS[task]
    base = robot.RobotParams.default()
    ref = to.solve(to.JumpTask(x=x, z=z), params=base.replace(torque_limit=tuple(margin * t for t in base.torque_limit)))
    ref.meta["digest"] = f"{task}-torque-margin-{margin}"
    return learn_from(ref, f"{level}_{task}_margin{margin}", task, level, f"at {margin} x the torque limit")


def learn_from_bound(task: str, bound: str, level: str) -> dict:
    """An oracle, not a learner: learn ``task`` from scratch on the level from a reference planned at one of
    :func:`bounds` -- the plant's own actuator figures and trunk mass, which no learner is given. What a reference the
    plant can execute would be worth; the learner is the code's."""
    x, z = TASKS[task]
    ref = to.solve(to.JumpTask(x=x, z=z), params=bounds(level)[bound])
    ref.meta["digest"] = f"{task}-bound-{bound}"
    return learn_from(ref, f"{level}_{task}_bound_{bound}", task, level, f"planned at the bound {bound!r}")


def learn_in_envelope(task: str, torque_nm: float | None, battery_v: float | None, level: str) -> None:
    """Learn ``task`` from scratch on the level (simulation state, no MoCap) with the model's actuator envelope set
    to ``torque_nm`` and ``battery_v`` for both the planner and the learner's QP (the robot as its trial-1 log shows
    it ran: the drivers' torque capped there, the estimated voltage capped there), the robot otherwise nominal.
    None, None: the tables' reference and the code's learner, the baseline on the same path."""
    import dataclasses

    x, z = TASKS[task]
    base = robot.RobotParams.default()
    OUT.mkdir(parents=True, exist_ok=True)
    if torque_nm is None:
        out, start = OUT / f"{level}_{task}_sim_state", ilc.Start.from_reference(experiments.REFERENCES / f"{task}.npz")
    else:
        env = base.replace(torque_limit=tuple(min(t, torque_nm) for t in base.torque_limit), battery_voltage=battery_v)
        ref = to.solve(to.JumpTask(x=x, z=z), params=env)
        ref.meta["robot"] = base.to_dict()  # the file is for the A1; the envelope is the learner's, in memory
        ref.meta["digest"] = f"{task}-envelope-{torque_nm}-{battery_v}"
        out = OUT / f"{level}_{task}_envelope{torque_nm:g}_{battery_v:g}"
        ref.save(out.with_suffix(".npz"))
        start = dataclasses.replace(ilc.Start.from_reference(out.with_suffix(".npz")), robot_params=env)
    target = ilc.Target(x, z)
    plant = surrogate.level(level).plant_config(target)
    if torque_nm is not None:  # the same plant, its robot's figures the learner's: the motors' peak is unchanged
        peak = plant.motor_torque_limit
        plant = dataclasses.replace(plant, robot=plant.robot.replace(torque_limit=env.torque_limit,
                                                                     battery_voltage=env.battery_voltage),
                                    motor_torque_scale=plant.motor_torque_scale * base.torque_limit[0] / env.torque_limit[0])
        assert np.allclose(plant.motor_torque_limit, peak), (plant.motor_torque_limit, peak)
    s = sim.learn(start, target, out, plant, max_trials=20)
    row = results._row_of(s)
    print(f"{task} from scratch on {level} (simulation state), envelope {torque_nm} N*m, {battery_v} V: reached at "
          f"{row['reached_at']}, bad landings {row['bad_landing_trials']}, crashes {row['crash_trials']}")
    for k, e in enumerate(row["errors"], 1):
        print(f"  trial {k:2d}: e_x {e[0]:+6.1f} cm  e_z {e[1]:+6.1f} cm  e_theta {e[2]:+7.1f} deg")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--level", default="paper")
    ap.add_argument("--tasks", default="fwd50,fwd60,box50x20,box60x10")
    ap.add_argument("--learn", default=None, help="a task to learn on the level from references with a torque margin")
    ap.add_argument("--margins", default="0.64,0.75")
    ap.add_argument("--bound", default=None, help="with --learn: plan its reference at this bound of the level "
                    f"({', '.join(bounds('paper'))}; an oracle, module docstring)")
    ap.add_argument("--envelope", default=None, help="TORQUE_NM,BATTERY_V: plan and learn --learn within it (simulation "
                    "state); 'none': the tables' reference and learner on the same path")
    args = ap.parse_args()
    if args.learn and args.bound:
        for task in args.learn.split(","):
            learn_from_bound(task, args.bound, args.level)
    elif args.learn and args.envelope:
        env = (None, None) if args.envelope == "none" else tuple(map(float, args.envelope.split(",")))
        learn_in_envelope(args.learn, *env, args.level)
    elif args.learn:
        for m in args.margins.split(","):
            learn_with_margin(args.learn, float(m), args.level)
    for name, params in bounds(args.level).items():
        print(f"{name:8s} torque {params.torque_limit[0]:5.1f} N*m  battery {params.battery_voltage:4.1f} V  "
              f"trunk mass x{dict(params.mass_scale).get('trunk', 1.0):.2f}", flush=True)
        for task in filter(None, args.tasks.split(",")):
            x, z = TASKS[task]
            t0 = time.perf_counter()
            try:
                ref = to.solve(to.JumpTask(x=x, z=z), params=params)
                peak_tau = abs(ref.motor_torque_voltage(params)[0]).max()
                out = f"feasible (cost {ref.meta['cost']:.3g}, peak motor torque {peak_tau:.1f} N*m)"
            except RuntimeError as err:
                out = f"INFEASIBLE ({str(err).split('failed: ')[-1]})"
            print(f"  {task:9s} {out}  [{time.perf_counter() - t0:.0f} s]", flush=True)


if __name__ == "__main__":
    main()
