"""The robot-side log CSV (joints, torques, foot forces, phase; columns in the :mod:`jumpilc_core.io.mocap` docstring).

:func:`read_robot_log` runs :func:`_robot_header` (columns present, required and optional),
:func:`_robot_rows` (the numbers, row by row), :func:`_check_robot_time` and :func:`_robot_log_from`
(the column groups, ``phase`` checked to be integer); :func:`write_robot_log` writes the same format.
"""

from __future__ import annotations

import codecs
import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import files
from ...model import robot
from ..numeric_csv import format_numeric_rows, plain_numeric_rows
from .csvfile import RobotLogError, _is_blank, _read_rows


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
    lines: np.ndarray | None = None  # (N,) where each sample is in its file: 1-based line (CSV) or message (bag)

    def __len__(self) -> int:
        return len(self.t)

    def where(self, i: int) -> str:
        """Sample ``i``'s place in its file, for a message: its line (a CSV) or its message number, and its time."""
        unit = self.meta.get("locator", "line")
        at = f"{unit} {int(self.lines[i])}" if self.lines is not None else f"sample {i}"
        return f"{self.meta.get('file', 'the robot log')}: {at} (t = {self.t[i]:.4f} s)"


@dataclass(frozen=True)
class _RobotHeader:
    """The header line of a robot log and the columns to read, in order."""

    line: int  # 1-based line of the header
    width: int  # number of header cells
    wanted: list  # column names read: time, q, qd, tau, [tau_cmd], [foot_force_z], [phase]
    jcols: list  # their cell indices
    has_tau_cmd: bool
    has_foot_force: bool
    has_phase: bool


def _robot_columns() -> dict[str, list[str]]:
    """Column names per group: q, qd, tau, tau_cmd (robot.JOINT_NAMES), foot_force_z (robot.LEGS)."""
    j = robot.JOINT_NAMES
    return {"q": [f"q_{n}" for n in j], "qd": [f"qd_{n}" for n in j], "tau": [f"tau_{n}" for n in j],
            "tau_cmd": [f"tau_cmd_{n}" for n in j], "foot_force_z": [f"foot_force_{leg}_z" for leg in robot.LEGS]}


def read_robot_log(path: str | Path) -> RobotLog:
    """Read a robot-side log CSV (columns in the package docstring; SI units) into a :class:`RobotLog`."""
    path = Path(path)
    fast = _read_plain(path)
    if fast is not None:
        return fast
    rows = [(ln, r) for ln, r in _read_rows(path, RobotLogError) if not _is_blank(r)]
    if not rows:
        raise RobotLogError(path, "empty file", 1)
    h = _robot_header(path, rows[0])
    data, lines = _robot_rows(path, rows, h)
    _check_robot_time(path, data[:, 0], lines)
    return _robot_log_from(path, data, lines, h)


def _read_plain(path: Path) -> RobotLog | None:
    """The log of a plain file (the header on line 1, then only whole rows of finite numbers, as a robot and
    :func:`write_robot_log` write it) read in one compiled pass
    (:func:`jumpilc_core.io.numeric_csv.plain_numeric_rows`); None for any other file, which :func:`read_robot_log`
    then reads row by row (naming the first bad row, column and value)."""
    try:
        raw = path.read_bytes()
    except OSError:
        return None
    raw = raw[3:] if raw.startswith(codecs.BOM_UTF8) else raw
    nl = raw.find(b"\n")
    try:
        header = next(csv.reader([raw[:nl].decode("utf-8")])) if nl > 0 else []
    except (UnicodeDecodeError, csv.Error):
        return None
    if _is_blank(header):
        return None
    h = _robot_header(path, (1, header))
    data = plain_numeric_rows(raw, nl + 1, h.width)
    data = None if data is None else data[:, h.jcols]
    if data is None or not len(data) or not np.isfinite(data).all():
        return None
    lines = np.arange(2, 2 + len(data), dtype=np.int64)
    _check_robot_time(path, data[:, 0], lines)
    return _robot_log_from(path, data, lines, h)


def _robot_header(path: Path, first: tuple[int, list[str]]) -> _RobotHeader:
    """Check the header line (no duplicates, required columns, optional groups all or none)."""
    line_h, header = first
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
    return _RobotHeader(line=line_h, width=len(header), wanted=wanted, jcols=[index[c] for c in wanted],
                        has_tau_cmd=optional["tau_cmd"], has_foot_force=optional["foot_force_z"], has_phase=has_phase)


def _robot_rows(path: Path, rows: list[tuple[int, list[str]]], h: _RobotHeader) -> tuple[np.ndarray, np.ndarray]:
    """(R, len(wanted)) finite numbers of the data rows and the 1-based line of each row.

    A file whose every row is whole and every wanted cell a finite number (Python's ``float``) is read in one pass;
    any other is read row by row, which names the first bad row, column and value."""
    body = rows[1:]
    if body and all(len(row) == h.width for _, row in body):
        try:
            data = np.array(list(map(float, (row[j] for _, row in body for j in h.jcols)))).reshape(len(body), -1)
        except ValueError:
            data = None
        if data is not None and np.isfinite(data).all():
            return data, np.array([line for line, _ in body], np.int64)
    data = np.empty((len(rows) - 1, len(h.wanted)))
    lines = np.empty(len(rows) - 1, np.int64)
    for r, (line, row) in enumerate(rows[1:]):
        if len(row) != h.width:
            last = r == len(rows) - 2
            raise RobotLogError(path, f"row has {len(row)} cells but the header has {h.width}"
                                      + (" (truncated file: partial last row)" if last else ""), line)
        for c, j in enumerate(h.jcols):
            try:
                v = float(row[j])
            except ValueError:
                raise RobotLogError(path, f"column {h.wanted[c]!r}: {row[j]!r} is not a number", line) from None
            if not math.isfinite(v):
                raise RobotLogError(path, f"column {h.wanted[c]!r}: non-finite value {row[j]!r}", line)
            data[r, c] = v
        lines[r] = line
    if len(data) == 0:
        raise RobotLogError(path, "no data rows after the header", h.line)
    return data, lines


def _check_robot_time(path: Path, t: np.ndarray, lines: np.ndarray) -> None:
    """Robot time must increase strictly."""
    bad = np.nonzero(np.diff(t) <= 0)[0]
    if len(bad):
        i = int(bad[0]) + 1
        raise RobotLogError(path, f"time {t[i]!r} s after {t[i - 1]!r} s: time must increase strictly", int(lines[i]))


def _robot_log_from(path: Path, data: np.ndarray, lines: np.ndarray, h: _RobotHeader) -> RobotLog:
    """Split the columns of ``data`` (in ``h.wanted`` order) into a :class:`RobotLog`; ``phase`` must be integer."""
    t = data[:, 0]
    c = 1
    out = {}
    for g in ("q", "qd", "tau"):
        out[g] = data[:, c:c + 12]
        c += 12
    tau_cmd = ff = phase = None
    if h.has_tau_cmd:
        tau_cmd = data[:, c:c + 12]
        c += 12
    if h.has_foot_force:
        ff = data[:, c:c + 4]
        c += 4
    if h.has_phase:
        p = data[:, c]
        nonint = np.nonzero(p != np.round(p))[0]
        if len(nonint):
            raise RobotLogError(path, f"column 'phase': {p[nonint[0]]!r} is not an integer", int(lines[nonint[0]]))
        phase = p.astype(np.int64)
    return RobotLog(t=t, q=out["q"], qd=out["qd"], tau=out["tau"], tau_cmd=tau_cmd, foot_force_z=ff, phase=phase,
                    meta={"file": str(path), "format": "robot-log CSV", "rows": int(len(t)), "has_tau_cmd": h.has_tau_cmd,
                          "has_foot_force": h.has_foot_force, "has_phase": h.has_phase}, lines=lines.copy())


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
    if log.phase is not None:
        header.append("phase")
        blocks.append(np.asarray(log.phase, np.int64).astype(float)[:, None])  # "%.17g" of an integer: its digits
    data = np.concatenate([np.asarray(b, float) for b in blocks], axis=1)
    buf = io.StringIO(newline="")
    csv.writer(buf, lineterminator="\n").writerow(header)
    # '%.17g' gives back every float exactly (as repr does)
    return files.atomic_write_bytes(path, buf.getvalue().encode() + format_numeric_rows(data, "%.17g"),
                                    overwrite=overwrite)
