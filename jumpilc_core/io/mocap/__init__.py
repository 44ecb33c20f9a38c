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

Motive CSV layout (format 1.23; 1.25 adds the ``Parent`` row)
-------------------------------------------------------------
::

    Format Version,1.23,Take Name,...,Capture Frame Rate,120.000000,Export Frame Rate,120.000000,...,
        Rotation Type,Quaternion,Length Units,Meters,Coordinate Space,Global      <- key/value pairs
    (blank line)
    ,Type,Rigid Body,...,Rigid Body Marker,...,Marker,...                         <- object kind
    ,Name,RigidBody,...,"RigidBody:Marker1",...                                   <- object name (may be quoted)
    ,ID,38A5CB7D...,...                                                           <- object id
    ,Parent,...                                                                   <- format 1.25 only
    ,,Rotation,Rotation,Rotation,Rotation,Position,Position,Position,Mean Marker Error,...  <- component
    Frame,Time (Seconds),X,Y,Z,W,X,Y,Z,,...                                       <- axis
    0,0.000000,-0.014014,-0.708181,0.013051,-0.705771,0.129793,0.043968,1.051117,0.000105,...

Header rows are found by content, not by position: the ``Type``/``Name``/``ID``/``Parent`` rows by
their second cell, the axis row by its first two cells (``Frame``, ``Time (Seconds)``), the
component row as the row just above it. The axis row may carry extra columns (e.g. ``TimeCode``)
between the time and the data columns; columns are identified by (Type, Name, component, axis)
so their order does not matter. A rigid body has Rotation (quaternion X, Y, Z, W or Euler X, Y, Z
in degrees), Position X, Y, Z and Mean Marker Error columns; "Rigid Body Marker" (with Marker
Quality) and "Marker" columns follow and are not used. A fully or partly blank (or NaN) rigid-body
pose is an occluded frame; a frame number missing from the Frame column is one too.

Time is ``Frame / Export Frame Rate`` (the Time column is rounded to 1 us by Motive; it is only
checked against that, within half a frame). Frames must increase strictly. Occluded frames are
flagged in :attr:`MocapTake.dropped`; gaps of at most ``max_gap_s`` of missing time (number of
missing frames / rate) are interpolated (positions linearly, orientations by slerp with sign
continuity); a longer gap raises. Leading/trailing occluded frames cannot be interpolated and are
trimmed (counted in ``meta["trimmed_frames"]`` and in :func:`summarize`, the ingest JSON line).

A short file is refused: the text must end with a line end (a file cut inside its last row, whose
last cell may be cut short and still parse), and where the metadata gives ``Total Exported
Frames`` the data rows must be that many (as rows or as frames spanned; a file cut at a row
boundary parses cleanly otherwise).

Rotation Type: ``Quaternion`` (columns X, Y, Z, W) or an Euler order ``XYZ``, ``XZY``, ``YXZ``,
``YZX``, ``ZXY``, ``ZYX`` with angles in degrees, read as *intrinsic* rotations in the stated order
(the rotating-axes convention of OptiTrack's NatNet samples): ``XYZ`` is R = Rx(x) Ry(y) Rz(z). A
rigid body with a Rotation W column under an Euler Rotation Type is refused (a quaternion export
whose W would be ignored).
Length Units: ``Meters``, ``Centimeters``, ``Millimeters`` (converted to m). Only the ``Global``
coordinate space is accepted.

Frames and the exact mapping
----------------------------
Project convention: x forward, y left, z up, right-handed; pitch positive nose-down (right-hand
rotation about +y); SI units. Motive's frame is right-handed, Y up by default (``up_axis="y"``) or
Z up when so configured (``up_axis="z"``). ``forward_axis`` names the Motive axis the robot faces
(``"+x"`` default; ``"+x"``, ``"-x"``, ``"+z"``, ``"-z"`` for Y-up; ``"+x"``, ``"-x"``, ``"+y"``,
``"-y"`` for Z-up). With f the forward and u the up unit vector (Motive coordinates), left is
l = u x f and the rows of the rotation ``M = [f; l; u]`` map Motive to project coordinates::

    up  forward   ours (x, y, z) =            up  forward   ours (x, y, z) =
    y   +x        ( X, -Z,  Y)                z   +x        ( X,  Y,  Z)
    y   -x        (-X,  Z,  Y)                z   -x        (-X, -Y,  Z)
    y   +z        ( Z,  X,  Y)                z   +y        ( Y, -X,  Z)
    y   -z        (-Z, -X,  Y)                z   -y        (-Y,  X,  Z)

Positions map as p = M p_motive. Orientations: the rigid body's local axes are Motive's global axes
when the robot stands in its reference pose facing ``forward_axis`` (Motive aligns a new rigid
body's axes with the global ones), so the body frame maps with the same M and R = M R_motive M^T;
for quaternions (w, v) -> (w, M v), then sign-normalised (w >= 0 at the first frame, continuous
afterwards). Hence a body pitched nose-down by +10 deg about the robot's left axis reads pitch
+10 deg (:func:`pitch_from_quat`, the same formula as the trial log), and moving forward is +x.
``marker_to_com`` (m, in that body frame: x forward, y left, z up) moves the rigid body's pivot to
the trunk CoM: p_com = p + R offset; ``origin`` then subtracts a ground origin (project frame, m).

Robot-side log CSV
------------------
One header line, then one row per sample (comma separated, SI units):

* ``time`` (s, strictly increasing; robot clock, MoCap time = ``time + offset_s``);
* ``q_<JOINT>`` (rad), ``qd_<JOINT>`` (rad/s), ``tau_<JOINT>`` (applied torque, N*m) for the 12
  joints of :data:`jumpilc_core.model.robot.JOINT_NAMES` (e.g. ``q_FR_hip_joint``);
* optional ``tau_cmd_<JOINT>`` (commanded torque, N*m; all 12 or none);
* optional ``foot_force_<LEG>_z`` (normal ground force, N) for the legs of
  :data:`jumpilc_core.model.robot.LEGS` (all 4 or none), e.g. ``foot_force_FR_z``;
* optional ``phase`` (int: 0 all-leg, 1 rear-leg, 2 flight, 3 landed).

Other columns are ignored. :func:`write_robot_log` writes the same format.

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
* :mod:`.trial_log` -- :func:`align`, :func:`build_trial_log`, :func:`summarize`;
* :mod:`.writer` -- :func:`write_take`.

Everything is re-exported here: use ``from jumpilc_core import mocap`` and ``mocap.<name>``.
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

__all__ = [
    "CsvFormatError", "MotiveCsvError", "RobotLogError",
    "MocapTake", "RobotLog", "FlightEvents",
    "GRAVITY", "ROTATION_ORDERS", "LENGTH_UNITS", "UP_AXES", "FORWARD_AXES",
    "euler_to_quat", "pitch_from_quat", "axis_mapping",
    "read_take", "resample", "take_velocities", "filtered_velocities", "vertical_acceleration", "detect_flight",
    "read_robot_log", "write_robot_log", "align", "build_trial_log", "summarize", "write_take",
]
