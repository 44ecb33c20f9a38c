"""Reading one rigid body from an OptiTrack Motive CSV export into a :class:`MocapTake`.

The file layout, the axis mapping and the gap rules are documented in the :mod:`jumpilc_core.io.mocap`
package docstring. :func:`read_take` runs these stages in order, each a function of its own:

1. options: :func:`_check_options` (axes, ``max_gap_s``, ``marker_to_com``);
2. header: :func:`~jumpilc_core.io.mocap.motive_header._read_header` (metadata, Type/Name/ID/Parent,
   component and axis rows, the rigid body's columns);
3. frame grid: :func:`_data_rows` (frames, times, pose cells), :func:`_check_frame_times` (Time
   column against Frame / rate, missing frame numbers), :func:`_frame_grid` (full frame grid,
   occluded frames, leading/trailing occlusions trimmed);
4. axis mapping: :func:`_project_pose` (Motive -> project coordinates, quaternion or Euler, units);
5. gap filling: :func:`_fill_gaps` (short occlusions interpolated, long ones raise);
6. offsets: :func:`_apply_offsets` (``marker_to_com``, then ``origin``);
7. :func:`_take_meta` (the take's ``meta``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import trial_log
from .csvfile import MotiveCsvError, _cell, _is_blank, _is_number, _read_rows
from .motive_header import _Header, _read_header
from .rotations import _qcontinuous, _slerp, axis_mapping, euler_to_quat


@dataclass(frozen=True, eq=False)
class MocapTake:
    """One rigid body's trajectory in the project frame (x forward, y left, z up; m, s)."""

    t: np.ndarray  # (N,) s, Frame / Export Frame Rate
    pos: np.ndarray  # (N, 3) m, CoM (pivot + marker_to_com) minus origin, project frame
    quat: np.ndarray  # (N, 4) w, x, y, z: body orientation in the project frame, sign-continuous
    dropped: np.ndarray  # (N,) bool: occluded in the export (value interpolated)
    rate_hz: float  # sample rate of t, Hz
    meta: dict = field(default_factory=dict)  # Motive metadata, units, file, rigid body, options
    lines: np.ndarray | None = None  # (N,) where each sample is in its file: 1-based line (CSV) or frame (C3D)

    def where(self, i: int) -> str:
        """Sample ``i``'s place in its file, for a message: its line (a text file) or its frame, and its time."""
        unit = self.meta.get("locator", "line")
        at = f"{unit} {int(self.lines[i])}" if self.lines is not None else f"sample {i}"
        return f"{self.meta.get('file', 'the take')}: {at} (t = {self.t[i]:.4f} s)"

    def __len__(self) -> int:
        return len(self.t)


@dataclass(frozen=True, eq=False)
class _Samples:
    """The data rows as read: one entry per row present in the file."""

    frames: np.ndarray  # (R,) int64 frame numbers, strictly increasing
    times: np.ndarray  # (R,) Time column, s
    lines: np.ndarray  # (R,) 1-based line of each row
    raw: list  # R lists of pose cells (rotation then position columns; NaN where blank)
    errs: list  # mean marker error cells (file units; NaN where blank or unreadable); empty without the column


@dataclass(frozen=True, eq=False)
class _Grid:
    """The pose cells on the full frame grid, leading/trailing occluded frames trimmed."""

    vals: np.ndarray  # (N, 7 or 6) pose cells, NaN on occluded frames
    valid: np.ndarray  # (N,) bool: the whole pose is present
    line_of: np.ndarray  # (N,) line of each frame's row (of the next row present for an absent frame)
    frames: np.ndarray  # (N,) frame numbers
    lead: int  # occluded frames trimmed at the start
    trail: int  # ... and at the end


def read_take(path: str | Path, rigid_body: str, *, up_axis: str = "y", forward_axis: str = "+x",
              max_gap_s: float = 0.05, marker_to_com: Sequence[float] = (0.0, 0.0, 0.0),
              origin: str | Sequence[float] | None = None) -> MocapTake:
    """Read ``rigid_body`` from a Motive CSV export into the project frame (m, s); see the package docstring.

    ``max_gap_s``: longest occlusion (s of missing frames) that is interpolated. ``marker_to_com``:
    pivot-to-CoM offset (m, body frame x forward, y left, z up). ``origin``: None, ``"first"`` (the
    first frame's position), ``"first_xy"`` (its horizontal part) or a point (m, project frame),
    subtracted from every position.
    """
    path = Path(path)
    M, offset = _check_options(path, up_axis, forward_axis, max_gap_s, marker_to_com)
    rows = _read_rows(path, MotiveCsvError, require_line_end=True)
    h = _read_header(path, rows, rigid_body)
    samples = _data_rows(path, rows, h)
    _check_total_frames(path, h, samples)
    time_err, max_gap_frames = _check_frame_times(path, samples, h.rate, max_gap_s)
    grid = _frame_grid(path, samples, len(h.pose_cols), rigid_body)
    pos, quat = _project_pose(path, grid, h, M)
    pos, quat, dropped, n_gaps = _fill_gaps(path, rigid_body, grid, pos, quat, h.rate, max_gap_frames, max_gap_s)
    pos, o = _apply_offsets(path, pos, quat, offset, origin)
    info = _take_meta(path, rigid_body, h, samples, grid, dropped, n_gaps, time_err, up_axis=up_axis,
                      forward_axis=forward_axis, M=M, max_gap_s=max_gap_s, offset=offset, o=o)
    return MocapTake(t=grid.frames / h.rate, pos=pos, quat=quat, dropped=dropped, rate_hz=float(h.rate), meta=info,
                     lines=grid.line_of.copy())


def _check_options(path: Path, up_axis: str, forward_axis: str, max_gap_s: float,
                   marker_to_com: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """The axis mapping M and the CoM offset (m) of :func:`read_take`'s options, checked before the file is read."""
    try:
        M = axis_mapping(up_axis, forward_axis)
    except ValueError as e:
        raise MotiveCsvError(path, str(e)) from None
    if not (max_gap_s >= 0 and math.isfinite(max_gap_s)):
        raise MotiveCsvError(path, f"max_gap_s must be a finite number >= 0, got {max_gap_s!r}")
    offset = np.asarray(marker_to_com, float)
    if offset.shape != (3,) or not np.all(np.isfinite(offset)):
        raise MotiveCsvError(path, f"marker_to_com must be 3 finite numbers (m), got {marker_to_com!r}")
    return M, offset


# --------------------------------------------------------------------------------------------
# Frame grid
# --------------------------------------------------------------------------------------------
def _data_rows(path: Path, rows: list[tuple[int, list[str]]], h: _Header) -> _Samples:
    """Frame number, time, line and pose cells of every non-blank row after the axis row."""
    frames, times, lines, raw, errs = [], [], [], [], []
    last_line = rows[-1][0]
    for line, row in rows[h.first_data:]:
        if _is_blank(row):
            continue
        frame, time = _frame_and_time(path, line, row, h.width, line == last_line)
        if frames and frame <= frames[-1]:
            raise MotiveCsvError(path, f"frame {frame} after frame {frames[-1]}: frame numbers must increase "
                                       "strictly (non-monotonic frames)", line)
        vals = _pose_cells(path, line, row, h)
        if h.cols.err is not None:
            errs.append(_marker_error(row[h.cols.err]))
        frames.append(frame)
        times.append(time)
        lines.append(line)
        raw.append(vals)
    if not frames:
        raise MotiveCsvError(path, "no data rows after the header", h.line_axis)
    return _Samples(frames=np.array(frames, np.int64), times=np.array(times), lines=np.array(lines), raw=raw,
                    errs=errs)


def _check_total_frames(path: Path, h: _Header, s: _Samples) -> None:
    """The data rows are the "Total Exported Frames" the metadata declares, if it does (as rows, or frames spanned).

    Motive writes one row per exported frame; a file cut at a row boundary parses cleanly but is short.
    """
    raw = h.meta.get("Total Exported Frames")
    if raw is None or not raw.strip():
        return
    if not raw.strip().isdigit():
        raise MotiveCsvError(path, f"metadata 'Total Exported Frames' is not a whole number: {raw!r}", h.line_meta)
    total, rows = int(raw), len(s.frames)
    span = int(s.frames[-1] - s.frames[0]) + 1
    if total not in (rows, span):
        raise MotiveCsvError(path, f"the metadata declares {total} exported frames (Total Exported Frames) but the "
                                   f"file has {rows} data rows (frames {s.frames[0]}-{s.frames[-1]}): truncated or "
                                   "edited export", int(s.lines[-1]))


def _frame_and_time(path: Path, line: int, row: list[str], width: int, last: bool) -> tuple[int, float]:
    """The Frame and Time cells of a data row of the header's width (``last``: the file's last row)."""
    if len(row) != width:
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
    return frame, time


def _pose_cells(path: Path, line: int, row: list[str], h: _Header) -> list[float]:
    """The rigid body's rotation and position cells of one data row as floats (NaN where blank)."""
    vals = []
    for j in h.pose_cols:
        c = row[j].strip()
        if not c:
            vals.append(np.nan)
            continue
        try:
            v = float(c)
        except ValueError:
            raise MotiveCsvError(path, f"column {j + 1} ({_cell(h.component[1], j)} {_cell(h.axes, j)}): "
                                       f"{c!r} is not a number", line) from None
        if math.isinf(v):
            raise MotiveCsvError(path, f"column {j + 1}: infinite value {c!r}", line)
        vals.append(v)
    return vals


def _marker_error(cell: str) -> float:
    """A Mean Marker Error cell (file units); NaN when blank or not a number."""
    try:
        return float(cell) if cell.strip() else np.nan
    except ValueError:
        return np.nan


def _check_frame_times(path: Path, s: _Samples, rate: float, max_gap_s: float) -> tuple[np.ndarray, int]:
    """Time column within half a frame of Frame / rate, no run of missing frame numbers over ``max_gap_s``.

    Returns the Time column's error (s) per row and the longest interpolated gap in frames.
    """
    time_err = np.abs(s.times - s.frames / rate)
    bad_t = np.nonzero(time_err > 0.5 / rate)[0]
    if len(bad_t):
        i = int(bad_t[0])
        raise MotiveCsvError(path, f"Time {s.times[i]:.6f} s disagrees with Frame {s.frames[i]} / Export Frame "
                                   f"Rate {rate:g} Hz = {s.frames[i] / rate:.6f} s", int(s.lines[i]))
    max_gap_frames = int(math.floor(max_gap_s * rate + 1e-9))
    jumps = np.nonzero(np.diff(s.frames) - 1 > max_gap_frames)[0]
    if len(jumps):
        i = int(jumps[0]) + 1
        n_miss = int(s.frames[i] - s.frames[i - 1] - 1)
        raise MotiveCsvError(path, f"{n_miss} frames missing before frame {s.frames[i]} ({n_miss / rate * 1e3:.1f} ms)"
                                   f", longer than max_gap_s = {max_gap_s * 1e3:g} ms", int(s.lines[i]))
    return time_err, max_gap_frames


def _frame_grid(path: Path, s: _Samples, n_cols: int, rigid_body: str) -> _Grid:
    """The pose cells on every frame number from the first to the last (absent frames are occluded), trimmed."""
    f0 = int(s.frames[0])
    n = int(s.frames[-1]) - f0 + 1
    idx = s.frames - f0
    vals = np.full((n, n_cols), np.nan)
    vals[idx] = np.array(s.raw, float)
    # the line of each frame's row or, for a frame absent from the file, of the next row present
    line_of = s.lines[np.minimum(np.searchsorted(idx, np.arange(n)), len(s.lines) - 1)]
    valid = np.all(np.isfinite(vals), axis=1)
    if not valid.any():
        raise MotiveCsvError(path, f"rigid body {rigid_body!r} is never tracked (every pose cell blank)",
                             int(s.lines[0]))
    lead = int(np.argmax(valid))
    trail = int(np.argmax(valid[::-1]))
    keep = slice(lead, n - trail)
    return _Grid(vals=vals[keep], valid=valid[keep], line_of=line_of[keep], frames=np.arange(f0 + lead, f0 + n - trail),
                 lead=lead, trail=trail)


# --------------------------------------------------------------------------------------------
# Axis mapping, gaps, offsets
# --------------------------------------------------------------------------------------------
def _project_pose(path: Path, grid: _Grid, h: _Header, M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions (m) and unit, sign-continuous quaternions (w, x, y, z) in the project frame; NaN on occluded frames."""
    vals, valid = grid.vals, grid.valid
    if h.euler:
        q_m = euler_to_quat(vals[:, :3], h.rotation_type)
        p_m = vals[:, 3:6]
    else:
        q_m = np.concatenate([vals[:, 3:4], vals[:, 0:3]], axis=1)  # X, Y, Z, W -> w, x, y, z
        p_m = vals[:, 4:7]
    pos = (p_m * h.scale) @ M.T
    quat = np.concatenate([q_m[:, :1], q_m[:, 1:] @ M.T], axis=1)
    norms = np.linalg.norm(quat, axis=1)
    bad_norm = valid & ~(norms > 1e-6)
    if bad_norm.any():
        i = int(np.argmax(bad_norm))
        raise MotiveCsvError(path, "zero rotation quaternion", int(grid.line_of[i]))
    quat[valid] = _qcontinuous(quat[valid] / norms[valid, None])
    return pos, quat


def _fill_gaps(path: Path, rigid_body: str, grid: _Grid, pos: np.ndarray, quat: np.ndarray, rate: float,
               max_gap_frames: int, max_gap_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Interpolate the occluded runs (in place): positions linearly, orientations by slerp; too long a run raises.

    Returns positions, quaternions, the occluded-frame flags and the number of runs interpolated.
    """
    dropped = ~grid.valid
    n_gaps = 0
    if dropped.any():
        d = np.diff(np.concatenate([[0], dropped.astype(np.int8), [0]]))
        starts, ends = np.nonzero(d == 1)[0], np.nonzero(d == -1)[0]  # [start, end) runs, interior only
        for a, b in zip(starts, ends):
            length = b - a
            if length > max_gap_frames:
                kind = "NaN/blank burst" if np.isnan(grid.vals[a:b]).all() else "untracked"
                raise MotiveCsvError(path, f"rigid body {rigid_body!r} {kind}: {length} frames "
                                           f"({length / rate * 1e3:.1f} ms) from frame {grid.frames[a]}, longer "
                                           f"than max_gap_s = {max_gap_s * 1e3:g} ms", int(grid.line_of[a]))
            s = (np.arange(a, b) - (a - 1)) / (length + 1)
            pos[a:b] = pos[a - 1] + s[:, None] * (pos[b] - pos[a - 1])
            quat[a:b] = _slerp(np.broadcast_to(quat[a - 1], (length, 4)), np.broadcast_to(quat[b], (length, 4)), s)
            n_gaps += 1
        quat = _qcontinuous(quat)
    return pos, quat, dropped, n_gaps


def _apply_offsets(path: Path, pos: np.ndarray, quat: np.ndarray, offset: np.ndarray,
                   origin: str | Sequence[float] | None) -> tuple[np.ndarray, np.ndarray]:
    """Move the pivot to the CoM (p + R offset), then subtract the origin; returns positions and the origin (m)."""
    if np.any(offset != 0):
        pos = pos + trial_log.quat_to_matrix(quat) @ offset
    o = _origin_point(path, pos, origin)
    return pos - o, o


def _origin_point(path: Path, pos: np.ndarray, origin: str | Sequence[float] | None) -> np.ndarray:
    """The ground origin (m, project frame) that ``origin`` names, given the CoM positions."""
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
    return o


def _capture_id(meta: dict) -> str | None:
    """The capture a Motive export is of (its Take Name and Capture Start Time; a re-export keeps both), or None."""
    name, start = (meta.get(k, "").strip() for k in ("Take Name", "Capture Start Time"))
    return f"motive:{name}@{start}" if name and start else None


def _take_meta(path: Path, rigid_body: str, h: _Header, s: _Samples, grid: _Grid, dropped: np.ndarray,
               n_gaps: int, time_err: np.ndarray, *, up_axis: str, forward_axis: str, M: np.ndarray,
               max_gap_s: float, offset: np.ndarray, o: np.ndarray) -> dict:
    """``MocapTake.meta``: file, rigid body, Motive metadata, units, options and what was repaired."""
    meta, scale = h.meta, h.scale
    errs_a = np.array(s.errs, float) * scale if s.errs else np.array([])
    return {
        "file": str(path), "format": "Motive CSV", "locator": "line", "rigid_body": rigid_body,
        "rigid_body_id": h.cols.rb_id, "capture_id": _capture_id(meta),
        "format_version": meta.get("Format Version"), "take_name": meta.get("Take Name"),
        "rotation_type": h.rotation_type, "length_units": meta.get("Length Units"), "length_scale_m": scale,
        "coordinate_space": h.space, "export_frame_rate_hz": h.rate,
        "capture_frame_rate_hz": (float(meta["Capture Frame Rate"])
                                  if _is_number(meta.get("Capture Frame Rate", "")) else None),
        "up_axis": str(up_axis).lower(), "forward_axis": str(forward_axis).lower(), "axis_mapping": M.tolist(),
        "max_gap_s": float(max_gap_s), "marker_to_com_m": offset.tolist(), "origin_m": o.tolist(),
        "first_frame": int(grid.frames[0]), "last_frame": int(grid.frames[-1]),
        "frames": int(len(grid.frames)), "dropped_frames": int(dropped.sum()), "gaps_interpolated": n_gaps,
        "trimmed_frames": [grid.lead, grid.trail], "time_column_max_error_s": float(time_err.max()),
        "extra_columns": h.extra, "rigid_bodies": h.rigid_bodies,
        "mean_marker_error_median_m": float(np.nanmedian(errs_a)) if np.isfinite(errs_a).any() else None,
        "motive": meta,
    }
