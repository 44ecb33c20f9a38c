"""Hardware trials: OptiTrack Motive CSV exports + the robot's own log -> :class:`~jumpilc_core.trial.TrialLog`.

Design
------
* :func:`read_take` parses one Motive CSV export with the :mod:`csv` module, selects one rigid body
  by name, converts units and axes to the project's convention, repairs short occlusions and
  returns a :class:`MocapTake` (frozen) on the export's own frame grid (e.g. 120 Hz).
* :func:`resample` puts a take on a uniform grid (1 kHz by default: positions linear,
  orientations slerp); :func:`take_velocities` differentiates it (central differences).
* :func:`read_robot_log` parses the robot-side CSV (joints, torques, foot forces; columns below)
  into a :class:`RobotLog`; :func:`align` interpolates it onto the MoCap time line (overlap only).
* :func:`build_trial_log` builds the same :class:`~jumpilc_core.trial.TrialLog` the simulator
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
trimmed (counted in ``meta["trimmed_frames"]``).

Rotation Type: ``Quaternion`` (columns X, Y, Z, W) or an Euler order ``XYZ``, ``XZY``, ``YXZ``,
``YZX``, ``ZXY``, ``ZYX`` with angles in degrees, read as *intrinsic* rotations in the stated order
(the rotating-axes convention of OptiTrack's NatNet samples): ``XYZ`` is R = Rx(x) Ry(y) Rz(z).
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
  joints of :data:`jumpilc_core.robot.JOINT_NAMES` (e.g. ``q_FR_hip_joint``);
* optional ``tau_cmd_<JOINT>`` (commanded torque, N*m; all 12 or none);
* optional ``foot_force_<LEG>_z`` (normal ground force, N) for the legs of
  :data:`jumpilc_core.robot.LEGS` (all 4 or none), e.g. ``foot_force_FR_z``;
* optional ``phase`` (int: 0 all-leg, 1 rear-leg, 2 flight, 3 landed).

Other columns are ignored. :func:`write_robot_log` writes the same format.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from . import files, robot, trial

GRAVITY = 9.81
"""Gravitational acceleration (m/s^2) used by :func:`detect_flight`."""
ROTATION_ORDERS: tuple[str, ...] = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")
"""Euler orders Motive can export (intrinsic, degrees)."""
LENGTH_UNITS: dict[str, float] = {"meters": 1.0, "centimeters": 0.01, "millimeters": 0.001}
"""Motive's Length Units -> metres per unit."""
UP_AXES: tuple[str, ...] = ("y", "z")
FORWARD_AXES: dict[str, tuple[str, ...]] = {"y": ("+x", "-x", "+z", "-z"), "z": ("+x", "-x", "+y", "-y")}
"""Allowed ``forward_axis`` per ``up_axis``."""

_HEADER_LABELS = ("Type", "Name", "ID", "Parent")
_COMPONENTS = ("Rotation", "Position", "Mean Marker Error", "Marker Quality", "Marker Error")


# --------------------------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------------------------
class CsvFormatError(ValueError):
    """A problem in an input CSV file; ``str()`` is ``<file>:<line>: <message>`` (line 1-based)."""

    def __init__(self, path: str | Path, message: str, line: int | None = None):
        self.path, self.line, self.message = str(path), line, message
        super().__init__(f"{path}:{line}: {message}" if line is not None else f"{path}: {message}")


class MotiveCsvError(CsvFormatError):
    """A Motive CSV export that cannot be read (message names the file and the 1-based line)."""


class RobotLogError(CsvFormatError):
    """A robot-side log CSV that cannot be read (message names the file and the 1-based line)."""


# --------------------------------------------------------------------------------------------
# Records
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class MocapTake:
    """One rigid body's trajectory in the project frame (x forward, y left, z up; m, s)."""

    t: np.ndarray  # (N,) s, Frame / Export Frame Rate
    pos: np.ndarray  # (N, 3) m, CoM (pivot + marker_to_com) minus origin, project frame
    quat: np.ndarray  # (N, 4) w, x, y, z: body orientation in the project frame, sign-continuous
    dropped: np.ndarray  # (N,) bool: occluded in the export (value interpolated)
    rate_hz: float  # sample rate of t, Hz
    meta: dict = field(default_factory=dict)  # Motive metadata, units, file, rigid body, options

    def __len__(self) -> int:
        return len(self.t)


@dataclass(frozen=True, eq=False)
class RobotLog:
    """The robot's own log: joints (rad, rad/s), torques (N*m), foot normal forces (N) against time (s)."""

    t: np.ndarray  # (N,) s, robot clock
    q: np.ndarray  # (N, 12) rad, robot.JOINT_NAMES order
    qd: np.ndarray  # (N, 12) rad/s
    tau: np.ndarray  # (N, 12) applied torque, N*m
    tau_cmd: np.ndarray | None = None  # (N, 12) commanded torque, N*m
    foot_force_z: np.ndarray | None = None  # (N, 4) normal ground force per leg (robot.LEGS), N
    phase: np.ndarray | None = None  # (N,) int
    meta: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.t)


@dataclass(frozen=True)
class FlightEvents:
    """Take-off and touch-down times (s, on the take's time line) of a ballistic segment; None if not seen."""

    takeoff_s: float | None
    touchdown_s: float | None


# --------------------------------------------------------------------------------------------
# Quaternion helpers (w, x, y, z), vectorised over leading axes
# --------------------------------------------------------------------------------------------
def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a * b."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], axis=-1)


def _qconj(q: np.ndarray) -> np.ndarray:
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def _qnormalize(q: np.ndarray) -> np.ndarray:
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def _qcontinuous(q: np.ndarray) -> np.ndarray:
    """Flip signs so that w >= 0 at the first sample and consecutive quaternions have a positive dot."""
    if len(q) == 0:
        return q
    s = np.ones(len(q))
    s[0] = -1.0 if q[0, 0] < 0 else 1.0
    s[1:] = np.where(np.sum(q[1:] * q[:-1], axis=1) < 0, -1.0, 1.0)
    return q * np.cumprod(s)[:, None]


def _slerp(q0: np.ndarray, q1: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Spherical interpolation from q0 to q1 at fractions s (shortest path; nlerp when nearly equal)."""
    s = np.asarray(s, float)[..., None]
    d = np.sum(q0 * q1, axis=-1, keepdims=True)
    q1 = np.where(d < 0, -q1, q1)
    d = np.abs(d).clip(max=1.0)
    theta = np.arccos(d)
    sin = np.sin(theta)
    small = sin < 1e-9
    safe = np.where(small, 1.0, sin)
    w0 = np.where(small, 1.0 - s, np.sin((1.0 - s) * theta) / safe)
    w1 = np.where(small, s, np.sin(s * theta) / safe)
    return _qnormalize(w0 * q0 + w1 * q1)


def _rotvec(q: np.ndarray) -> np.ndarray:
    """Rotation vectors (rad) of quaternions, angle in [0, pi]."""
    q = np.where(q[..., :1] < 0, -q, q)
    v = q[..., 1:]
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    angle = 2.0 * np.arctan2(n, q[..., :1])
    scale = np.where(n > 1e-12, angle / np.where(n > 1e-12, n, 1.0), 2.0)
    return v * scale


def _axis_quat(axis: str, angle: np.ndarray) -> np.ndarray:
    """Quaternions of rotations by ``angle`` (rad) about the Motive axis 'X', 'Y' or 'Z'."""
    q = np.zeros(np.shape(angle) + (4,))
    q[..., 0] = np.cos(angle / 2)
    q[..., 1 + "XYZ".index(axis)] = np.sin(angle / 2)
    return q


def euler_to_quat(angles_deg: np.ndarray, order: str) -> np.ndarray:
    """(N, 3) Euler angles in degrees, columns (X, Y, Z), intrinsic ``order`` (e.g. 'XYZ') -> (N, 4) w, x, y, z."""
    if order not in ROTATION_ORDERS:
        raise ValueError(f"unknown Euler order {order!r}; expected one of {', '.join(ROTATION_ORDERS)}")
    a = np.deg2rad(np.asarray(angles_deg, float))
    q = _axis_quat(order[0], a[..., "XYZ".index(order[0])])
    for ax in order[1:]:
        q = _qmul(q, _axis_quat(ax, a[..., "XYZ".index(ax)]))
    return q


def pitch_from_quat(quat: np.ndarray) -> np.ndarray:
    """Pitch (rad, nose-down positive) of (N, 4) w, x, y, z orientations, as the trial log computes it."""
    R = trial.quat_to_matrix(np.atleast_2d(quat))
    return np.arctan2(R[:, 0, 2], R[:, 2, 2])


def axis_mapping(up_axis: str = "y", forward_axis: str = "+x") -> np.ndarray:
    """The 3x3 rotation M with p_project = M @ p_motive for Motive's ``up_axis`` and the robot's ``forward_axis``."""
    up = str(up_axis).lower()
    if up not in UP_AXES:
        raise ValueError(f"up_axis must be 'y' or 'z', got {up_axis!r}")
    fwd = str(forward_axis).lower().strip()
    if len(fwd) == 1:
        fwd = "+" + fwd
    if fwd not in FORWARD_AXES[up]:
        raise ValueError(f"forward_axis must be one of {', '.join(FORWARD_AXES[up])} when up_axis={up!r}, "
                         f"got {forward_axis!r}")
    unit = {a: np.eye(3)[i] for i, a in enumerate("xyz")}
    f = unit[fwd[1]] * (1.0 if fwd[0] == "+" else -1.0)
    u = unit[up]
    return np.stack([f, np.cross(u, f), u])


# --------------------------------------------------------------------------------------------
# Motive CSV
# --------------------------------------------------------------------------------------------
def _read_rows(path: Path, error: type[CsvFormatError]) -> list[tuple[int, list[str]]]:
    """All CSV records of ``path`` with the 1-based line number on which each starts."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise error(path, "no such file") from None
    except UnicodeDecodeError as e:
        raise error(path, f"not a text (UTF-8) CSV file: {e.reason} at byte {e.start}") from None
    except OSError as e:
        raise error(path, f"cannot read: {e.strerror or e}") from None
    reader = csv.reader(io.StringIO(text, newline=""))
    rows = []
    start = 1
    try:
        for row in reader:
            rows.append((start, row))
            start = reader.line_num + 1
    except csv.Error as e:
        raise error(path, f"malformed CSV: {e}", reader.line_num) from None
    return rows


def _is_blank(row: list[str]) -> bool:
    return all(not c.strip() for c in row)


def _cell(row: list[str], j: int) -> str:
    return row[j].strip() if j < len(row) else ""


@dataclass(frozen=True)
class _Columns:
    """Where one rigid body's pose lives in the data rows."""

    rot: tuple[int, ...]  # quaternion X, Y, Z, W or Euler X, Y, Z column indices
    pos: tuple[int, int, int]
    err: int | None
    rb_id: str


def _parse_header(path: Path, rows: list[tuple[int, list[str]]]):
    """Metadata dict, labelled header rows, component row, axis row, index of the first data row."""
    k = 0
    while k < len(rows) and _is_blank(rows[k][1]):
        k += 1
    if k == len(rows):
        raise MotiveCsvError(path, "empty file", 1)
    line0, first = rows[k]
    if _cell(first, 0) != "Format Version":
        raise MotiveCsvError(path, "not a Motive CSV export: expected the metadata line "
                                   "'Format Version,<v>,Take Name,...'", line0)
    meta: dict[str, str] = {}
    for i in range(0, len(first) - 1, 2):
        key = first[i].strip()
        if key:
            meta[key] = first[i + 1].strip()
    labelled: dict[str, tuple[int, list[str]]] = {}
    component = None
    axis = None
    for j in range(k + 1, len(rows)):
        line, row = rows[j]
        if _is_blank(row):
            continue
        c0, c1 = _cell(row, 0), _cell(row, 1)
        if c0.startswith("Frame") and c1.startswith("Time"):
            axis = (line, row, j)
            break
        if c1 in _HEADER_LABELS and not c0:
            labelled[c1] = (line, row)
            component = None
        elif not c0 and not c1 and any(c.strip() in _COMPONENTS for c in row):
            component = (line, row)
        elif _is_number(c0):
            raise MotiveCsvError(path, "missing header rows: data before the axis row "
                                       "'Frame,Time (Seconds),...'", line)
        else:
            raise MotiveCsvError(path, f"unexpected header row starting {','.join(row[:3])!r}", line)
    if axis is None:
        raise MotiveCsvError(path, "missing header rows: no axis row 'Frame,Time (Seconds),...' found",
                             rows[-1][0])
    line_axis, axis_row, j_axis = axis
    for label in ("Type", "Name", "ID"):
        if label not in labelled:
            raise MotiveCsvError(path, f"missing header row ',{label},...' above the axis row", line_axis)
    if component is None:
        raise MotiveCsvError(path, "missing header row: the component row (Rotation, Position, ...) must be "
                                   "directly above the axis row", line_axis)
    return meta, line0, labelled, component, (line_axis, axis_row), j_axis + 1


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _meta_float(path: Path, meta: dict, key: str, line: int) -> float:
    try:
        v = float(meta[key])
    except KeyError:
        raise MotiveCsvError(path, f"metadata lacks {key!r}", line) from None
    except ValueError:
        raise MotiveCsvError(path, f"metadata {key!r} is not a number: {meta[key]!r}", line) from None
    if not (math.isfinite(v) and v > 0):
        raise MotiveCsvError(path, f"metadata {key!r} must be positive, got {meta[key]!r}", line)
    return v


def _rigid_body_columns(path: Path, labelled, component, axis, rigid_body: str, euler: bool) -> _Columns:
    """Column indices of ``rigid_body``'s rotation, position and mean marker error."""
    (_, types), (l_name, names), (_, ids) = labelled["Type"], labelled["Name"], labelled["ID"]
    _, comps = component
    l_axis, axes = axis
    width = len(axes)
    bodies: list[str] = []
    cols: dict[tuple[str, str], int] = {}
    rb_id = ""
    for j in range(2, width):
        if _cell(types, j) != "Rigid Body":
            continue
        name = _cell(names, j)
        if name not in bodies:
            bodies.append(name)
        if name == rigid_body:
            key = (_cell(comps, j), _cell(axes, j))
            if key in cols:
                raise MotiveCsvError(path, f"rigid body {rigid_body!r} has two {key[0]} {key[1]} columns "
                                           f"({cols[key] + 1} and {j + 1})", l_axis)
            cols[key] = j
            rb_id = _cell(ids, j)
    if rigid_body not in bodies:
        avail = ", ".join(repr(b) for b in bodies) if bodies else "none"
        raise MotiveCsvError(path, f"rigid body {rigid_body!r} not found; available rigid bodies: {avail}", l_name)
    rot_axes = ("X", "Y", "Z") if euler else ("X", "Y", "Z", "W")
    need = [("Rotation", a) for a in rot_axes] + [("Position", a) for a in ("X", "Y", "Z")]
    missing = [f"{c} {a}" for c, a in need if (c, a) not in cols]
    if missing:
        raise MotiveCsvError(path, f"rigid body {rigid_body!r} lacks columns: {', '.join(missing)}", l_axis)
    err = cols.get(("Mean Marker Error", ""), cols.get(("Marker Error", "")))
    return _Columns(rot=tuple(cols[("Rotation", a)] for a in rot_axes),
                    pos=tuple(cols[("Position", a)] for a in ("X", "Y", "Z")), err=err, rb_id=rb_id)


def _rotation_type(path: Path, meta: dict, line: int) -> str:
    raw = meta.get("Rotation Type")
    if raw is None:
        raise MotiveCsvError(path, "metadata lacks 'Rotation Type'", line)
    text = raw.strip()
    if text.lower() == "quaternion":
        return "Quaternion"
    order = text.upper().removeprefix("EULER").strip(" _-")
    if order in ROTATION_ORDERS:
        return order
    raise MotiveCsvError(path, f"unknown Rotation Type {raw!r}; expected Quaternion or an Euler order "
                               f"({', '.join(ROTATION_ORDERS)})", line)


def _length_scale(path: Path, meta: dict, line: int) -> float:
    raw = meta.get("Length Units")
    if raw is None:
        raise MotiveCsvError(path, "metadata lacks 'Length Units'", line)
    scale = LENGTH_UNITS.get(raw.strip().lower())
    if scale is None:
        raise MotiveCsvError(path, f"unknown Length Units {raw!r}; expected Meters, Centimeters or Millimeters",
                             line)
    return scale


def read_take(path: str | Path, rigid_body: str, *, up_axis: str = "y", forward_axis: str = "+x",
              max_gap_s: float = 0.05, marker_to_com: Sequence[float] = (0.0, 0.0, 0.0),
              origin: str | Sequence[float] | None = None) -> MocapTake:
    """Read ``rigid_body`` from a Motive CSV export into the project frame (m, s); see the module docstring.

    ``max_gap_s``: longest occlusion (s of missing frames) that is interpolated. ``marker_to_com``:
    pivot-to-CoM offset (m, body frame x forward, y left, z up). ``origin``: None, ``"first"`` (the
    first frame's position), ``"first_xy"`` (its horizontal part) or a point (m, project frame),
    subtracted from every position.
    """
    path = Path(path)
    try:
        M = axis_mapping(up_axis, forward_axis)
    except ValueError as e:
        raise MotiveCsvError(path, str(e)) from None
    if not (max_gap_s >= 0 and math.isfinite(max_gap_s)):
        raise MotiveCsvError(path, f"max_gap_s must be a finite number >= 0, got {max_gap_s!r}")
    offset = np.asarray(marker_to_com, float)
    if offset.shape != (3,) or not np.all(np.isfinite(offset)):
        raise MotiveCsvError(path, f"marker_to_com must be 3 finite numbers (m), got {marker_to_com!r}")

    rows = _read_rows(path, MotiveCsvError)
    meta, line_meta, labelled, component, axis, first_data = _parse_header(path, rows)
    rotation_type = _rotation_type(path, meta, line_meta)
    scale = _length_scale(path, meta, line_meta)
    space = meta.get("Coordinate Space", "Global")
    if space.lower() != "global":
        raise MotiveCsvError(path, f"Coordinate Space {space!r} is not supported; export in Global space",
                             line_meta)
    if "Export Frame Rate" in meta:
        rate = _meta_float(path, meta, "Export Frame Rate", line_meta)
    else:
        rate = _meta_float(path, meta, "Capture Frame Rate", line_meta)
    euler = rotation_type != "Quaternion"
    cols = _rigid_body_columns(path, labelled, component, axis, rigid_body, euler)
    line_axis, axes = axis
    width = len(axes)
    extra = [_cell(axes, j) for j in range(2, width) if _cell(labelled["Type"][1], j) == "" and _cell(axes, j)]

    # ---- data rows
    frames, times, lines, raw, errs = [], [], [], [], []
    pose_cols = cols.rot + cols.pos
    for line, row in rows[first_data:]:
        if _is_blank(row):
            continue
        if len(row) != width:
            last = line == rows[-1][0]
            raise MotiveCsvError(path, f"row has {len(row)} cells but the header has {width}"
                                       + (" (truncated file: partial last row)" if last else ""), line)
        try:
            frame = int(row[0])
        except ValueError:
            raise MotiveCsvError(path, f"frame number {row[0]!r} is not an integer", line) from None
        try:
            time = float(row[1])
        except ValueError:
            raise MotiveCsvError(path, f"time {row[1]!r} is not a number", line) from None
        if frames and frame <= frames[-1]:
            raise MotiveCsvError(path, f"frame {frame} after frame {frames[-1]}: frame numbers must increase "
                                       "strictly (non-monotonic frames)", line)
        vals = []
        for j in pose_cols:
            c = row[j].strip()
            if not c:
                vals.append(np.nan)
                continue
            try:
                v = float(c)
            except ValueError:
                raise MotiveCsvError(path, f"column {j + 1} ({_cell(component[1], j)} {_cell(axes, j)}): "
                                           f"{c!r} is not a number", line) from None
            if math.isinf(v):
                raise MotiveCsvError(path, f"column {j + 1}: infinite value {c!r}", line)
            vals.append(v)
        if cols.err is not None:
            try:
                errs.append(float(row[cols.err]) if row[cols.err].strip() else np.nan)
            except ValueError:
                errs.append(np.nan)
        frames.append(frame)
        times.append(time)
        lines.append(line)
        raw.append(vals)
    if not frames:
        raise MotiveCsvError(path, "no data rows after the header", line_axis)
    frames_a = np.array(frames, np.int64)
    times_a = np.array(times)
    lines_a = np.array(lines)
    time_err = np.abs(times_a - frames_a / rate)
    bad_t = np.nonzero(time_err > 0.5 / rate)[0]
    if len(bad_t):
        i = int(bad_t[0])
        raise MotiveCsvError(path, f"Time {times_a[i]:.6f} s disagrees with Frame {frames_a[i]} / Export Frame "
                                   f"Rate {rate:g} Hz = {frames_a[i] / rate:.6f} s", int(lines_a[i]))
    max_gap_frames = int(math.floor(max_gap_s * rate + 1e-9))
    jumps = np.nonzero(np.diff(frames_a) - 1 > max_gap_frames)[0]
    if len(jumps):
        i = int(jumps[0]) + 1
        n_miss = int(frames_a[i] - frames_a[i - 1] - 1)
        raise MotiveCsvError(path, f"{n_miss} frames missing before frame {frames_a[i]} ({n_miss / rate * 1e3:.1f} ms)"
                                   f", longer than max_gap_s = {max_gap_s * 1e3:g} ms", int(lines_a[i]))

    # ---- full frame grid (absent frame numbers are occluded frames)
    f0 = int(frames_a[0])
    n = int(frames_a[-1]) - f0 + 1
    idx = frames_a - f0
    vals = np.full((n, len(pose_cols)), np.nan)
    vals[idx] = np.array(raw, float)
    # the line of each frame's row or, for a frame absent from the file, of the next row present
    line_of = lines_a[np.minimum(np.searchsorted(idx, np.arange(n)), len(lines_a) - 1)]
    valid = np.all(np.isfinite(vals), axis=1)
    if not valid.any():
        raise MotiveCsvError(path, f"rigid body {rigid_body!r} is never tracked (every pose cell blank)",
                             int(lines_a[0]))
    lead = int(np.argmax(valid))
    trail = int(np.argmax(valid[::-1]))
    keep = slice(lead, n - trail)
    vals, valid, line_of = vals[keep], valid[keep], line_of[keep]
    frame_grid = np.arange(f0 + lead, f0 + n - trail)

    # ---- units and axes
    if euler:
        q_m = euler_to_quat(vals[:, :3], rotation_type)
        p_m = vals[:, 3:6]
    else:
        q_m = np.concatenate([vals[:, 3:4], vals[:, 0:3]], axis=1)  # X, Y, Z, W -> w, x, y, z
        p_m = vals[:, 4:7]
    pos = (p_m * scale) @ M.T
    quat = np.concatenate([q_m[:, :1], q_m[:, 1:] @ M.T], axis=1)
    norms = np.linalg.norm(quat, axis=1)
    bad_norm = valid & ~(norms > 1e-6)
    if bad_norm.any():
        i = int(np.argmax(bad_norm))
        raise MotiveCsvError(path, "zero rotation quaternion", int(line_of[i]))
    quat[valid] = _qcontinuous(quat[valid] / norms[valid, None])

    # ---- gaps
    dropped = ~valid
    n_gaps = 0
    if dropped.any():
        d = np.diff(np.concatenate([[0], dropped.astype(np.int8), [0]]))
        starts, ends = np.nonzero(d == 1)[0], np.nonzero(d == -1)[0]  # [start, end) runs, interior only
        for a, b in zip(starts, ends):
            length = b - a
            if length > max_gap_frames:
                kind = "NaN/blank burst" if np.isnan(vals[a:b]).all() else "untracked"
                raise MotiveCsvError(path, f"rigid body {rigid_body!r} {kind}: {length} frames "
                                           f"({length / rate * 1e3:.1f} ms) from frame {frame_grid[a]}, longer than "
                                           f"max_gap_s = {max_gap_s * 1e3:g} ms", int(line_of[a]))
            s = (np.arange(a, b) - (a - 1)) / (length + 1)
            pos[a:b] = pos[a - 1] + s[:, None] * (pos[b] - pos[a - 1])
            quat[a:b] = _slerp(np.broadcast_to(quat[a - 1], (length, 4)), np.broadcast_to(quat[b], (length, 4)), s)
            n_gaps += 1
        quat = _qcontinuous(quat)

    # ---- CoM offset and origin
    if np.any(offset != 0):
        pos = pos + trial.quat_to_matrix(quat) @ offset
    if origin is None:
        o = np.zeros(3)
    elif isinstance(origin, str):
        if origin == "first":
            o = pos[0].copy()
        elif origin == "first_xy":
            o = np.array([pos[0, 0], pos[0, 1], 0.0])
        else:
            raise MotiveCsvError(path, f"origin must be None, 'first', 'first_xy' or a point, got {origin!r}")
    else:
        o = np.asarray(origin, float)
        if o.shape != (3,) or not np.all(np.isfinite(o)):
            raise MotiveCsvError(path, f"origin must be 3 finite numbers (m), got {origin!r}")
    pos = pos - o

    errs_a = np.array(errs, float) * scale if errs else np.array([])
    info = {
        "file": str(path), "rigid_body": rigid_body, "rigid_body_id": cols.rb_id,
        "format_version": meta.get("Format Version"), "take_name": meta.get("Take Name"),
        "rotation_type": rotation_type, "length_units": meta.get("Length Units"), "length_scale_m": scale,
        "coordinate_space": space, "export_frame_rate_hz": rate,
        "capture_frame_rate_hz": (float(meta["Capture Frame Rate"])
                                  if _is_number(meta.get("Capture Frame Rate", "")) else None),
        "up_axis": str(up_axis).lower(), "forward_axis": str(forward_axis).lower(), "axis_mapping": M.tolist(),
        "max_gap_s": float(max_gap_s), "marker_to_com_m": offset.tolist(), "origin_m": o.tolist(),
        "first_frame": int(frame_grid[0]), "last_frame": int(frame_grid[-1]),
        "frames": int(len(frame_grid)), "dropped_frames": int(dropped.sum()), "gaps_interpolated": n_gaps,
        "trimmed_frames": [lead, trail], "time_column_max_error_s": float(time_err.max()),
        "extra_columns": extra, "rigid_bodies": sorted({_cell(labelled["Name"][1], j) for j in range(2, width)
                                                         if _cell(labelled["Type"][1], j) == "Rigid Body"}),
        "mean_marker_error_median_m": float(np.nanmedian(errs_a)) if np.isfinite(errs_a).any() else None,
        "motive": meta,
    }
    return MocapTake(t=frame_grid / rate, pos=pos, quat=quat, dropped=dropped, rate_hz=float(rate), meta=info)


# --------------------------------------------------------------------------------------------
# Resampling and velocities
# --------------------------------------------------------------------------------------------
def _interp_index(t: np.ndarray, t_new: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Left sample index k and fraction s in [0, 1] of each t_new within t (which must cover t_new)."""
    k = np.clip(np.searchsorted(t, t_new, side="right") - 1, 0, max(len(t) - 2, 0))
    if len(t) < 2:
        return k, np.zeros(len(t_new))
    s = np.clip((t_new - t[k]) / (t[k + 1] - t[k]), 0.0, 1.0)
    return k, s


def resample(take: MocapTake, rate_hz: float = 1000.0) -> MocapTake:
    """``take`` on a uniform ``rate_hz`` (Hz) grid from its first sample: positions linear, orientations slerp."""
    if not (rate_hz > 0 and math.isfinite(rate_hz)):
        raise ValueError(f"rate_hz must be positive, got {rate_hz!r}")
    t = take.t
    if len(t) < 2:
        raise ValueError(f"{take.meta.get('file', 'take')}: cannot resample fewer than 2 samples")
    n = int(math.floor((t[-1] - t[0]) * rate_hz + 1e-6)) + 1
    t_new = t[0] + np.arange(n) / rate_hz
    k, s = _interp_index(t, t_new)
    pos = take.pos[k] + s[:, None] * (take.pos[k + 1] - take.pos[k])
    quat = _qcontinuous(_slerp(take.quat[k], take.quat[k + 1], s))
    eps = 1e-9
    dropped = (take.dropped[k] & (s < 1 - eps)) | (take.dropped[k + 1] & (s > eps))
    meta = dict(take.meta, resampled_from_hz=take.rate_hz)
    return MocapTake(t=t_new, pos=pos, quat=quat, dropped=dropped, rate_hz=float(rate_hz), meta=meta)


def take_velocities(take: MocapTake) -> tuple[np.ndarray, np.ndarray]:
    """World linear velocity (N, 3) m/s of ``take.pos`` and world angular velocity (N, 3) rad/s, central differences."""
    n = len(take.t)
    if n < 2:
        return np.zeros((n, 3)), np.zeros((n, 3))
    linvel = np.gradient(take.pos, take.t, axis=0)
    q, t = take.quat, take.t
    lo = np.concatenate([[0], np.arange(n - 2), [n - 2]])
    hi = np.concatenate([[1], np.arange(2, n), [n - 1]])
    dq = _qmul(q[hi], _qconj(q[lo]))  # world-frame rotation from sample lo to hi
    angvel = _rotvec(dq) / (t[hi] - t[lo])[:, None]
    return linvel, angvel


# --------------------------------------------------------------------------------------------
# Flight detection (fallback without foot forces)
# --------------------------------------------------------------------------------------------
def vertical_acceleration(take: MocapTake, window_s: float = 0.04) -> np.ndarray:
    """(N,) vertical acceleration (m/s^2) of ``take.pos[:, 2]``: quadratic fits over ``window_s`` s, NaN at edges."""
    z = take.pos[:, 2]
    n = len(z)
    acc = np.full(n, np.nan)
    if n < 5:
        return acc
    dt = float(np.median(np.diff(take.t)))
    h = max(2, int(round(window_s / dt / 2)))
    if n < 2 * h + 1:
        return acc
    j = np.arange(-h, h + 1, dtype=float)
    coef = 2.0 * np.linalg.pinv(np.stack([np.ones_like(j), j, j * j], axis=1))[2] / dt**2
    acc[h:n - h] = np.convolve(z, coef[::-1], mode="valid")
    return acc


def detect_flight(take: MocapTake, *, g: float = GRAVITY, acc_tol: float = 3.0, min_flight_s: float = 0.05,
                  window_s: float = 0.04, pos_tol: float = 0.001) -> FlightEvents:
    """Take-off/touch-down (s) of the longest free fall: vertical acceleration -g +- ``acc_tol`` m/s^2, >= 50 ms.

    Samples whose smoothed vertical acceleration (:func:`vertical_acceleration`) is within
    ``acc_tol`` of -g form candidate cores; each core is fitted by a free-fall parabola
    z = z0 + v0 t - g t^2 / 2 and extended both ways while the measured height stays within
    max(``pos_tol`` m, 3 residual std) of it; it must last ``min_flight_s`` (default 50 ms). A
    segment touching the start of the take has no take-off (None); one touching its end, no
    touch-down. The boundaries lean outward (earlier
    take-off, later touch-down) by about sqrt(2 tol / da), da the acceleration change at the event:
    ~8 ms for 1 mm and 25-40 m/s^2.
    """
    n = len(take.t)
    acc = vertical_acceleration(take, window_s)
    mask = np.abs(acc + g) <= acc_tol
    if not mask.any():
        return FlightEvents(None, None)
    t, z = take.t, take.pos[:, 2]
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    best = None
    for a, b in zip(np.nonzero(d == 1)[0], np.nonzero(d == -1)[0] - 1):
        if b - a + 1 < 3:
            continue
        tc = t[a:b + 1] - t[a]
        y = z[a:b + 1] + 0.5 * g * tc**2
        A = np.stack([np.ones_like(tc), tc], axis=1)
        sol, *_ = np.linalg.lstsq(A, y, rcond=None)
        resid = y - A @ sol
        tol = max(pos_tol, 3.0 * float(np.std(resid)))
        model = lambda i: sol[0] + sol[1] * (t[i] - t[a]) - 0.5 * g * (t[i] - t[a]) ** 2  # noqa: E731
        lo, hi = a, b
        while lo > 0 and abs(z[lo - 1] - model(lo - 1)) <= tol:
            lo -= 1
        while hi < n - 1 and abs(z[hi + 1] - model(hi + 1)) <= tol:
            hi += 1
        if t[hi] - t[lo] + 1e-9 >= min_flight_s and (best is None or hi - lo > best[1] - best[0]):
            best = (lo, hi)
    if best is None:
        return FlightEvents(None, None)
    lo, hi = best
    return FlightEvents(takeoff_s=None if lo == 0 else float(t[lo]),
                        touchdown_s=None if hi == n - 1 else float(t[hi]))


# --------------------------------------------------------------------------------------------
# Robot log
# --------------------------------------------------------------------------------------------
def _robot_columns() -> dict[str, list[str]]:
    j = robot.JOINT_NAMES
    return {"q": [f"q_{n}" for n in j], "qd": [f"qd_{n}" for n in j], "tau": [f"tau_{n}" for n in j],
            "tau_cmd": [f"tau_cmd_{n}" for n in j], "foot_force_z": [f"foot_force_{leg}_z" for leg in robot.LEGS]}


def read_robot_log(path: str | Path) -> RobotLog:
    """Read a robot-side log CSV (columns in the module docstring; SI units) into a :class:`RobotLog`."""
    path = Path(path)
    rows = [(ln, r) for ln, r in _read_rows(path, RobotLogError) if not _is_blank(r)]
    if not rows:
        raise RobotLogError(path, "empty file", 1)
    line_h, header = rows[0]
    header = [h.strip() for h in header]
    dup = sorted({h for h in header if h and header.count(h) > 1})
    if dup:
        raise RobotLogError(path, f"duplicate columns: {', '.join(dup)}", line_h)
    index = {h: i for i, h in enumerate(header)}
    groups = _robot_columns()
    required = ["time"] + groups["q"] + groups["qd"] + groups["tau"]
    missing = [c for c in required if c not in index]
    if missing:
        shown = ", ".join(missing[:6]) + (f", ... ({len(missing)} missing)" if len(missing) > 6 else "")
        raise RobotLogError(path, f"missing columns: {shown}; required: time, q_<JOINT>, qd_<JOINT>, tau_<JOINT> "
                                  "for the 12 joints of robot.JOINT_NAMES", line_h)
    optional = {}
    for g in ("tau_cmd", "foot_force_z"):
        present = [c for c in groups[g] if c in index]
        if present and len(present) != len(groups[g]):
            absent = [c for c in groups[g] if c not in index]
            raise RobotLogError(path, f"incomplete optional columns {g}: missing {', '.join(absent)} "
                                      "(give all or none)", line_h)
        optional[g] = bool(present)
    has_phase = "phase" in index
    wanted = required + (groups["tau_cmd"] if optional["tau_cmd"] else []) + \
        (groups["foot_force_z"] if optional["foot_force_z"] else []) + (["phase"] if has_phase else [])
    jcols = [index[c] for c in wanted]
    data = np.empty((len(rows) - 1, len(wanted)))
    lines = np.empty(len(rows) - 1, np.int64)
    for r, (line, row) in enumerate(rows[1:]):
        if len(row) != len(header):
            last = r == len(rows) - 2
            raise RobotLogError(path, f"row has {len(row)} cells but the header has {len(header)}"
                                      + (" (truncated file: partial last row)" if last else ""), line)
        for c, j in enumerate(jcols):
            try:
                v = float(row[j])
            except ValueError:
                raise RobotLogError(path, f"column {wanted[c]!r}: {row[j]!r} is not a number", line) from None
            if not math.isfinite(v):
                raise RobotLogError(path, f"column {wanted[c]!r}: non-finite value {row[j]!r}", line)
            data[r, c] = v
        lines[r] = line
    if len(data) == 0:
        raise RobotLogError(path, "no data rows after the header", line_h)
    t = data[:, 0]
    bad = np.nonzero(np.diff(t) <= 0)[0]
    if len(bad):
        i = int(bad[0]) + 1
        raise RobotLogError(path, f"time {t[i]!r} s after {t[i - 1]!r} s: time must increase strictly", int(lines[i]))
    c = 1
    out = {}
    for g in ("q", "qd", "tau"):
        out[g] = data[:, c:c + 12]
        c += 12
    tau_cmd = ff = phase = None
    if optional["tau_cmd"]:
        tau_cmd = data[:, c:c + 12]
        c += 12
    if optional["foot_force_z"]:
        ff = data[:, c:c + 4]
        c += 4
    if has_phase:
        p = data[:, c]
        nonint = np.nonzero(p != np.round(p))[0]
        if len(nonint):
            raise RobotLogError(path, f"column 'phase': {p[nonint[0]]!r} is not an integer", int(lines[nonint[0]]))
        phase = p.astype(np.int64)
    return RobotLog(t=t, q=out["q"], qd=out["qd"], tau=out["tau"], tau_cmd=tau_cmd, foot_force_z=ff, phase=phase,
                    meta={"file": str(path), "rows": int(len(t)), "has_tau_cmd": optional["tau_cmd"],
                          "has_foot_force": optional["foot_force_z"], "has_phase": has_phase})


def write_robot_log(path: str | Path, log: RobotLog, overwrite: bool = False) -> Path:
    """Write ``log`` as a robot-side log CSV (the format :func:`read_robot_log` reads; exact floats), atomically."""
    g = _robot_columns()
    header = ["time"] + g["q"] + g["qd"] + g["tau"]
    blocks = [np.asarray(log.t, float)[:, None], log.q, log.qd, log.tau]
    if log.tau_cmd is not None:
        header += g["tau_cmd"]
        blocks.append(log.tau_cmd)
    if log.foot_force_z is not None:
        header += g["foot_force_z"]
        blocks.append(log.foot_force_z)
    data = np.concatenate([np.asarray(b, float) for b in blocks], axis=1)
    buf = io.StringIO(newline="")
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header + (["phase"] if log.phase is not None else []))
    for k, row in enumerate(data):
        cells = [repr(float(v)) for v in row]
        if log.phase is not None:
            cells.append(str(int(log.phase[k])))
        w.writerow(cells)
    return files.atomic_write_bytes(path, buf.getvalue().encode(), overwrite=overwrite)


def align(take: MocapTake, robot_log: RobotLog, offset_s: float = 0.0) -> tuple[MocapTake, RobotLog]:
    """Crop ``take`` to its overlap with ``robot_log`` (MoCap time = robot time + ``offset_s``, s); log interpolated.

    Joints, torques and foot forces are interpolated linearly, ``phase`` held from the previous
    sample. Use :func:`resample` first to get the 1 kHz MoCap time line the trial log expects.
    """
    tr = robot_log.t + offset_s
    lo, hi = max(take.t[0], tr[0]), min(take.t[-1], tr[-1])
    sel = (take.t >= lo - 1e-9) & (take.t <= hi + 1e-9)
    if sel.sum() < 2:
        raise ValueError(f"{robot_log.meta.get('file', 'robot log')}: no overlap with the MoCap take "
                         f"{take.meta.get('file', '')} (MoCap {take.t[0]:.3f}..{take.t[-1]:.3f} s, robot log "
                         f"{tr[0]:.3f}..{tr[-1]:.3f} s after offset_s = {offset_s:g} s)")
    tk = replace(take, t=take.t[sel], pos=take.pos[sel], quat=take.quat[sel], dropped=take.dropped[sel],
                 meta=dict(take.meta, robot_offset_s=float(offset_s)))
    k, s = _interp_index(tr, tk.t)

    def lerp(a):
        if a is None:
            return None
        if len(tr) < 2:
            return np.repeat(a[:1], len(k), axis=0)
        return a[k] + s[:, None] * (a[k + 1] - a[k])

    if robot_log.phase is None:
        phase = None
    else:
        phase = robot_log.phase[np.clip(np.searchsorted(tr, tk.t + 1e-12, side="right") - 1, 0, len(tr) - 1)]
    rl = RobotLog(t=tk.t.copy(), q=lerp(robot_log.q), qd=lerp(robot_log.qd), tau=lerp(robot_log.tau),
                  tau_cmd=lerp(robot_log.tau_cmd), foot_force_z=lerp(robot_log.foot_force_z), phase=phase,
                  meta=dict(robot_log.meta, offset_s=float(offset_s), aligned_to=take.meta.get("file")))
    return tk, rl


# --------------------------------------------------------------------------------------------
# Trial log
# --------------------------------------------------------------------------------------------
def build_trial_log(take: MocapTake, robot_log: RobotLog | None = None, *, meta: dict | None = None,
                    offset_s: float = 0.0, rate_hz: float = 1000.0) -> trial.TrialLog:
    """The :class:`~jumpilc_core.trial.TrialLog` (SI units, ``rate_hz`` Hz) of a hardware trial, source "hardware".

    ``take.pos`` is the trunk CoM (see ``marker_to_com``); the log's base frame origin is derived
    from it with the URDF trunk CoM offset so that the log's x, z are the measured CoM. Time starts
    at 0 at the first sample (MoCap time of that sample: ``meta["t0_s"]``). Without a robot log,
    joints and torques are zeros (``meta["joints_available"] = False``); without foot forces,
    take-off/touch-down come from :func:`detect_flight` (``meta["events_from"]``).
    """
    user = dict(meta or {})
    if user.get("source", "hardware") != "hardware":
        raise ValueError(f"a MoCap trial is a hardware trial; meta['source'] = {user['source']!r} is not allowed")
    flight = detect_flight(take)
    tk = take if abs(take.rate_hz - rate_hz) < 1e-9 else resample(take, rate_hz)
    rl = None
    if robot_log is not None:
        tk, rl = align(tk, robot_log, offset_s)
    n = len(tk.t)
    linvel, angvel = take_velocities(tk)
    R = trial.quat_to_matrix(tk.quat)
    c = np.array(robot.load_description().links["trunk"].com)
    rc = R @ c
    base_pos = tk.pos - rc
    base_linvel = linvel - np.cross(angvel, rc)
    foot_force = np.zeros((n, 4, 3))
    has_ff = rl is not None and rl.foot_force_z is not None
    if has_ff:
        foot_force[:, :, 2] = rl.foot_force_z
    zeros = np.zeros((n, 12))
    t0 = float(tk.t[0])
    info = {
        "source": "hardware", "mocap": {k: v for k, v in tk.meta.items() if k != "motive"},
        "motive_metadata": tk.meta.get("motive", {}), "robot_log": None if rl is None else rl.meta.get("file"),
        "robot_offset_s": float(offset_s) if rl is not None else None,
        "joints_available": rl is not None, "foot_forces_available": has_ff,
        "events_from": "foot_force" if has_ff else "mocap_vertical_acceleration",
        "t0_s": t0, "rate_hz": float(tk.rate_hz), "dropped_samples": int(tk.dropped.sum()),
        "code_version": files.code_version(), **user,
    }
    info["source"] = "hardware"
    if rl is None:
        info["joints_note"] = "no robot log: q, qd and torques are zeros"
    log = trial.TrialLog.from_rows(
        tk.t - t0, base_pos, tk.quat, base_linvel, angvel,
        zeros if rl is None else rl.q, zeros if rl is None else rl.qd, foot_force,
        tau_cmd=None if rl is None else rl.tau_cmd, tau_applied=None if rl is None else rl.tau,
        phase=None if rl is None else rl.phase, meta=info)
    if not has_ff:
        _set_events(log, flight, t0)
    return log


def _set_events(log: trial.TrialLog, flight: FlightEvents, t0: float) -> None:
    """Replace the foot-force events of ``log.meta`` by MoCap flight events (times shifted by ``t0``)."""
    end = float(log.t[-1]) if len(log) else 0.0

    def shift(v):
        return None if v is None or not (0.0 <= v - t0 <= end + 1e-9) else float(v - t0)

    takeoff, touchdown = shift(flight.takeoff_s), shift(flight.touchdown_s)
    i_td = None if touchdown is None else int(min(np.searchsorted(log.t, touchdown - 1e-9), len(log) - 1))
    check = log.pitch[i_td:] if i_td is not None else log.pitch[:0]
    log.meta.update({
        "takeoff_t": takeoff, "touchdown_t": touchdown,
        "landing_pitch": None if i_td is None else float(log.pitch[i_td]),
        "bad_landing": bool(np.any(np.abs(check) > trial.BAD_LANDING_PITCH)),
        "max_abs_pitch_after_touchdown": float(np.abs(check).max()) if len(check) else None,
    })


def summarize(take: MocapTake, log: trial.TrialLog | None = None) -> dict:
    """Ingest summary: frames, dropped_frames, rate_hz, duration_s, dx_m, dz_m, pitch_deg, takeoff_s, touchdown_s."""
    valid = np.nonzero(~take.dropped)[0]
    first, last = int(valid[0]), int(valid[-1])
    if log is not None:
        takeoff, touchdown = log.takeoff_t, log.touchdown_t
    else:
        fl = detect_flight(take)
        takeoff = None if fl.takeoff_s is None else fl.takeoff_s - float(take.t[0])
        touchdown = None if fl.touchdown_s is None else fl.touchdown_s - float(take.t[0])
    return {
        "frames": int(len(take)), "dropped_frames": int(take.dropped.sum()), "rate_hz": float(take.rate_hz),
        "duration_s": float(take.t[-1] - take.t[0]),
        "dx_m": float(take.pos[last, 0] - take.pos[first, 0]), "dz_m": float(take.pos[last, 2] - take.pos[first, 2]),
        "pitch_deg": float(np.rad2deg(pitch_from_quat(take.quat[last])[0])),
        "takeoff_s": None if takeoff is None else float(takeoff),
        "touchdown_s": None if touchdown is None else float(touchdown),
    }


# --------------------------------------------------------------------------------------------
# Writing Motive exports (the hardware surrogate and tests)
# --------------------------------------------------------------------------------------------
def write_take(path: str | Path, t: np.ndarray, pos: np.ndarray, quat: np.ndarray, *, rigid_body: str = "Robot",
               rate_hz: float = 240.0, up_axis: str = "y", forward_axis: str = "+x", noise_pos_m: float = 0.0,
               noise_rot_deg: float = 0.0, occluded: tuple[int, ...] = (), seed: int = 0,
               overwrite: bool = False) -> Path:
    """Write a Motive 1.23 CSV export (Quaternion X,Y,Z,W, Meters, Global) of one rigid body, atomically.

    ``t`` (s), ``pos`` (N, 3, m) and ``quat`` (N, 4, w, x, y, z) are in our frame (x forward, z up) and
    are resampled at ``rate_hz`` and mapped into Motive's frame (the inverse of :func:`axis_mapping`);
    optional Gaussian noise (m, deg) and occluded frames (blank cells) make it look like a capture.
    """
    t, pos, quat = np.asarray(t, float), np.asarray(pos, float), _qcontinuous(np.asarray(quat, float))
    n = int(np.floor((t[-1] - t[0]) * rate_hz + 1e-9)) + 1
    tf = t[0] + np.arange(n) / rate_hz
    k, s = _interp_index(t, tf)
    k1 = np.minimum(k + 1, len(t) - 1)
    p = pos[k] + s[:, None] * (pos[k1] - pos[k])
    q = _slerp(quat[k], quat[k1], s)
    rng = np.random.default_rng(seed)
    if noise_pos_m > 0:
        p = p + rng.normal(0.0, noise_pos_m, p.shape)
    if noise_rot_deg > 0:
        rv = rng.normal(0.0, np.deg2rad(noise_rot_deg), (n, 3))
        ang = np.linalg.norm(rv, axis=1)
        axis = rv / np.maximum(ang, 1e-12)[:, None]
        dq = np.concatenate([np.cos(ang / 2)[:, None], axis * np.sin(ang / 2)[:, None]], axis=1)
        q = _qmul(q, dq)
    M = axis_mapping(up_axis, forward_axis)  # p_ours = M p_motive
    pm = p @ M  # = (M^T p^T)^T
    R = trial.quat_to_matrix(q)
    Rm = np.einsum("ji,njk,kl->nil", M, R, M)  # M^T R M
    import mujoco  # its rotation-matrix -> quaternion routine

    qm = np.zeros((n, 4))
    for i in range(n):
        mujoco.mju_mat2Quat(qm[i], Rm[i].ravel())
    occ = set(int(i) for i in occluded)
    meta = ["Format Version", "1.23", "Take Name", Path(path).stem, "Take Notes", "", "Capture Frame Rate",
            f"{rate_hz:.6f}", "Export Frame Rate", f"{rate_hz:.6f}", "Capture Start Time",
            "2026-01-01 10.00.00.000 AM", "Total Frames in Take", str(n), "Total Exported Frames", str(n),
            "Rotation Type", "Quaternion", "Length Units", "Meters", "Coordinate Space", "Global"]
    comps = [("Rotation", a) for a in "XYZW"] + [("Position", a) for a in "XYZ"] + [("Mean Marker Error", "")]
    lines = [",".join(meta), "", ",".join(["", "Type"] + ["Rigid Body"] * len(comps)),
             ",".join(["", "Name"] + [f'"{rigid_body}"'] * len(comps)), ",".join(["", "ID"] + ['"1"'] * len(comps)),
             ",".join(["", ""] + [c for c, _ in comps]), ",".join(["Frame", "Time (Seconds)"] + [a for _, a in comps])]
    for i in range(n):
        cells = [str(i), f"{i / rate_hz:.6f}"]
        if i in occ:
            cells += [""] * len(comps)
        else:
            w_, x_, y_, z_ = qm[i]
            cells += [repr(float(v)) for v in (x_, y_, z_, w_, *pm[i], max(noise_pos_m, 1e-5))]
        lines.append(",".join(cells))
    return files.atomic_write_bytes(path, ("\r\n".join(lines) + "\r\n").encode(), overwrite=overwrite)
