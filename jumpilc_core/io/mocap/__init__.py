"""Hardware trials: OptiTrack Motive CSV exports + the robot's own log -> :class:`~jumpilc_core.io.trial_log.TrialLog`.

Design
------
* :func:`read_take` parses one Motive CSV export with the :mod:`csv` module, selects one rigid body
  by name, converts units and axes to the project's convention, repairs short occlusions and
  returns a :class:`MocapTake` (frozen) on the export's own frame grid (e.g. 120 Hz).
* :func:`resample` puts a take on a uniform grid (1 kHz by default: positions linear,
  orientations slerp); :func:`take_velocities` differentiates it (central differences);
  :func:`filtered_velocities` (what :func:`build_trial_log` uses) is a Savitzky-Golay derivative on
  the take's own samples (25 ms quadratic, about 40 Hz bandwidth; issue #15).
* :func:`read_robot_log` parses the robot-side CSV (joints, torques, foot forces; columns below)
  into a :class:`RobotLog`; :func:`align` interpolates it onto the MoCap time line (overlap only).
* :func:`build_trial_log` builds the same :class:`~jumpilc_core.io.trial_log.TrialLog` the simulator
  writes, with ``meta["source"] = "hardware"``. Take-off and touch-down come from the robot's foot
  forces (TrialLog's own detection); without foot forces they come from :func:`detect_flight`, a
  ballistic-segment detector on the vertical CoM trajectory.
* Every parsing problem raises :class:`MotiveCsvError` (Motive file) or :class:`RobotLogError`
  (robot log), both :class:`ValueError`, whose message is ``<file>:<line>: <what is wrong>`` with
  the 1-based physical line number of the file (``<file>: ...`` when no single line is at fault).
  Nothing here holds global state.

The file formats (Motive CSV layout, the exact axis mapping, the robot-side log's columns): ``docs/hardware_files.md``.

Modules
-------
* :mod:`.csvfile` -- the errors and line-numbered CSV reading shared by both readers;
* :mod:`.rotations` -- quaternion helpers, :func:`euler_to_quat`, :func:`pitch_from_quat`, :func:`axis_mapping`;
* :mod:`.motive_header` -- the header stage of :func:`read_take` (metadata, header rows, a rigid body's columns);
* :mod:`.motive` -- :class:`MocapTake` and :func:`read_take` with its stages (frame grid, axis
  mapping, gap filling, offsets);
* :mod:`.timeline` -- :func:`resample`, :func:`take_velocities`;
* :mod:`.flight` -- :class:`FlightEvents`, :func:`vertical_acceleration`, :func:`detect_flight`;
* :mod:`.robot_log` -- :class:`RobotLog`, :func:`read_robot_log`, :func:`write_robot_log`;
* :mod:`.ingest` -- :func:`align`, :func:`build_trial_log`, :func:`summarize`;
* :mod:`.writer` -- :func:`write_take`;
* :mod:`.c3d` -- :func:`read_c3d`, :func:`write_c3d` (C3D marker files: Vicon, Qualisys);
* :mod:`.ros2_bag` -- :func:`read_bag`, :func:`write_bag` (robot logs in ROS 2 bags, ``rosbags``);
* :mod:`.formats` -- :func:`read_take_file`, :func:`read_robot_log_file`: the reader by the file's format;
* :mod:`.plausibility` -- :func:`check_take`, :func:`check_robot_log`: what a file claims against what the
  robot can do;
* :mod:`.clock` -- the robot log's clock against the MoCap's.

Everything is re-exported here: use ``from jumpilc_core.io import mocap`` and ``mocap.<name>``.
"""

from .csvfile import CsvFormatError, MotiveCsvError, RobotLogError
from .flight import GRAVITY, FlightEvents, detect_flight, vertical_acceleration
from .motive import MocapTake, read_take
from .motive_header import LENGTH_UNITS
from .robot_log import RobotLog, read_robot_log, write_robot_log
from .rotations import FORWARD_AXES, ROTATION_ORDERS, UP_AXES, axis_mapping, euler_to_quat, pitch_from_quat
from .timeline import filtered_velocities, resample, take_velocities
from .ingest import align, build_trial_log, summarize
from .writer import write_take
from . import clock
from .c3d import C3dError, read_c3d, write_c3d
from .ros2_bag import BAG_TOPICS, BagError, read_bag, write_bag
from .formats import read_robot_log_file, read_take_file
from .plausibility import ImplausibleInput, check_robot_log, check_take

__all__ = [
    "CsvFormatError", "MotiveCsvError", "RobotLogError",
    "MocapTake", "RobotLog", "FlightEvents",
    "GRAVITY", "ROTATION_ORDERS", "LENGTH_UNITS", "UP_AXES", "FORWARD_AXES",
    "euler_to_quat", "pitch_from_quat", "axis_mapping",
    "read_take", "resample", "take_velocities", "filtered_velocities", "vertical_acceleration", "detect_flight",
    "read_robot_log", "write_robot_log", "align", "build_trial_log", "summarize", "write_take",
    "clock", "C3dError", "read_c3d", "write_c3d", "BAG_TOPICS", "BagError", "read_bag", "write_bag",
    "read_robot_log_file", "read_take_file", "ImplausibleInput", "check_robot_log", "check_take",
]
