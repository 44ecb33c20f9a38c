"""The ``jumpilc`` command line: ``jumpilc <command> [options]``; ``jumpilc <command> --help`` documents each.

Adding a command: write ``_build_<name>(parser)`` that declares its arguments and ``_run_<name>(args)``
that does the work and returns an exit code, then add ``"<name>": (_build_<name>, _run_<name>, help)``
to :data:`COMMANDS`. Heavy modules (MuJoCo, Pinocchio, numba) are imported inside the ``_run_*``
functions so that ``--help`` stays fast.

Exit codes: 0 success, 1 a command failed (``jumpilc: error: <message>`` on stderr; ``--debug``
shows the traceback), 2 invalid arguments (argparse).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Callable
from pathlib import Path

PROG = "jumpilc"


def _positive_float(text: str) -> float:
    """argparse type: a finite float > 0."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (v > 0 and v < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return v


def _print_json(obj: dict) -> None:
    """Print ``obj`` as one JSON line on stdout."""
    from . import files

    print(files.to_json(obj), flush=True)


def _round(v, nd: int = 3):
    """Round a float (None passes through) for reports."""
    return None if v is None else round(float(v), nd)


# ------------------------------------------------------------------------------------------ demo
def _build_demo(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc demo``."""
    p.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="output directory (created if missing); writes demo_trial.npz, demo_jump.png, demo_jump.pdf")
    p.add_argument("--mode", choices=("3d", "planar"), default="3d",
                   help="plant: '3d' free-base A1 or 'planar' (x, z, pitch only) (default: %(default)s)")
    p.add_argument("--ground", choices=("hard", "soft"), default="hard",
                   help="ground: 'hard' (2e4 N/m, 3e3 N*s/m) or 'soft' (2e3 N/m, 5e2 N*s/m) (default: %(default)s)")
    p.add_argument("--duration", type=_positive_float, default=1.5, metavar="S",
                   help="simulated trial length in seconds (default: %(default)s s)")
    p.add_argument("--distance", type=_positive_float, default=0.36, metavar="M",
                   help="distance hint of the hand-set jump in metres (default: %(default)s m)")


def _run_demo(args: argparse.Namespace) -> int:
    """Simulate one hand-set jump, save its trial log and plot, print a JSON summary."""
    import numpy as np

    from . import control, plots, sim

    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    plant = sim.Plant(sim.PlantConfig(mode=args.mode, ground=sim.Ground.named(args.ground)))
    cmd = control.handset_jump(args.distance)
    log = sim.run_trial(plant, cmd, args.duration,
                        meta={"source": "simulation", "ground": args.ground, "cli": "jumpilc demo"})
    npz = log.save(out / "demo_trial.npz", overwrite=True)
    png = plots.plot_trial(log, out / "demo_jump.png",
                           title=f"Hand-set jump, {args.distance * 100:.0f} cm hint, {args.mode} plant, "
                                 f"{args.ground} ground (simulation)")
    lp = log.meta.get("landing_pitch")
    summary = {
        "source": "simulation",
        "mode": args.mode,
        "ground": args.ground,
        "duration_s": args.duration,
        "distance_hint_m": args.distance,
        "takeoff_s": _round(log.takeoff_t),
        "touchdown_s": _round(log.touchdown_t),
        "jump_dx_cm": _round(100 * (log.x[-1] - log.x[0]), 2) if len(log) else None,
        "landing_pitch_deg": _round(None if lp is None else np.rad2deg(lp), 2),
        "bad_landing": log.bad_landing,
        "crashed": log.crashed,
        "max_abs_torque_nm": _round(log.meta["max_abs_torque"], 2),
        "max_abs_voltage_v": _round(log.meta["max_abs_voltage"], 2),
        "speed_violations": log.meta.get("speed_violations"),
        "files": [str(npz), str(png), str(png.with_suffix(".pdf"))],
    }
    _print_json(summary)
    return 0


# ------------------------------------------------------------------------------------------ info
def _build_info(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc info`` (none)."""


def _run_info(args: argparse.Namespace) -> int:
    """Print the robot's facts (SI units) and library versions as JSON."""
    import mujoco
    import numpy as np
    import pinocchio

    from . import files, robot

    desc = robot.load_description()
    p = desc.params
    facts = {
        "robot": "Unitree A1 (example-robot-data URDF)",
        "urdf": str(robot.urdf_path()),
        "total_mass_kg": desc.total_mass,
        "legs": list(robot.LEGS),
        "joint_names": list(robot.JOINT_NAMES),
        "joint_position_limits_rad": {j.name: [j.lower, j.upper] for j in desc.joints if j.name in robot.JOINT_NAMES},
        "motor": {"rho_v_per_nm": p.rho, "sigma_v_s_per_rad": p.sigma, "gear_ratio": p.gear_ratio,
                  "torque_constant_nm_per_a": p.torque_constant, "winding_resistance_ohm": p.winding_resistance},
        "limits": {"torque_nm": p.torque_limit, "joint_speed_rad_s": p.joint_speed_limit,
                   "battery_voltage_v": p.battery_voltage},
        "versions": {"jumpilc": files.code_version(), "mujoco": mujoco.__version__,
                     "pinocchio": pinocchio.__version__, "numpy": np.__version__,
                     "python": sys.version.split()[0]},
    }
    _print_json(facts)
    return 0


# ------------------------------------------------------------------------------------------ ingest
def _nonnegative_float(text: str) -> float:
    """argparse type: a finite float >= 0."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (v >= 0 and v < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a number >= 0, got {text!r}")
    return v


def _build_ingest(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc ingest``."""
    p.add_argument("--mocap", type=Path, required=True, metavar="TAKE.csv", help="OptiTrack Motive CSV export")
    p.add_argument("--rigid-body", required=True, metavar="NAME", help="name of the robot's rigid body in the take")
    p.add_argument("--robot-log", type=Path, metavar="LOG.csv",
                   help="robot-side log CSV (time, q_/qd_/tau_<JOINT>, optional foot_force_<LEG>_z; "
                        "see jumpilc_core.mocap); without it joints and torques are zeros")
    p.add_argument("--up-axis", choices=("y", "z"), default="y",
                   help="Motive's vertical axis (default: %(default)s, Motive's default)")
    p.add_argument("--forward-axis", default="+x", metavar="AXIS",
                   help="Motive axis the robot faces: +x, -x, +z, -z (Y-up) or +x, -x, +y, -y (Z-up); "
                        "write a negative one as --forward-axis=-x (default: %(default)s)")
    p.add_argument("--max-gap-ms", type=_nonnegative_float, default=50.0, metavar="MS",
                   help="longest occlusion interpolated, in milliseconds (default: %(default)s ms)")
    p.add_argument("--offset-ms", type=float, default=0.0, metavar="MS",
                   help="MoCap time minus robot-log time, in milliseconds (default: %(default)s ms)")
    p.add_argument("--marker-to-com", type=float, nargs=3, default=(0.0, 0.0, 0.0), metavar=("X", "Y", "Z"),
                   help="rigid-body pivot to trunk CoM offset in metres, body frame x forward, y left, z up "
                        "(default: 0 0 0 m)")
    p.add_argument("--origin", choices=("none", "first", "first_xy"), default="none",
                   help="ground origin subtracted from positions: none, the first frame's position, or its "
                        "horizontal part (default: %(default)s)")
    p.add_argument("--out", type=Path, required=True, metavar="TRIAL.npz", help="trial log to write (.npz)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing --out file")


def _run_ingest(args: argparse.Namespace) -> int:
    """Read a MoCap take (+ robot log), write its hardware trial log atomically, print a JSON summary."""
    from . import mocap

    out: Path = args.out
    if out.exists() and not args.overwrite:
        raise FileExistsError(f"{out} exists; pass --overwrite to replace it")
    take = mocap.read_take(args.mocap, args.rigid_body, up_axis=args.up_axis, forward_axis=args.forward_axis,
                           max_gap_s=args.max_gap_ms / 1000.0, marker_to_com=tuple(args.marker_to_com),
                           origin=None if args.origin == "none" else args.origin)
    robot_log = mocap.read_robot_log(args.robot_log) if args.robot_log else None
    log = mocap.build_trial_log(take, robot_log, offset_s=args.offset_ms / 1000.0,
                                meta={"cli": "jumpilc ingest"})
    log.save(out, overwrite=args.overwrite)
    s = mocap.summarize(take, log)
    summary = {"source": "hardware", "frames": s["frames"], "dropped_frames": s["dropped_frames"],
               "rate_hz": s["rate_hz"], "duration_s": _round(s["duration_s"], 4), "dx_m": _round(s["dx_m"], 4) + 0.0,
               "dz_m": _round(s["dz_m"], 4) + 0.0, "pitch_deg": _round(s["pitch_deg"], 2) + 0.0,
               "takeoff_s": _round(s["takeoff_s"]), "touchdown_s": _round(s["touchdown_s"]),
               "samples": len(log), "robot_log": None if robot_log is None else str(args.robot_log),
               "out": str(out)}
    _print_json(summary)
    return 0


# ------------------------------------------------------------------------------------------ parser
Builder = Callable[[argparse.ArgumentParser], None]
Runner = Callable[[argparse.Namespace], int]

# ------------------------------------------------------------------------------------- reference
def _build_reference(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc reference``."""
    p.add_argument("--x", type=_positive_float, required=True, metavar="M",
                   help="forward jump distance of the trunk centre of mass, metres (e.g. 0.6)")
    p.add_argument("--z", type=_nonnegative_float, default=0.0, metavar="M",
                   help="height of the landing surface, metres (0: flat ground; > 0: a box) (default: %(default)s)")
    p.add_argument("--box-height", type=_nonnegative_float, default=None, metavar="M",
                   help="box height, metres, when it differs from --z (default: --z)")
    p.add_argument("--pitch", type=float, default=0.0, metavar="DEG",
                   help="final trunk pitch, degrees, positive nose-down (default: %(default)s)")
    p.add_argument("--flight", type=_positive_float, default=None, metavar="S",
                   help="flight phase length, seconds (default: the TO config's 0.4 s)")
    p.add_argument("--out", type=Path, required=True, metavar="FILE.npz",
                   help="reference file (+ FILE.json metadata); reused when its inputs are unchanged")
    p.add_argument("--verbose", action="store_true", help="show IPOPT's iteration log")


def _run_reference(args: argparse.Namespace) -> int:
    """Solve (or reuse) a jump reference by trajectory optimisation and print a JSON summary."""
    import dataclasses
    import math

    from . import to

    cfg = to.TOConfig()
    if args.flight is not None:
        cfg = dataclasses.replace(cfg, n_fl=int(round(args.flight / cfg.dt)))
    before = args.out.stat().st_mtime_ns if args.out.exists() else None
    ref = to.reference(args.x, args.z, box_height=args.box_height, pitch=math.radians(args.pitch), out=args.out,
                       config=cfg, verbose=args.verbose)
    cached = before is not None and args.out.stat().st_mtime_ns == before
    if cached:  # up to date: mark it so for make
        os.utime(args.out)
    m = ref.meta
    _print_json({"name": m["name"], "file": str(args.out), "status": m["status"], "iterations": m["iterations"],
                 "solve_s": _round(m["solve_s"]), "build_s": _round(m.get("build_s")),
                 "max_constraint_violation": float(max(m["checks"].values())),
                 "flight_s": _round(ref.n_fl * ref.dt), "takeoff_vz_mps": _round(ref.body[ref.n_dc + ref.n_sc, 4]),
                 "max_abs_torque_nm": _round(abs(ref.tau).max() / 2), "digest": m["digest"], "cached": cached})
    return 0


# ----------------------------------------------------------------------------------------- learn
def _ground_arg(text: str):
    """argparse type: 'hard', 'soft' or 'K,D' (N/m, N*s/m)."""
    from . import sim

    if text in ("hard", "soft"):
        return sim.Ground.named(text)
    try:
        k, d = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"ground must be hard, soft or K,D (N/m,N*s/m), got {text!r}") from None
    if k <= 0 or d < 0:
        raise argparse.ArgumentTypeError("ground stiffness must be > 0 and damping >= 0")
    return sim.Ground(k, d)


def _build_learn(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc learn``."""
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--reference", type=Path, metavar="REF.npz", help="start from a trajectory-optimised reference")
    src.add_argument("--skill", type=Path, metavar="SKILL.npz",
                     help="start from a learned skill (Stage III only, its joint reference reused)")
    p.add_argument("--target-x", type=_positive_float, required=True, metavar="M", help="forward jump distance, m")
    p.add_argument("--target-z", type=_nonnegative_float, default=0.0, metavar="M",
                   help="landing surface height, m (a box for z > 0) (default: %(default)s)")
    p.add_argument("--target-pitch", type=float, default=0.0, metavar="DEG",
                   help="final pitch, degrees, nose-down positive (default: %(default)s)")
    p.add_argument("--ground", type=_ground_arg, default="hard", metavar="hard|soft|K,D",
                   help="ground of the simulated plant (unknown to the learner) (default: hard)")
    p.add_argument("--payload-kg", type=_nonnegative_float, default=0.0, metavar="KG",
                   help="payload on the trunk, unknown to the learner (default: %(default)s)")
    p.add_argument("--planar", action="store_true", help="planar plant (x, z, pitch) instead of the 3D free base")
    p.add_argument("--method", choices=("proposed", "ilc-mpc", "pd-ilc"), default="proposed",
                   help="learning method: the three-stage ILC, or a baseline (jumpilc_core.baselines): ILC-MPC "
                        "(the same QP, one whole-trajectory window) or the PD-type joint-space ILC "
                        "(default: %(default)s)")
    p.add_argument("--pd-lp", type=_nonnegative_float, default=None, metavar="NM_PER_RAD",
                   help="PD-type ILC proportional learning gain (default: baselines.PDILCConfig)")
    p.add_argument("--pd-ld", type=_nonnegative_float, default=None, metavar="NMS_PER_RAD",
                   help="PD-type ILC derivative learning gain (default: baselines.PDILCConfig)")
    p.add_argument("--all-trials", action="store_true",
                   help="go on learning to --max-trials after the target is reached (comparison tables)")
    p.add_argument("--kp", type=_nonnegative_float, default=100.0, metavar="NM_PER_RAD",
                   help="joint PD stiffness of the low-level controller, N*m/rad (default: the paper's %(default)s)")
    p.add_argument("--kd", type=_nonnegative_float, default=2.0, metavar="NMS_PER_RAD",
                   help="joint PD damping, N*m*s/rad (default: the paper's %(default)s)")
    p.add_argument("--kp-stance", type=_nonnegative_float, default=None, metavar="NM_PER_RAD",
                   help="joint PD stiffness on legs in scheduled contact (default: --kp, as in the paper)")
    p.add_argument("--kd-stance", type=_nonnegative_float, default=None, metavar="NMS_PER_RAD",
                   help="joint PD damping on legs in scheduled contact (default: --kd)")
    p.add_argument("--qp-solver", choices=("clarabel", "osqp"), default="clarabel",
                   help="QP solver through qpsolvers (default: %(default)s)")
    p.add_argument("--qu", type=_positive_float, default=None, metavar="W",
                   help="force-change weight Q^u per 10 ms of force (default: 3e-6; the paper's value is 1e-5)")
    p.add_argument("--paper-literal", action="store_true",
                   help="the paper's QP as written: Q^u = 1e-5 per 1 ms sample, fixed joint reference, no "
                        "leg-workspace limits or stance trust region, errors at N as measured after an early "
                        "touch-down (see jumpilc_core.ilc; it does not converge on our plant)")
    p.add_argument("--max-trials", type=int, default=20, metavar="N", help="trial cap (default: %(default)s)")
    p.add_argument("--duration", type=_positive_float, default=1.5, metavar="S",
                   help="simulated length of each trial, s (default: %(default)s)")
    p.add_argument("--out", type=Path, required=True, metavar="RUN", help="run folder (resumed if it exists)")


def _run_learn(args: argparse.Namespace) -> int:
    """Learn a jump over simulated trials; one line per trial, a JSON summary last."""
    import dataclasses
    import math

    from tqdm import tqdm

    from . import ilc

    target = ilc.Target(args.target_x, args.target_z, math.radians(args.target_pitch))
    if args.reference is not None:
        start, cfg = ilc.Start.from_reference(args.reference), ilc.ILCConfig()
    else:
        start, cfg = ilc.Start.from_skill(args.skill), ilc.ILCConfig(stages="goal")
    cfg = dataclasses.replace(cfg, solver=args.qp_solver)
    if args.paper_literal:
        cfg = cfg.paper_literal()
    if args.qu is not None:
        cfg = dataclasses.replace(cfg, qu=args.qu)
    plant = ilc.plant_for(target, ground=args.ground, payload_kg=args.payload_kg,
                          mode="planar" if args.planar else "3d")
    bar = tqdm(total=args.max_trials, unit="trial", desc=f"learn {args.out.name}", file=sys.stderr,
               disable=not sys.stderr.isatty())

    def line(row):
        bar.update(1)
        qp = "-" if row["qp_solve_s"] is None else f"{row['qp_solve_s']:.2f} s"
        extra = ""
        if row.get("joint_err_rad") is not None:
            extra = "  joint err " + " ".join(f"{1e3 * v:.1f}" for v in row["joint_err_rad"]) + " mrad"
        tqdm.write(f"trial {row['k']:3d}  stage {row['stage'] if row['stage'] is not None else '-'}  e_x {row['e_x_cm']:+7.2f} cm  "
                   f"e_z {row['e_z_cm']:+7.2f} cm  e_theta {row['e_theta_deg']:+7.2f} deg  "
                   f"{'BAD LANDING  ' if row['bad_landing'] else ''}{'CRASH  ' if row['crashed'] else ''}"
                   f"{'update' if args.method == 'pd-ilc' else 'QP'} {qp}{extra}",
                   file=sys.stdout)

    from . import control

    gains = control.ControllerConfig(kp=args.kp, kd=args.kd, kp_stance=args.kp_stance, kd_stance=args.kd_stance)
    from . import baselines

    pd = baselines.PDILCConfig()
    pd = dataclasses.replace(pd, lp=pd.lp if args.pd_lp is None else args.pd_lp,
                             ld=pd.ld if args.pd_ld is None else args.pd_ld)
    summary = ilc.learn(start, target, args.out, plant, cfg, controller_config=gains, max_trials=args.max_trials,
                        duration=args.duration, method=args.method, on_trial=line,
                        pd_config=pd if args.method == "pd-ilc" else None, stop_when_reached=not args.all_trials)
    bar.close()
    last = summary["trials"][-1]
    _print_json({"run": str(args.out), "source": "simulation", "method": args.method,
                 "reached_at_trial": summary["reached_at_trial"], "trials": len(summary["trials"]),
                 "final_e_x_cm": _round(last["e_x_cm"], 2), "final_e_z_cm": _round(last["e_z_cm"], 2),
                 "final_e_theta_deg": _round(last["e_theta_deg"], 2),
                 "bad_landings": sum(r["bad_landing"] for r in summary["trials"]),
                 "crashes": sum(r["crashed"] for r in summary["trials"])})
    return 0


def _build_skill(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc skill``."""
    sub = p.add_subparsers(dest="skill_command", required=True, metavar="{export,simple}")
    ex = sub.add_parser("export", help="save a run's learned jump as a skill",
                        description="Save a run's learned force profile, joint reference and body trajectory.")
    ex.add_argument("run", type=Path, metavar="RUN", help="a learning run folder")
    ex.add_argument("--out", type=Path, required=True, metavar="SKILL.npz", help="skill file (+ .json)")
    si = sub.add_parser("simple", help="learn (or reuse) a cached simple jump: data/skills/NAME.npz",
                        description="Learn a simple forward jump from its TO reference (simulation, hard ground) "
                                    "into the skill cache, unless the cache already holds it for this code and "
                                    "these references.")
    si.add_argument("name", choices=("fwd40", "fwd60"), help="the simple jump")
    si.add_argument("--cache", type=Path, default=None, metavar="DIR", help="skill cache (default: data/skills)")
    si.add_argument("--max-trials", type=int, default=20, metavar="N",
                    help="trial cap of the learning run (default: %(default)s)")


def _run_skill(args: argparse.Namespace) -> int:
    """Export a skill from a run folder, or learn a cached simple jump."""
    from . import experiments, ilc

    if args.skill_command == "simple":
        experiments.show_progress(sys.stderr)
        path = experiments.cached_skill(args.name, args.max_trials, cache=args.cache or experiments.SKILLS)
    else:
        path = ilc.export_skill(args.run, args.out)
    meta = json.loads(path.with_suffix(".json").read_text())
    _print_json({"skill": str(path), "from_run": meta["from_run"], "trial": meta["trial"], "reached": meta["reached"],
                 "target": meta["target"]})
    return 0


def _build_sweep(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc sweep``."""
    p.add_argument("--skill", type=Path, required=True, metavar="SKILL.npz", help="the learned simple jump to start from")
    p.add_argument("--grid", type=Path, required=True, metavar="GRID.yaml",
                   help="targets and conditions: x_cm, z_cm, ground, payload_kg, max_trials (see data/grids/)")
    p.add_argument("--out", type=Path, required=True, metavar="SWEEP", help="sweep folder (resumed when rerun)")
    p.add_argument("--workers", type=int, default=2, metavar="N", help="local Dask workers (default: %(default)s)")
    p.add_argument("--scheduler", default=None, metavar="ADDR",
                   help="an existing Dask scheduler, e.g. tcp://10.0.0.5:8786 (default: a local cluster)")
    p.add_argument("--within", type=int, default=10, metavar="K",
                   help="trial budget of the reachable envelope (default: %(default)s)")
    p.add_argument("--figure", type=Path, default=None, metavar="PNG",
                   help="heat map (PNG + PDF; default: SWEEP/generalisation_map.png)")


def _run_sweep(args: argparse.Namespace) -> int:
    """A trials-to-target map over a grid of targets and conditions; JSON summary with the envelope."""
    from . import experiments, plots, sweep

    grids = sweep.load_grids(args.grid)
    if not args.skill.exists():
        raise FileNotFoundError(f"{args.skill}: no such skill (jumpilc skill export / jumpilc skill simple)")
    experiments.show_progress(sys.stderr)
    rows = sweep.sweep(args.skill, grids, args.out, workers=args.workers, scheduler=args.scheduler)
    png = plots.plot_generalisation_map(rows, args.figure or args.out / "generalisation_map.png",
                                        f"trials to target from {args.skill.stem} (MuJoCo simulation)")
    _print_json({"cells": len(rows), "reached": sum(1 for r in rows if r.get("reached_at")),
                 "errors": sum(1 for r in rows if r.get("error")), "csv": str(args.out / "generalisation_map.csv"),
                 "figure": str(png), "envelope": sweep.envelope(rows, args.within)})
    return 0


def _build_report(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc report``."""
    p.add_argument("--results", type=Path, default=Path("build/results"), metavar="DIR",
                   help="the notebooks' result files (default: %(default)s)")
    p.add_argument("--notebooks", type=Path, default=None, metavar="DIR",
                   help="executed notebooks, for the manifest (e.g. build/notebooks; default: no manifest)")
    p.add_argument("--figures", type=Path, default=Path("figures"), metavar="DIR",
                   help="where the tables, paper_vs_ours.md and manifest.json go (default: %(default)s)")


def _run_report(args: argparse.Namespace) -> int:
    """Tables I and II, paper_vs_ours.md and the manifest from the experiments' result files."""
    from . import report

    if not args.results.is_dir():
        raise FileNotFoundError(f"{args.results}: no results folder (run the notebooks first: make figures)")
    paths = report.write_all(args.results, args.figures, args.notebooks)
    _print_json({"written": [str(p) for p in paths]})
    return 0


def _build_mpc(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc mpc``."""
    p.add_argument("--reference", type=Path, required=True, metavar="REF.npz", help="TO reference to track")
    p.add_argument("--target-x", type=_positive_float, required=True, metavar="M", help="forward distance, m")
    p.add_argument("--target-z", type=_nonnegative_float, default=0.0, metavar="M",
                   help="landing surface height, m; a box is placed for z > 0 (default: %(default)s)")
    p.add_argument("--ground", type=_ground_arg, default="hard", metavar="hard|soft|K,D",
                   help="ground of the simulated plant (default: hard)")
    p.add_argument("--payload-kg", type=_nonnegative_float, default=0.0, metavar="KG",
                   help="payload on the trunk, unknown to the MPC (default: %(default)s)")
    p.add_argument("--period-ms", type=_positive_float, default=5.0, metavar="MS",
                   help="time between MPC calls in the 1 kHz loop (default: %(default)s)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder (trial log, summary)")


def _run_mpc(args: argparse.Namespace) -> int:
    """One jump with the SRB convex MPC in the loop; JSON summary line."""
    import dataclasses

    from . import ilc, mpc

    target = ilc.Target(args.target_x, args.target_z)
    plant = ilc.plant_for(target, ground=args.ground, payload_kg=args.payload_kg)
    cfg = dataclasses.replace(mpc.MPCConfig(), period_s=args.period_ms / 1e3)
    s = mpc.run(ilc.Start.from_reference(args.reference), target, args.out, plant, cfg)
    row = s["trials"][0]
    _print_json({"run": str(args.out), "source": "simulation", "method": "srb-mpc",
                 "reached": s["reached_at_trial"] is not None, "x_reached_cm": _round(row["x_cm_reached"], 2),
                 "e_x_cm": _round(row["e_x_cm"], 2), "e_z_cm": _round(row["e_z_cm"], 2),
                 "e_theta_deg": _round(row["e_theta_deg"], 2), "bad_landing": row["bad_landing"],
                 "mpc_solve_ms_median": _round(row["mpc_solve_ms"]["median"], 3),
                 "mpc_solve_ms_max": _round(row["mpc_solve_ms"]["max"], 3)})
    return 0


# -------------------------------------------------------------------------------- hw, surrogate
def _build_hw(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc hw``."""
    sub = p.add_subparsers(dest="hw_command", required=True, metavar="{init,next-trial}")
    i = sub.add_parser("init", help="create a hardware run and write trial 1's command files",
                       description="Create a hardware run folder; write trial 1's command (npz + 1 kHz CSV).")
    src = i.add_mutually_exclusive_group(required=True)
    src.add_argument("--reference", type=Path, metavar="REF.npz", help="start from a TO reference")
    src.add_argument("--skill", type=Path, metavar="SKILL.npz", help="start from a learned skill (Stage III only)")
    i.add_argument("--target-x", type=_positive_float, required=True, metavar="M", help="forward distance, m")
    i.add_argument("--target-z", type=_nonnegative_float, default=0.0, metavar="M",
                   help="landing surface height, m (default: %(default)s)")
    i.add_argument("--target-pitch", type=float, default=0.0, metavar="DEG", help="final pitch, degrees")
    i.add_argument("--out", type=Path, required=True, metavar="HWRUN", help="new hardware run folder")
    n = sub.add_parser("next-trial", help="ingest the pending trial's MoCap + robot log; write the next command",
                       description="Ingest the pending trial (Motive CSV + robot log), solve the ILC update from "
                                   "the log and write the next trial's command files and a PNG report.")
    n.add_argument("run", type=Path, metavar="HWRUN", help="hardware run folder")
    n.add_argument("--mocap", type=Path, required=True, metavar="TAKE.csv", help="Motive CSV export of the trial")
    n.add_argument("--robot-log", type=Path, default=None, metavar="LOG.csv", help="robot-side log CSV")
    n.add_argument("--rigid-body", default="Robot", metavar="NAME", help="rigid body name (default: %(default)s)")
    n.add_argument("--up-axis", choices=("y", "z"), default="y", help="Motive's up axis (default: %(default)s)")
    n.add_argument("--forward-axis", default="+x", metavar="AXIS",
                   help="the robot's forward axis in Motive's frame (default: %(default)s)")


def _run_hw(args: argparse.Namespace) -> int:
    """Hardware loop: init or next-trial; one JSON line."""
    import math

    from . import hardware, ilc

    if args.hw_command == "init":
        start = ilc.Start.from_reference(args.reference) if args.reference else ilc.Start.from_skill(args.skill)
        target = ilc.Target(args.target_x, args.target_z, math.radians(args.target_pitch))
        hardware.init(args.out, start, target)
        _print_json({"run": str(args.out), "next_command": str(args.out / "commands" / "trial_001.csv"),
                     "target": target.to_dict()})
        return 0
    row = hardware.next_trial(args.run, args.mocap, args.robot_log, args.rigid_body, up_axis=args.up_axis,
                              forward_axis=args.forward_axis)
    k = hardware.pending_trial(args.run)
    _print_json({**{key: (_round(v, 3) if isinstance(v, float) else v) for key, v in row.items()},
                 "next_command": None if k is None else str(args.run / "commands" / f"trial_{k:03d}.csv")})
    return 0


def _build_surrogate(p: argparse.ArgumentParser) -> None:
    """Arguments of ``jumpilc surrogate``."""
    sub = p.add_subparsers(dest="surrogate_command", required=True, metavar="{run-trial,loop}")
    r = sub.add_parser("run-trial", help="execute a hardware run's pending command in simulation",
                       description="Play the robot: execute HWRUN's pending command on a simulated A1 and write "
                                   "the Motive CSV and robot log it would produce (simulation, not hardware).")
    r.add_argument("run", type=Path, metavar="HWRUN", help="hardware run folder")
    r.add_argument("--ideal", action="store_true",
                   help="the nominal robot on hard ground with clean MoCap instead of the mis-modelled surrogate")
    r.add_argument("--seed", type=int, default=0, help="MoCap noise seed (default: %(default)s)")
    lp = sub.add_parser("loop", help="alternate surrogate trials and hw next-trial until reached",
                        description="Run a hardware run end to end on the simulated surrogate: execute the pending "
                                    "command, ingest its Motive CSV and robot log, write the next command; repeat "
                                    "until the target is reached or --max-trials trials are ingested (resumable).")
    lp.add_argument("run", type=Path, metavar="HWRUN", help="hardware run folder (from jumpilc hw init)")
    lp.add_argument("--max-trials", type=int, default=20, metavar="N", help="trial cap (default: %(default)s)")
    lp.add_argument("--ideal", action="store_true", help="the nominal robot (see run-trial)")
    lp.add_argument("--seed", type=int, default=0, help="MoCap noise seed (default: %(default)s)")


def _run_surrogate(args: argparse.Namespace) -> int:
    """Run the pending trial on the simulated surrogate; print the files written."""
    from . import hardware

    sur = hardware.Surrogate.ideal() if args.ideal else hardware.Surrogate()
    if args.surrogate_command == "loop":
        def line(row):
            print(f"trial {row['k']:3d}  stage {row['stage']}  e_x {row['e_x_cm']:+7.2f} cm  e_z {row['e_z_cm']:+7.2f} cm  "
                  f"e_theta {row['e_theta_deg']:+7.2f} deg{'  BAD LANDING' if row['bad_landing'] else ''}"
                  f"  (surrogate, simulation)", file=sys.stderr, flush=True)

        s = hardware.surrogate_loop(args.run, args.max_trials, sur, seed=args.seed, on_trial=line)
        last = s["trials"][-1] if s["trials"] else {}
        _print_json({"run": str(args.run), "source": "simulation (surrogate)", "reached_at_trial": s["reached_at_trial"],
                     "trials": len(s["trials"]), "bad_landings": sum(r["bad_landing"] for r in s["trials"]),
                     "final_e_x_cm": _round(last.get("e_x_cm"), 2), "final_e_z_cm": _round(last.get("e_z_cm"), 2),
                     "final_e_theta_deg": _round(last.get("e_theta_deg"), 2)})
        return 0
    take, rlog = hardware.surrogate_run_trial(args.run, sur, seed=args.seed)
    _print_json({"source": "simulation", "surrogate": "ideal" if args.ideal else "mis-modelled", "mocap": str(take),
                 "robot_log": str(rlog)})
    return 0


COMMANDS: dict[str, tuple[Builder, Runner, str]] = {
    "demo": (_build_demo, _run_demo,
             "simulate one hand-set jump (MuJoCo), save the trial log (.npz) and its plot (.png/.pdf)"),
    "info": (_build_info, _run_info, "print robot facts (mass kg, joints, motor model, limits) and versions as JSON"),
    "reference": (_build_reference, _run_reference,
                  "trajectory-optimise a jump reference (CasADi + IPOPT) into data/references/NAME.npz"),
    "learn": (_build_learn, _run_learn, "learn a jump's force profile over simulated trials (three-stage ILC)"),
    "skill": (_build_skill, _run_skill, "export a learned jump as a skill for simple-to-hard transfer"),
    "sweep": (_build_sweep, _run_sweep, "trials-to-target map over a grid of targets and conditions (Dask)"),
    "report": (_build_report, _run_report, "Tables I and II, paper_vs_ours.md and the figures manifest from results"),
    "mpc": (_build_mpc, _run_mpc, "one jump with the SRB convex MPC baseline tracking a TO reference"),
    "hw": (_build_hw, _run_hw, "file-driven hardware learning loop (init, next-trial)"),
    "surrogate": (_build_surrogate, _run_surrogate, "play the robot in simulation for a hardware run (run-trial, loop)"),
    "ingest": (_build_ingest, _run_ingest,
               "convert an OptiTrack Motive CSV take (+ robot log) into a hardware trial log (.npz); JSON summary"),
}
"""Sub-commands: name -> (argument builder, runner, one-line help)."""


def build_parser() -> argparse.ArgumentParser:
    """The ``jumpilc`` argument parser with every sub-command of :data:`COMMANDS`."""
    parser = argparse.ArgumentParser(
        prog=PROG, description="Iterative learning control for quadruped target jumping (simulation tools). "
                               "Units: SI inside files; cm and degrees in plots and summaries.")
    parser.add_argument("--debug", action="store_true", help="show the full traceback when a command fails")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, (build, run, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        build(p)
        p.set_defaults(_run=run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the ``jumpilc`` command line with ``argv`` (default: ``sys.argv[1:]``); return the exit code."""
    args = build_parser().parse_args(argv)  # exits 2 on invalid arguments, 0 on --help
    try:
        return int(args._run(args) or 0)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # noqa: BLE001 - reported as one line; --debug re-raises
        if args.debug:
            raise
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 1
