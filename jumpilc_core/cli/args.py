"""Argument validation and the argument groups that several ``jumpilc`` sub-commands share.

:func:`number` builds every numeric argparse ``type``; the ``add_*`` functions declare a group of
options once (names, defaults, metavars, help) for every sub-command that takes them. Nothing
heavy is imported here: :func:`ground` imports the simulation module only when it converts a value.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path

QP_SOLVERS = ("piqp", "clarabel", "osqp")
"""``--qp-solver`` choices, the default first: :data:`jumpilc_core.ilc.solve.SOLVERS` and ``ILCConfig.solver``, named
here so that building the parser imports no numerical module (tests/test_cli.py checks they agree)."""


def _bound_text(kind: type, minimum: float | int, inclusive: bool) -> str:
    """The accepted range in words, e.g. 'a positive number' or 'an integer >= 1'."""
    noun = "an integer" if kind is int else "a number"
    if minimum == 0 and not inclusive:
        return f"a positive {noun.split()[-1]}"
    return f"{noun} {'>=' if inclusive else '>'} {minimum:g}"


def number(kind: type = float, minimum: float | int | None = None, minimum_inclusive: bool = True,
           finite: bool = True) -> Callable[[str], float | int]:
    """An argparse ``type``: parse the text as ``kind`` (``float`` or ``int``) and check its range.

    Rejects, with :class:`argparse.ArgumentTypeError` naming the value (argparse adds the option's
    name and exits 2): text that is not a ``kind``, NaN and +-inf when ``finite``, and values below
    ``minimum`` (or equal to it unless ``minimum_inclusive``). Parsing is ``kind(text)``, so every
    value accepted by a bare ``type=float``/``type=int`` in range parses to the same number.
    """
    if kind not in (float, int):
        raise TypeError(f"number(): kind must be float or int, not {kind!r}")
    noun = "an integer" if kind is int else "a number"
    bound = None if minimum is None else _bound_text(kind, minimum, minimum_inclusive)

    def parse(text: str) -> float | int:
        """Convert and check one command-line value (see :func:`number`)."""
        try:
            value = kind(text)
        except (TypeError, ValueError):
            raise argparse.ArgumentTypeError(f"not {noun}: {text!r}") from None
        if finite and not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
        if minimum is not None and not (value >= minimum if minimum_inclusive else value > minimum):
            raise argparse.ArgumentTypeError(f"must be {bound}, got {text!r}")
        return value

    parse.__name__ = bound or ("integer" if kind is int else "finite number" if finite else "number")
    return parse


FINITE = number()
"""Any finite float."""
POSITIVE = number(minimum=0, minimum_inclusive=False)
"""A finite float > 0."""
NONNEGATIVE = number(minimum=0)
"""A finite float >= 0."""
COUNT = number(int, minimum=1)
"""An integer >= 1 (trial caps, worker counts, trial budgets)."""
SEED = number(int, minimum=0)
"""An integer >= 0 (NumPy seeds are non-negative)."""


def ground(text: str):
    """argparse type: 'hard', 'soft' or 'K,D' (finite N/m > 0, N*s/m >= 0) -> :class:`jumpilc_core.model.world.Ground`."""
    from ..model import world

    if text in ("hard", "soft"):
        return world.Ground.named(text)
    try:
        k, d = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"ground must be hard, soft or K,D (N/m,N*s/m), got {text!r}") from None
    if not (math.isfinite(k) and math.isfinite(d)):
        raise argparse.ArgumentTypeError(f"ground stiffness and damping must be finite numbers, got {text!r}")
    if k <= 0 or d < 0:
        raise argparse.ArgumentTypeError("ground stiffness must be > 0 and damping >= 0")
    return world.Ground(k, d)


# ------------------------------------------------------------------------------------ shared groups
def add_out_arg(p: argparse.ArgumentParser, metavar: str, help: str) -> None:
    """The required ``--out`` path (its meaning, hence metavar and help, is the command's)."""
    p.add_argument("--out", type=Path, required=True, metavar=metavar, help=help)


def add_start_args(p: argparse.ArgumentParser, required: bool = True) -> None:
    """Where learning starts: ``--reference REF.npz`` or ``--skill SKILL.npz`` (exactly one if ``required``)."""
    src = p.add_mutually_exclusive_group(required=required)
    src.add_argument("--reference", type=Path, metavar="REF.npz", help="start from a trajectory-optimised reference")
    src.add_argument("--skill", type=Path, metavar="SKILL.npz",
                     help="start from a learned skill (Stage III only; what it transfers: --transfer)")
    p.add_argument("--transfer", choices=("correction", "skill"), default=None,
                   help="from a skill: 'correction', its learned correction on the target's own TO reference "
                        "(solved once into build/references/ when data/references/ has none); 'skill', the skill's "
                        "own command, the paper's (default: the tuning set's choice, ILCConfig.transfer)")
    add_other_robot_arg(p)
    add_robot_arg(p, builds=False)


ROBOT_CHOICES = ("a1", "go1", "go2")
"""``--robot`` values (:data:`jumpilc_core.model.robot.ROBOTS`; repeated here so that ``--help`` imports nothing heavy)."""


def add_robot_arg(p: argparse.ArgumentParser, builds: bool = True) -> None:
    """``--robot a1|go1|go2``. ``builds``: the command builds that robot's model (default a1); else the robot
    comes from the reference or skill, and ``--robot`` checks it (an error naming both if they differ)."""
    if builds:
        p.add_argument("--robot", choices=ROBOT_CHOICES, default="a1",
                       help="robot model (URDF + jumpilc_core/resources/ROBOT.json) (default: %(default)s)")
    else:
        p.add_argument("--robot", choices=ROBOT_CHOICES, default=None,
                       help="the robot the reference or skill must be for (default: the one it records)")


def add_other_robot_arg(p: argparse.ArgumentParser) -> None:
    """``--allow-other-robot``: use a reference whose recorded robot differs from the one in use."""
    p.add_argument("--allow-other-robot", action="store_true",
                   help="use a reference made for another robot (its recorded robot parameters differ from ours; "
                        "an error otherwise)")


def add_target_args(p: argparse.ArgumentParser, pitch: bool = True) -> None:
    """The jump target: ``--target-x`` (required), ``--target-z`` and, if ``pitch``, ``--target-pitch``."""
    p.add_argument("--target-x", type=POSITIVE, required=True, metavar="M", help="forward jump distance, m")
    p.add_argument("--target-z", type=NONNEGATIVE, default=0.0, metavar="M",
                   help="landing surface height, m (a box for z > 0) (default: %(default)s)")
    if pitch:
        p.add_argument("--target-pitch", type=FINITE, default=0.0, metavar="DEG",
                       help="final pitch, degrees, nose-down positive (default: %(default)s)")


def add_ground_args(p: argparse.ArgumentParser, unknown_to: str = "the learner") -> None:
    """The simulated plant's conditions: ``--ground`` and ``--payload-kg``, both hidden from ``unknown_to``."""
    p.add_argument("--ground", type=ground, default="hard", metavar="hard|soft|K,D",
                   help=f"ground of the simulated plant (unknown to {unknown_to}) (default: hard)")
    p.add_argument("--payload-kg", type=NONNEGATIVE, default=0.0, metavar="KG",
                   help=f"payload on the trunk, unknown to {unknown_to} (default: %(default)s)")


def add_controller_args(p: argparse.ArgumentParser) -> None:
    """The low-level controller: PD gains ``--kp``, ``--kd``; ``--swing-lead``."""
    p.add_argument("--kp", type=NONNEGATIVE, default=100.0, metavar="NM_PER_RAD",
                   help="joint PD stiffness of the low-level controller, N*m/rad (default: the paper's %(default)s)")
    p.add_argument("--kd", type=NONNEGATIVE, default=2.0, metavar="NMS_PER_RAD",
                   help="joint PD damping, N*m*s/rad (default: the paper's %(default)s)")
    p.add_argument("--swing-lead", type=NONNEGATIVE, default=None, metavar="S",
                   help="end the flight's leg swing this long before the scheduled touch-down and hold the landing "
                        "posture (jumpilc_core.control; default: the tuning set's choice, ControllerConfig's)")


def add_solver_args(p: argparse.ArgumentParser) -> None:
    """The ILC's QP: ``--qp-solver``, ``--formulation``, ``--qu`` and ``--paper-literal``."""
    p.add_argument("--qp-solver", choices=QP_SOLVERS, default=QP_SOLVERS[0],
                   help="the learner's QP solver, each on a bounded iteration budget (jumpilc_core.ilc.solve; "
                        "default: %(default)s)")
    p.add_argument("--formulation", choices=("knots", "1ms"), default="knots",
                   help="the update's QP on the reference's 10 ms knot grid (jumpilc_core.ilc.knots: 5-6x faster than "
                        "the 1 ms QP, forces within 40 N of its optimum on the tuning set; the 1 ms QP where it finds no "
                        "checked solution) or at 1 ms (the reference formulation); --paper-literal uses 1 ms "
                        "(default: %(default)s)")
    p.add_argument("--qu", type=POSITIVE, default=None, metavar="W",
                   help="force-change weight Q^u per 1 ms force sample, the same unit with or without "
                        "--paper-literal (default: ILCConfig.qu, chosen on the tuning set of jumpilc_core.experiments.tuning; "
                        "with --paper-literal the paper's 1e-5)")
    p.add_argument("--paper-literal", action="store_true",
                   help="the paper's method as written: its QP at 1 ms with Q^u = 1e-5 per 1 ms sample, its "
                        "stages 5 / 5, a fixed joint reference, no leg-workspace rows or stance trust region, errors "
                        "at N as measured after an early touch-down, no velocity change for a moved target, no goal "
                        "gain or history correction, no band relaxation and no solver fallback (where that QP is "
                        "infeasible the run says so and stops), from a skill the skill's own command, and the "
                        "paper's low-level controller (no swing lead unless --swing-lead); every field's reading: "
                        "jumpilc_core.ilc.config.PAPER_READING, jumpilc_core.control.controller.PAPER_READING")


def add_trial_cap_arg(p: argparse.ArgumentParser, what: str = "trial cap") -> None:
    """``--max-trials N`` (an integer >= 1, default 20), described as ``what``."""
    p.add_argument("--max-trials", type=COUNT, default=20, metavar="N", help=f"{what} (default: %(default)s)")


def add_motive_axes_args(p: argparse.ArgumentParser) -> None:
    """How a Motive take is oriented: ``--up-axis`` and ``--forward-axis``."""
    p.add_argument("--up-axis", choices=("y", "z"), default=None,
                   help="the capture's vertical axis (default: y for a Motive CSV, Motive's default; for a C3D the "
                        "axis its POINT:Y_SCREEN names, else z)")
    p.add_argument("--forward-axis", default="+x", metavar="AXIS",
                   help="Motive axis the robot faces: +x, -x, +z, -z (Y-up) or +x, -x, +y, -y (Z-up); "
                        "write a negative one as --forward-axis=-x (default: %(default)s)")


def offset_ms(text: str) -> float | str:
    """``--offset-ms``: "auto" or a finite number of milliseconds."""
    if text.strip().lower() == "auto":
        return "auto"
    return FINITE(text)


def add_take_options(p: argparse.ArgumentParser) -> None:
    """How a take and a robot log are read and aligned: axes, gaps, clock offset, marker offset, origin, bag topics."""
    add_motive_axes_args(p)
    add_bag_options(p)
    p.add_argument("--max-gap-ms", type=NONNEGATIVE, default=50.0, metavar="MS",
                   help="longest occlusion interpolated, in milliseconds (default: %(default)s ms)")
    p.add_argument("--offset-ms", type=offset_ms, default=None, metavar="MS|auto",
                   help="MoCap time minus robot-log time, in milliseconds (clocks synchronised otherwise: PTP, a "
                        "shared trigger; 0 when they are one). Default (or 'auto'): found from the data (the rear "
                        "legs' kinematics against the MoCap height during stance), applied and stated; refused "
                        "when the data cannot settle it to the clock tolerance (jumpilc_core.io.mocap.clock)")
    p.add_argument("--marker-to-com", "--marker-offset", dest="marker_to_com", type=FINITE, nargs=3,
                   default=(0.0, 0.0, 0.0), metavar=("X", "Y", "Z"),
                   help="rigid-body pivot (trunk marker) to trunk CoM offset in metres, body frame x forward, y left, "
                        "z up (default: 0 0 0 m)")
    p.add_argument("--origin", choices=("none", "first", "first_xy"), default="none",
                   help="ground origin subtracted from positions: none, the first frame's position, or its "
                        "horizontal part (default: %(default)s)")


def add_bag_options(p: argparse.ArgumentParser) -> None:
    """The topics a robot log in a ROS 2 bag is read from (``jumpilc_core.io.mocap.ros2_bag``)."""
    p.add_argument("--joint-topic", default="/joint_states", metavar="TOPIC",
                   help="bag robot log: the sensor_msgs/JointState topic of the joints (default: %(default)s)")
    p.add_argument("--command-topic", default="/joint_commands", metavar="TOPIC",
                   help="bag robot log: the JointState topic whose effort is the commanded torque, if recorded "
                        "(default: %(default)s)")
    p.add_argument("--foot-force-prefix", default="/foot_force", metavar="PREFIX",
                   help="bag robot log: PREFIX/<LEG> geometry_msgs/WrenchStamped topics of the foot forces, if "
                        "recorded (default: %(default)s)")


def bag_options(args: argparse.Namespace) -> dict:
    """The keyword arguments of :func:`jumpilc_core.io.mocap.read_bag` from :func:`add_bag_options`' arguments."""
    return {"joint_topic": args.joint_topic, "command_topic": args.command_topic,
            "foot_force_prefix": args.foot_force_prefix}


def take_read_options(args: argparse.Namespace) -> dict:
    """The keyword arguments of :func:`jumpilc_core.io.mocap.read_take_file` from :func:`add_take_options`' arguments."""
    return {"up_axis": args.up_axis, "forward_axis": args.forward_axis, "max_gap_s": args.max_gap_ms / 1000.0,
            "marker_to_com": tuple(args.marker_to_com), "origin": None if args.origin == "none" else args.origin}


def offset_seconds(args: argparse.Namespace) -> float | str | None:
    """``--offset-ms`` as :func:`jumpilc_core.io.mocap.build_trial_log` takes it: None, "auto" or seconds."""
    return args.offset_ms if args.offset_ms in (None, "auto") else args.offset_ms / 1000.0
