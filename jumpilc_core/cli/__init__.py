"""The ``jumpilc`` command line: ``jumpilc <command> [options]``; ``jumpilc <command> --help`` documents each.

Layout: :mod:`.args` holds the argument validator :func:`~.args.number` and the option groups that
several commands share (target, start, ground, solver, trial cap, ...); the commands live in
:mod:`.simulation` (demo, info, reference, learn, mpc, skill), :mod:`.hardware_loop` (ingest, hw,
surrogate), :mod:`.results` (sweep, report, site, clean-runs, diagnose) and :mod:`.video` (video).

Adding a command: write ``build_<name>(parser)`` that declares its arguments (with the shared
groups of :mod:`.args` where they apply) and ``run_<name>(args)`` that does the work and returns an
exit code, then add ``"<name>": (build_<name>, run_<name>, help)`` to :data:`COMMANDS`. Heavy
modules (MuJoCo, Pinocchio, numba) are imported inside the ``run_*`` functions so that ``--help``
stays fast.

Exit codes: 0 success, 1 a command failed (``jumpilc: error: <message>`` on stderr; ``--debug``
shows the traceback), 2 invalid arguments (argparse).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable

from .args import number
from .hardware_loop import build_hw, build_ingest, build_surrogate, run_hw, run_ingest, run_surrogate
from .results import (build_clean_runs, build_diagnose, build_report, build_site, build_sweep, run_clean_runs,
                      run_diagnose, run_report, run_site, run_sweep)
from .simulation import (build_demo, build_info, build_learn, build_mpc, build_reference, build_skill, run_demo,
                         run_info, run_learn, run_mpc, run_reference, run_skill)
from .video import build_video, run_video

__all__ = ["COMMANDS", "PROG", "build_parser", "main", "number"]

PROG = "jumpilc"

Builder = Callable[[argparse.ArgumentParser], None]
Runner = Callable[[argparse.Namespace], int]

COMMANDS: dict[str, tuple[Builder, Runner, str]] = {
    "demo": (build_demo, run_demo,
             "simulate one hand-set jump (MuJoCo), save the trial log (.npz) and its plot (.png/.pdf)"),
    "info": (build_info, run_info, "print robot facts (mass kg, joints, motor model, limits) and versions as JSON"),
    "reference": (build_reference, run_reference,
                  "trajectory-optimise a jump reference (CasADi + IPOPT) into data/references/NAME.npz"),
    "learn": (build_learn, run_learn, "learn a jump's force profile over simulated trials (three-stage ILC)"),
    "skill": (build_skill, run_skill, "export a learned jump as a skill for simple-to-hard transfer"),
    "sweep": (build_sweep, run_sweep, "trials-to-target map over a grid of targets and conditions (Dask)"),
    "report": (build_report, run_report, "Tables I and II, paper_vs_ours.md and the figures manifest from results"),
    "site": (build_site, run_site, "the paper's companion: a page per paper figure and table, and the executed notebooks as pages"),
    "clean-runs": (build_clean_runs, run_clean_runs,
                   "remove the run folders of other code versions (build/experiments/*/code-<key>, all but the current)"),
    "diagnose": (build_diagnose, run_diagnose,
                 "why a learning run ends where it does: what each update asked of the body at N, what the next "
                 "trial did, and the cause of each component still outside its tolerance"),
    "mpc": (build_mpc, run_mpc, "one jump with the SRB convex MPC baseline tracking a TO reference"),
    "hw": (build_hw, run_hw, "file-driven hardware learning loop (init, next-trial)"),
    "surrogate": (build_surrogate, run_surrogate, "play the robot in simulation for a hardware run (run-trial, loop)"),
    "ingest": (build_ingest, run_ingest,
               "convert an OptiTrack Motive CSV take (+ robot log) into a hardware trial log (.npz); JSON summary"),
    "video": (build_video, run_video,
              "render trials of a run folder as an MP4 (MuJoCo offscreen; the target and the trial drawn)"),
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
    if argv is None:  # a process of its own: restart it with the pinned start environment if it lacks it
        from .. import determinism

        determinism.reexec_if_unpinned()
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
