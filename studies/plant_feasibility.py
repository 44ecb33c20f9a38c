"""Can a plant as weak as a surrogate level make the [Exp] jumps at all? The TO at that plant's actuator limits.

Issue 15: on the ``paper`` surrogate the learner reaches the forward jumps but not the boxes, with z at N low and
the motors clipped in every trial. This study asks whether any command could do better, with the trajectory
optimisation of :mod:`jumpilc_core.to` (the nominal model's dynamics, the same phases, postures and final state)
under limits of the plant (:func:`bounds`):

* ``model``: the A1 as the learner knows it;
* ``peak``: the level's peak torque (``motor_torque_scale`` x the model's), its battery under load and its trunk
  mass; the gears lossless (an optimistic bound: the plant also loses torque in its gears, joints and ground);
* ``driving``: as ``peak`` with the gear efficiency on the torque as well (what reaches a joint while it drives,
  which is what a jump's push is);
* ``driving_band``: as ``driving`` with the gear loss in the battery band too (winding resistance / efficiency);
  ``driving_band_model_mass``: the same with the model's trunk mass;
* ``logged``: only what a robot log shows (the drivers' peak torque and the battery under load; the model's mass
  and gears).

An infeasible TO under ``peak`` says the plant cannot make the jump in the model's phases by any command, up to
IPOPT's local search (a local solver's failure is evidence, not proof). Each solve starts from the same hand-made
guess as the tables' references. Per bound and task (``--tasks``): feasible or not, the cost and the reference's
peak motor torque.

Learning (run before the table; from scratch on the level, 20 trials; Table II tasks, so it chooses nothing):

* ``--learn TASK --margins M1,M2``: through MoCap files (as Table II's surrogate rows) from references planned with
  the motor torque limit at M times the model's (a reference with an actuator margin, for the nominal robot: the
  learner's model is unchanged);
* ``--learn TASK --envelope TORQUE_NM,BATTERY_V``: plans TASK's reference within that actuator envelope *and* gives
  the learner's QP the same limits, in simulation state (no MoCap); ``--envelope none``: the tables' reference and
  learner on the same path, the baseline;
* ``--learn TASKS --bound B``: through MoCap files from a reference planned at one of the bounds above, the plant's
  own figures, which no learner is given: an oracle that says what a reference the plant can execute would be worth.

Simulation; about 1-6 s a TO solve (the default table: about 50 s of CPU), 25 s to 2.5 min a learning run (run
folders and references in ``build/studies/plant_feasibility/``). Results: ``studies/results/plant_feasibility.md``
(the last command's learning runs and table).

    .venv/bin/python studies/plant_feasibility.py [--level paper] [--tasks fwd50,fwd60,box50x20,box60x10]
    .venv/bin/python studies/plant_feasibility.py --tasks "" --learn box60x10 --margins 0.64,0.75
    .venv/bin/python studies/plant_feasibility.py --tasks "" --learn box60x10 --envelope 28.5,19.5
    .venv/bin/python studies/plant_feasibility.py --tasks "" --learn box50x20,fwd60 --bound driving_band
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: this checkout's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jumpilc_core import experiments, ilc, sim, to  # noqa: E402
from jumpilc_core.experiments import results  # noqa: E402
from jumpilc_core.model import robot  # noqa: E402
from jumpilc_core.sim import surrogate  # noqa: E402
from studies import results_file  # noqa: E402

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; every tuned value is chosen by make tuning on the tuning set)."""

OUT = results_file.BUILD / "plant_feasibility"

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
    return _printed(row, f"{task} from scratch on {level}, reference {what}")


def _printed(row: dict, what: str) -> dict:
    """Print a learning run's row (when it reached, its unsafe trials, each trial's errors at N); return it."""
    print(f"{what}: reached at {row['reached_at']}, bad landings {row['bad_landing_trials']}, crashes {row['crash_trials']}")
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


def learn_in_envelope(task: str, torque_nm: float | None, battery_v: float | None, level: str) -> dict:
    """Learn ``task`` from scratch on the level (simulation state, no MoCap) with the model's actuator envelope set
    to ``torque_nm`` and ``battery_v`` for both the planner and the learner's QP (the robot as its trial-1 log shows
    it ran: the drivers' torque capped there, the estimated voltage capped there), the robot otherwise nominal.
    None, None: the tables' reference and the code's learner, the baseline on the same path. Returns its row."""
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
    return _printed(row, f"{task} from scratch on {level} (simulation state), envelope {torque_nm} N*m, {battery_v} V")


def learned(task: str, how: str, row: dict) -> str:
    """A learning run's section of the results file."""
    head = (f"### {task}, reference {how}\n\nReached at {row['reached_at'] or '- (not in 20)'}; bad landings in trials "
            f"{', '.join(map(str, row['bad_landing_trials'])) or 'none'}; crashes in "
            f"{', '.join(map(str, row['crash_trials'])) or 'none'}.\n\n")
    return head + results_file.table([{"trial": k, "e_x (cm)": round(e[0], 1), "e_z (cm)": round(e[1], 1),
                                       "e_theta (deg)": round(e[2], 1)} for k, e in enumerate(row["errors"], 1)])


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
    runs = []  # (task, how the reference was planned, row)
    if args.learn and args.bound:
        for task in args.learn.split(","):
            runs.append((task, f"planned at the bound `{args.bound}`, through MoCap files",
                         learn_from_bound(task, args.bound, args.level)))
    elif args.learn and args.envelope:
        env = (None, None) if args.envelope == "none" else tuple(map(float, args.envelope.split(",")))
        how = ("the tables' (baseline)" if env[0] is None else f"and learner's QP within {env[0]:g} N*m, {env[1]:g} V")
        runs.append((args.learn, how + ", simulation state", learn_in_envelope(args.learn, *env, args.level)))
    elif args.learn:
        for m in args.margins.split(","):
            runs.append((args.learn, f"at {m} x the torque limit, through MoCap files",
                         learn_with_margin(args.learn, float(m), args.level)))
    table = []
    for name, params in bounds(args.level).items():
        print(f"{name:8s} torque {params.torque_limit[0]:5.1f} N*m  battery {params.battery_voltage:4.1f} V  "
              f"trunk mass x{dict(params.mass_scale).get('trunk', 1.0):.2f}", flush=True)
        for task in filter(None, args.tasks.split(",")):
            x, z = TASKS[task]
            t0 = time.perf_counter()
            row = {"bound": name, "torque limit (N*m)": round(params.torque_limit[0], 1),
                   "battery (V)": round(params.battery_voltage, 1),
                   "trunk mass x": round(dict(params.mass_scale).get("trunk", 1.0), 2), "task": task}
            try:
                ref = to.solve(to.JumpTask(x=x, z=z), params=params)
                peak_tau = abs(ref.motor_torque_voltage(params)[0]).max()
                out = f"feasible (cost {ref.meta['cost']:.3g}, peak motor torque {peak_tau:.1f} N*m)"
                row.update({"TO": "feasible", "cost": float(f"{ref.meta['cost']:.3g}"),
                            "peak motor torque (N*m)": round(float(peak_tau), 1)})
            except RuntimeError as err:
                out = f"INFEASIBLE ({str(err).split('failed: ')[-1]})"
                row.update({"TO": "INFEASIBLE: " + str(err).split("failed: ")[-1], "cost": None,
                            "peak motor torque (N*m)": None})
            print(f"  {task:9s} {out}  [{time.perf_counter() - t0:.0f} s]", flush=True)
            table.append(row)
    body = [f"Surrogate level `{args.level}`."]
    if runs:
        body += ["", "## Learning from scratch on the level (20 trials)", ""]
        body += ["\n\n".join(learned(*r) for r in runs)]
    if table:
        body += ["", "## The TO at the level's bounds", "", results_file.table(table)]
    results_file.write(__file__, __doc__, "\n".join(body))

if __name__ == "__main__":
    main()
