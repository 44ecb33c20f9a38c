"""Which reader a take or a robot log goes to, by its format: Motive CSV or C3D; robot-log CSV or ROS 2 bag.

* A take: ``.c3d`` -> :func:`~jumpilc_core.io.mocap.c3d.read_c3d`; anything else -> the Motive CSV reader
  (:func:`~jumpilc_core.io.mocap.read_take`).
* A robot log: a folder (a ROS 2 bag: ``metadata.yaml`` with ``.db3`` or ``.mcap`` storage), an ``.mcap`` or
  ``.db3`` file -> :func:`~jumpilc_core.io.mocap.ros2_bag.read_bag` (``log_kw``: its topics); anything
  else -> the robot-log CSV reader (:func:`~jumpilc_core.io.mocap.read_robot_log`).

Each reader returns the same :class:`MocapTake` or :class:`RobotLog`, so one trial log is built from any
pair (:func:`~jumpilc_core.io.mocap.build_trial_log`).
"""

from __future__ import annotations

from pathlib import Path

from .c3d import read_c3d
from .motive import MocapTake, read_take
from .robot_log import RobotLog, read_robot_log
from .ros2_bag import read_bag

BAG_SUFFIXES = (".mcap", ".db3")


def take_format(path: str | Path) -> str:
    """"C3D" or "Motive CSV", from the file name."""
    return "C3D" if Path(path).suffix.lower() == ".c3d" else "Motive CSV"


def robot_log_format(path: str | Path) -> str:
    """"ROS 2 bag" (a folder, .mcap or .db3) or "robot-log CSV"."""
    p = Path(path)
    return "ROS 2 bag" if p.is_dir() or p.suffix.lower() in BAG_SUFFIXES else "robot-log CSV"


def read_take_file(path: str | Path, rigid_body: str, *, up_axis: str | None = None, **kw) -> MocapTake:
    """The take at ``path`` by its format; ``up_axis`` None is the format's default (Motive: y; C3D: the file's)."""
    if take_format(path) == "C3D":
        return read_c3d(path, rigid_body, up_axis=up_axis, **kw)
    return read_take(path, rigid_body, up_axis=up_axis or "y", **kw)


def read_robot_log_file(path: str | Path, **log_kw) -> RobotLog:
    """The robot log at ``path`` by its format (``log_kw``: a bag's topics; a CSV takes none)."""
    if robot_log_format(path) == "ROS 2 bag":
        return read_bag(path, **log_kw)
    return read_robot_log(path)
