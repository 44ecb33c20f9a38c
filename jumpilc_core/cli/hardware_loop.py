"""Hardware commands: ``ingest`` (MoCap take -> trial log), ``hw`` (the file-driven learning loop) and
``surrogate`` (play the robot in simulation for a hardware run).

Heavy modules are imported inside the ``run_*`` functions so that ``--help`` stays fast.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .args import (SEED, add_out_arg, add_robot_arg, add_start_args, add_take_options, add_target_args, add_trial_cap_arg,
                   bag_options, offset_seconds, take_read_options)
from .output import print_json, progress, rnd


# ---------------------------------------------------------------------------------------- ingest
def build_ingest(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc ingest``."""
    p.add_argument("--mocap", type=Path, required=True, metavar="TAKE.csv|TAKE.c3d",
                   help="the take: an OptiTrack Motive CSV export or a C3D file (Vicon, Qualisys; docs/hardware_files.md)")
    p.add_argument("--rigid-body", required=True, metavar="NAME",
                   help="the robot's rigid body in the take (C3D: the subject of its 'NAME:<marker>' labels)")
    p.add_argument("--robot-log", type=Path, metavar="LOG.csv|BAG",
                   help="the robot's log: a robot-log CSV (time, q_/qd_/tau_<JOINT>, optional foot_force_<LEG>_z) or a "
                        "ROS 2 bag (folder or .mcap; docs/hardware_files.md); without it joints and torques are zeros")
    add_take_options(p)
    add_out_arg(p, "TRIAL.npz", "trial log to write (.npz)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing --out file")


def run_ingest(args: argparse.Namespace) -> int:
    """Read a MoCap take (+ robot log), write its hardware trial log atomically, print a JSON summary."""
    from ..io import mocap

    out: Path = args.out
    if out.exists() and not args.overwrite:
        raise FileExistsError(f"{out} exists; pass --overwrite to replace it")
    take = mocap.read_take_file(args.mocap, args.rigid_body, **take_read_options(args))
    robot_log = mocap.read_robot_log_file(args.robot_log, **bag_options(args)) if args.robot_log else None
    checked = {"take": mocap.check_take(take)}
    if robot_log is not None:
        checked["robot_log"] = mocap.check_robot_log(robot_log)
    log = mocap.build_trial_log(take, robot_log, offset_s=offset_seconds(args),
                                meta={"cli": "jumpilc ingest", "plausibility": checked})
    if log.meta.get("clock"):
        print(mocap.clock.ClockOffset(**log.meta["clock"]).statement(), file=sys.stderr)
    log.save(out, overwrite=args.overwrite)
    s = mocap.summarize(take, log)
    summary = {"source": "hardware", "frames": s["frames"], "dropped_frames": s["dropped_frames"],
               "trimmed_frames": s["trimmed_frames"], "gaps_interpolated": s["gaps_interpolated"],
               "rate_hz": s["rate_hz"], "duration_s": rnd(s["duration_s"], 4), "dx_m": rnd(s["dx_m"], 4) + 0.0,
               "dz_m": rnd(s["dz_m"], 4) + 0.0, "pitch_deg": rnd(s["pitch_deg"], 2) + 0.0,
               "takeoff_s": rnd(s["takeoff_s"]), "touchdown_s": rnd(s["touchdown_s"]),
               "samples": len(log), "robot_log": None if robot_log is None else str(args.robot_log),
               "clock": log.meta.get("clock"), "out": str(out)}
    print_json(summary)
    return 0


# -------------------------------------------------------------------------------------------- hw
def build_hw(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc hw``: the ``init`` and ``next-trial`` sub-commands."""
    sub = p.add_subparsers(dest="hw_command", required=True, metavar="{init,next-trial}")
    i = sub.add_parser("init", help="create a hardware run and write trial 1's command files",
                       description="Create a hardware run folder; write trial 1's command (npz + 1 kHz CSV).")
    add_start_args(i, required=True)
    add_target_args(i)
    add_out_arg(i, "HWRUN", "new hardware run folder")
    n = sub.add_parser("next-trial", help="ingest the pending trial's MoCap + robot log; write the next command",
                       description="Ingest the pending trial (Motive CSV + robot log), solve the ILC update from "
                                   "the log and write the next trial's command files and a PNG report.")
    n.add_argument("run", type=Path, metavar="HWRUN", help="hardware run folder")
    n.add_argument("--mocap", type=Path, required=True, metavar="TAKE.csv|TAKE.c3d",
                   help="the trial's take: a Motive CSV export or a C3D file")
    n.add_argument("--robot-log", type=Path, default=None, metavar="LOG.csv|BAG",
                   help="the trial's robot log: a robot-log CSV or a ROS 2 bag (folder or .mcap)")
    n.add_argument("--rigid-body", default="Robot", metavar="NAME", help="rigid body name (default: %(default)s)")
    add_take_options(n)


def _run_hw_init(args: argparse.Namespace) -> int:
    """``jumpilc hw init``: create the run folder and trial 1's command files; one JSON line."""
    import dataclasses
    import math

    from .. import hardware, ilc
    from ..io import files

    start = (ilc.Start.from_reference(args.reference, args.allow_other_robot, args.robot) if args.reference
             else ilc.Start.from_skill(args.skill, args.robot))
    target = ilc.Target(args.target_x, args.target_z, math.radians(args.target_pitch))
    cfg = ilc.ILCConfig() if args.reference else ilc.ILCConfig(stages="goal")
    if args.transfer is not None:
        cfg = dataclasses.replace(cfg, transfer=args.transfer)
    args.out.mkdir(parents=True, exist_ok=True)
    with files.folder_lock(args.out):
        hardware.init(args.out, start, target, cfg)
    print_json({"run": str(args.out), "next_command": str(args.out / "commands" / "trial_001.csv"),
                "target": target.to_dict()})
    return 0


def _run_hw_next_trial(args: argparse.Namespace) -> int:
    """``jumpilc hw next-trial``: ingest the pending trial, write the next command; one JSON line."""
    from .. import hardware, ilc
    from ..io import files, mocap, trial_log

    if not (args.run / "config.json").is_file():
        raise FileNotFoundError(f"{args.run}: not a hardware run folder (no config.json; make one with jumpilc hw init)")
    with files.folder_lock(args.run):  # the whole command: the step and its report
        row = hardware.next_trial(args.run, args.mocap, args.robot_log, args.rigid_body, offset_s=offset_seconds(args),
                                  log_kw=bag_options(args), **take_read_options(args))
        write_reports(args.run)
    if row.get("already_ingested"):
        print(f"{args.mocap}: this take was already ingested as trial {row['k']} of {args.run}; nothing to do",
              file=sys.stderr)
    else:
        clk = trial_log.TrialLog.load(ilc.trial_path(args.run, row["k"])).meta.get("clock")
        if clk:
            print(mocap.clock.ClockOffset(**clk).statement(), file=sys.stderr)
            row = {**row, "clock_offset_ms": round(1000 * clk["offset_s"], 2), "clock_source": clk["source"]}
    k = hardware.pending_trial(args.run)
    print_json({**{key: (rnd(v, 3) if isinstance(v, float) else v) for key, v in row.items()},
                "next_command": None if k is None else str(args.run / "commands" / f"trial_{k:03d}.csv")})
    return 0


def write_reports(run: Path) -> None:
    """``reports/trial_NNN.png`` of every ingested trial that has none (a plot of its log; PNG only: with the PDF the
    report took 2 s of each 2.5 s call)."""
    from .. import ilc, viz
    from ..io import files, trial_log

    summary = run / "summary.json"
    for row in files.read_json(summary)["trials"] if summary.exists() else ():
        path = run / "reports" / f"trial_{row['k']:03d}.png"
        if not path.exists():
            viz.plot_trial(trial_log.TrialLog.load(ilc.trial_path(run, row["k"])), path,
                           title=f"hardware trial {row['k']} (stage {row['stage']})", pdf=False)


def run_hw(args: argparse.Namespace) -> int:
    """Hardware loop: init or next-trial; one JSON line."""
    if args.hw_command == "init":
        return _run_hw_init(args)
    return _run_hw_next_trial(args)


# ------------------------------------------------------------------------------------- surrogate
LEVEL_NAMES = ("mild", "paper", "tuning", "ideal")  # jumpilc_core.sim.surrogate.LEVEL_NAMES (checked by a test; --help stays fast)


def _add_spec_args(p: argparse.ArgumentParser) -> None:
    """Which surrogate plays the robot: ``--surrogate LEVEL|SPEC.json`` (or ``--ideal``), and ``--seed``."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("--surrogate", default="mild", metavar="LEVEL|SPEC.json",
                   help=f"a built-in level ({', '.join(LEVEL_NAMES)}) or a spec file from `jumpilc surrogate spec` "
                        "(default: %(default)s)")
    g.add_argument("--ideal", action="store_true",
                   help="the nominal robot on hard ground with clean MoCap (same as --surrogate ideal)")
    p.add_argument("--seed", type=SEED, default=None,
                   help="MoCap noise seed; trial k uses seed + k (default: the spec's seed)")
    add_robot_arg(p, builds=False)


def build_surrogate(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc surrogate``: the ``spec``, ``run-trial`` and ``loop`` sub-commands."""
    sub = p.add_subparsers(dest="surrogate_command", required=True, metavar="{spec,run-trial,loop}")
    sp = sub.add_parser("spec", help="write a built-in surrogate spec (JSON, SI units)",
                        description="Write a built-in surrogate spec as JSON (SI units): mild (issue 6's surrogate), "
                                    "paper (a hardware-sized model gap from named physical sources), tuning (the "
                                    "tuning set's smaller gap) or ideal (the nominal model). Edit it and pass it to run-trial or loop with --surrogate.")
    sp.add_argument("--level", choices=LEVEL_NAMES, default="mild", help="which spec (default: %(default)s)")
    add_out_arg(sp, "SPEC.json", "spec file to write (refused if it exists)")
    r = sub.add_parser("run-trial", help="execute a hardware run's pending command in simulation",
                       description="Play the robot: execute HWRUN's pending command on the run's simulated robot and write "
                                   "the Motive CSV and robot log it would produce (simulation, not hardware).")
    r.add_argument("run", type=Path, metavar="HWRUN", help="hardware run folder")
    _add_spec_args(r)
    lp = sub.add_parser("loop", help="alternate surrogate trials and hw next-trial until reached",
                        description="Run a hardware run end to end on the simulated surrogate: execute the pending "
                                    "command, ingest its Motive CSV and robot log, write the next command; repeat "
                                    "until the target is reached or --max-trials trials are ingested (resumable).")
    lp.add_argument("run", type=Path, metavar="HWRUN", help="hardware run folder (from jumpilc hw init)")
    add_trial_cap_arg(lp)
    _add_spec_args(lp)


def _surrogate_trial_line(row: dict) -> str:
    """The line of one trial of ``jumpilc surrogate loop`` (after the progress counter on stderr)."""
    return (f"trial {row['k']:3d}  stage {row['stage']}  e_x {row['e_x_cm']:+7.2f} cm  e_z {row['e_z_cm']:+7.2f} cm  "
            f"e_theta {row['e_theta_deg']:+7.2f} deg{'  BAD LANDING' if row['bad_landing'] else ''}"
            f"  (surrogate, simulation)")


def _ingested_trials(run: Path) -> int:
    """How many trials of ``run`` have a trial log (1, 2, ... without a gap): the loop's resumed steps."""
    from .. import ilc

    k = 0
    while ilc.trial_path(run, k + 1).exists():
        k += 1
    return k


def _run_surrogate_loop(args: argparse.Namespace, sur) -> int:
    """``jumpilc surrogate loop``: trials on the surrogate ``sur`` until reached or capped; JSON summary."""
    from .. import hardware

    done = min(_ingested_trials(args.run), args.max_trials)
    with progress(args.max_trials, f"surrogate loop {args.run.name}", "trial", initial=done) as bar:
        s = hardware.surrogate_loop(args.run, args.max_trials, sur, seed=args.seed,
                                    on_trial=lambda row: bar.update(_surrogate_trial_line(row)))
    write_reports(args.run)
    last = s["trials"][-1] if s["trials"] else {}
    print_json({"run": str(args.run), "source": "simulation (surrogate)", "reached_at_trial": s["reached_at_trial"],
                "trials": len(s["trials"]), "bad_landings": sum(r["bad_landing"] for r in s["trials"]),
                "final_e_x_cm": rnd(last.get("e_x_cm"), 2), "final_e_z_cm": rnd(last.get("e_z_cm"), 2),
                "final_e_theta_deg": rnd(last.get("e_theta_deg"), 2)})
    return 0


def run_surrogate(args: argparse.Namespace) -> int:
    """Write a spec, or run the pending trial (or the whole loop) on the simulated surrogate; one JSON line."""
    from .. import hardware
    from ..sim import surrogate

    if args.surrogate_command == "spec":
        path = surrogate.save(surrogate.level(args.level), args.out, level_name=args.level)
        print_json({"spec": str(path), "level": args.level, "source": "simulation (surrogate spec)"})
        return 0
    name = "ideal" if args.ideal else args.surrogate
    sur = surrogate.resolve(name)
    if args.robot is not None:  # the run's start must be for --robot (an error naming both otherwise)
        from .. import ilc

        got = ilc.Start.from_run(args.run).robot_params.name
        if got != args.robot:
            raise ValueError(f"{args.run} is a run of the robot {got!r}, not {args.robot!r} (--robot {args.robot})")
    if args.surrogate_command == "loop":
        return _run_surrogate_loop(args, sur)
    take, rlog = hardware.surrogate_run_trial(args.run, sur, seed=args.seed)
    print_json({"source": "simulation", "surrogate": str(name), "mocap": str(take), "robot_log": str(rlog)})
    return 0
