"""Reading the robot's trunk from a C3D file (Vicon, Qualisys and most MoCap systems export it) into a :class:`MocapTake`.

A C3D file holds marker trajectories (``POINT`` data, with ``POINT:LABELS``, ``POINT:RATE``, ``POINT:UNITS``),
not a rigid body's pose. The trunk is the markers whose labels start with ``<rigid body>:`` (Vicon's
``Subject:Marker`` labels; Qualisys exports them likewise), or are exactly the rigid body's name followed by
a number (``Robot1``, ``Robot2``, ...): at least three. Its pose at each frame is found from them as a
rigid body's: the position is the markers' centroid (the pivot; ``marker_to_com`` moves it to the trunk
CoM), the orientation the rotation that best lays the markers of the first frame on the frame's
(Kabsch, least squares). The body's axes are therefore the capture's axes at the first frame, as
Motive aligns a new rigid body's axes with its global ones: the robot must stand level facing
``forward_axis`` when the take starts (it does: a trial starts from rest).

Frames: time is frame / ``POINT:RATE`` (from the header's first frame). A marker is missing at a frame
when its coordinates are NaN or its residual is negative (C3D's invalid point); a frame with fewer
than three of the trunk's markers is occluded, interpolated as Motive's (at most ``max_gap_s``;
leading and trailing ones trimmed). Units: ``POINT:UNITS`` ``mm``, ``cm`` or ``m``. Axes: ``up_axis``
and ``forward_axis`` as for Motive; by default the up axis is the one ``POINT:Y_SCREEN`` names (``+Z``:
Vicon's and Qualisys' default) and Z when the file does not say.

A marker further than :data:`RIGID_TOL_M` (5 mm) from where the frame's fitted pose puts it is left out of that
frame's fit (counted in ``meta["markers_rejected"]``); a frame that keeps fewer than three is occluded. A file
that holds fewer frames than its header declares is refused (cut). Every problem is a :class:`C3dError` naming the
file and the frame (``<file>: frame <n>: ...``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .csvfile import CsvFormatError
from .motive import MocapTake, _apply_offsets, _check_options
from .rotations import _qcontinuous, _slerp

C3D_UNITS = {"mm": 0.001, "cm": 0.01, "m": 1.0}
"""``POINT:UNITS`` -> metres per unit."""
RIGID_TOL_M = 0.005
"""m: the farthest a trunk marker may lie from where the body's fitted pose puts it. A marker further off (a glitch, a
swap with another body's marker) is left out of that frame's fit, if three others remain; else the frame is
occluded (and interpolated, as Motive's)."""


class C3dError(CsvFormatError):
    """A C3D file that cannot be read as a take (message names the file and the frame)."""


def _param(c, group: str, name: str, default=None):
    try:
        return c["parameters"][group][name]["value"]
    except KeyError:
        return default


def read_c3d(path: str | Path, rigid_body: str, *, up_axis: str | None = None, forward_axis: str = "+x",
             max_gap_s: float = 0.05, marker_to_com: Sequence[float] = (0.0, 0.0, 0.0),
             origin: str | Sequence[float] | None = None) -> MocapTake:
    """Read the trunk ``rigid_body`` (its markers) of a C3D file into the project frame (m, s); module docstring."""
    import ezc3d

    path = Path(path)
    if not path.is_file():
        raise C3dError(path, "no such file")
    try:
        c = ezc3d.c3d(str(path))
    except (OSError, RuntimeError, ValueError) as e:
        raise C3dError(path, f"not a readable C3D file ({e}): damaged, cut or another format") from None
    if up_axis is None:
        screen = str((_param(c, "POINT", "Y_SCREEN") or ["+Z"])[0]).strip().upper()
        up_axis = {"+Y": "y", "+Z": "z"}.get(screen)
        if up_axis is None:
            raise C3dError(path, f"POINT:Y_SCREEN {screen!r} names no up axis this reader knows (+Y or +Z); "
                                 "pass the up axis (--up-axis)")
    M, offset = _check_options(path, up_axis, forward_axis, max_gap_s, marker_to_com)
    M = np.asarray(M, float)
    rate = float(c["header"]["points"]["frame_rate"])
    if not (math.isfinite(rate) and rate > 0):
        raise C3dError(path, f"POINT:RATE {rate!r} is not a positive frame rate")
    units = str((_param(c, "POINT", "UNITS") or ["mm"])[0]).strip().lower()
    if units not in C3D_UNITS:
        raise C3dError(path, f"POINT:UNITS {units!r} is not one of {', '.join(C3D_UNITS)}")
    labels = [str(s).strip() for s in _param(c, "POINT", "LABELS", [])]
    idx = _trunk_markers(path, labels, rigid_body)
    pts = np.asarray(c["data"]["points"], float)  # (4, n_points, n_frames)
    if pts.ndim != 3 or pts.shape[1] != len(labels):
        raise C3dError(path, f"the point data ({pts.shape}) do not match its {len(labels)} POINT:LABELS")
    res = np.asarray(c["data"]["meta_points"]["residuals"], float)[0] if "meta_points" in c["data"] else None
    xyz = pts[:3, idx, :].transpose(2, 1, 0) * C3D_UNITS[units]  # (n_frames, n_markers, 3)
    ok = np.all(np.isfinite(xyz), axis=2)
    if res is not None and res.shape == pts.shape[1:]:
        ok &= res[idx, :].T >= 0
    if np.isinf(pts[:3, idx, :]).any():
        f = int(np.argwhere(np.isinf(pts[:3, idx, :]))[0][2])
        raise C3dError(path, f"frame {f + int(c['header']['points']['first_frame'])}: an infinite coordinate")
    first = int(c["header"]["points"]["first_frame"])
    n = xyz.shape[0]
    declared = _declared_frames(path)
    if declared is not None and declared != n:
        raise C3dError(path, f"the header declares {declared} frames but the file holds {n}: truncated or edited")
    if n < 2:
        raise C3dError(path, f"{n} frame: a take of a jump has hundreds")
    valid = ok.sum(axis=1) >= 3
    if not valid.any():
        raise C3dError(path, f"the markers of {rigid_body!r} are never seen three at a time")
    lead, trail = int(np.argmax(valid)), int(np.argmax(valid[::-1]))
    keep = slice(lead, n - trail)
    xyz, ok, valid = xyz[keep], ok[keep], valid[keep]
    frames = np.arange(first + lead, first + n - trail)
    ref_f = int(np.argmax(ok.all(axis=1))) if ok.all(axis=1).any() else None
    if ref_f is None:
        raise C3dError(path, f"no frame shows all {len(idx)} markers of {rigid_body!r} (the body's reference)")
    pos, quat, rejected = _fit_frames(xyz, M, ok, valid, ref_f)
    if not valid.any():
        raise C3dError(path, f"the markers of {rigid_body!r} never keep their shape within {1e3 * RIGID_TOL_M:g} mm")
    lead2, trail2 = int(np.argmax(valid)), int(np.argmax(valid[::-1]))
    if lead2 or trail2:
        keep2 = slice(lead2, len(valid) - trail2)
        pos, quat, valid, frames = pos[keep2], quat[keep2], valid[keep2], frames[keep2]
        lead, trail = lead + lead2, trail + trail2
    quat[valid] = _qcontinuous(quat[valid])
    pos, quat, dropped, n_gaps = _fill(path, frames, pos, quat, valid, rate, max_gap_s)
    pos, o = _apply_offsets(path, pos, quat, offset, origin)
    meta = {"file": str(path), "format": "C3D", "locator": "frame", "rigid_body": rigid_body,
            "markers": [labels[j] for j in idx], "length_units": units, "length_scale_m": C3D_UNITS[units],
            "export_frame_rate_hz": rate, "up_axis": up_axis, "forward_axis": forward_axis,
            "axis_mapping": M.tolist(), "max_gap_s": float(max_gap_s), "marker_to_com_m": offset.tolist(),
            "origin_m": o.tolist(), "first_frame": int(frames[0]), "last_frame": int(frames[-1]),
            "frames": int(len(frames)), "dropped_frames": int(dropped.sum()), "gaps_interpolated": n_gaps,
            "trimmed_frames": [lead, trail], "markers_rejected": rejected, "capture_id": None}
    return MocapTake(t=frames / rate, pos=pos, quat=quat, dropped=dropped, rate_hz=rate, meta=meta,
                     lines=frames.astype(np.int64))


def _fit_frames(xyz: np.ndarray, M: np.ndarray, ok: np.ndarray, valid: np.ndarray,
                ref_f: int) -> tuple[np.ndarray, np.ndarray, int]:
    """The body's pose in each ``valid`` frame (markers ``xyz`` (frames, markers, 3), taken to the project frame by
    ``M``, seen where ``ok``), fitted to frame ``ref_f``'s shape: a marker more than :data:`RIGID_TOL_M` off is left out of that frame's
    fit, and a frame left with fewer than three is no longer valid (``valid`` is updated). (pos, quat, markers left
    out); NaN where not valid."""
    ref = xyz[ref_f] @ M.T  # project frame
    pos = np.full((len(xyz), 3), np.nan)
    quat = np.full((len(xyz), 4), np.nan)
    rejected = 0
    for i in np.flatnonzero(valid):
        m = ok[i].copy()
        cur = xyz[i] @ M.T
        while True:
            pos[i], quat[i], res = _pose(ref[m], cur[m], ref.mean(axis=0) - ref[m].mean(axis=0))
            if res.max() <= RIGID_TOL_M:
                break
            if m.sum() <= 3:
                valid[i] = False
                pos[i], quat[i] = np.nan, np.nan
                break
            m[np.flatnonzero(m)[int(np.argmax(res))]] = False  # the marker furthest off: out of this frame's fit
            rejected += 1
    return pos, quat, rejected


def _declared_frames(path: Path) -> int | None:
    """The frame count the file's own header block declares (words 4 and 5, last - first + 1); None if it cannot tell
    (a big-endian file, or a count past the 16-bit field)."""
    head = path.read_bytes()[:12]
    if len(head) < 12 or head[1] != 0x50:
        return None
    import struct

    first, last = struct.unpack("<2H", head[6:10])
    return None if last in (0, 0xFFFF) or last < first else last - first + 1


def _trunk_markers(path: Path, labels: list[str], rigid_body: str) -> list[int]:
    """Indices of the trunk's markers: ``<rigid_body>:...`` labels, else ``<rigid_body><number>`` ones."""
    idx = [j for j, s in enumerate(labels) if s.startswith(f"{rigid_body}:")]
    if not idx:
        idx = [j for j, s in enumerate(labels) if s.startswith(rigid_body) and s[len(rigid_body):].isdigit()]
    if len(idx) < 3:
        subjects = sorted({s.split(":")[0] for s in labels if ":" in s})
        raise C3dError(path, f"rigid body {rigid_body!r}: {len(idx)} markers labelled '{rigid_body}:<marker>' "
                             f"(at least 3 make a pose); subjects in the file: {', '.join(subjects) or 'none'}; "
                             f"labels: {', '.join(labels[:12])}{' ...' if len(labels) > 12 else ''}")
    return idx


def _pose(ref: np.ndarray, cur: np.ndarray, shift: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centroid (of all the body's markers, from the ones seen), quaternion (w, x, y, z) laying ``ref`` on ``cur``, and
    each seen marker's distance from where that pose puts it (m).

    ``shift``: the full marker set's centroid less the seen markers' in the reference, rotated along.
    """
    a, b = ref - ref.mean(axis=0), cur - cur.mean(axis=0)
    u, _, vt = np.linalg.svd(b.T @ a)
    d = np.sign(np.linalg.det(u @ vt))
    R = u @ np.diag([1.0, 1.0, d]) @ vt
    res = np.linalg.norm(b - a @ R.T, axis=1)
    return cur.mean(axis=0) + R @ shift, _quat_of(R), res


def _quat_of(R: np.ndarray) -> np.ndarray:
    """The unit quaternion (w, x, y, z), w >= 0, of a rotation matrix."""
    w = math.sqrt(max(0.0, 1.0 + R[0, 0] + R[1, 1] + R[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1.0 + R[0, 0] - R[1, 1] - R[2, 2])) / 2, R[2, 1] - R[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1.0 - R[0, 0] + R[1, 1] - R[2, 2])) / 2, R[0, 2] - R[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1.0 - R[0, 0] - R[1, 1] + R[2, 2])) / 2, R[1, 0] - R[0, 1])
    q = np.array([w, x, y, z])
    return q / np.linalg.norm(q)


def _fill(path: Path, frames: np.ndarray, pos: np.ndarray, quat: np.ndarray, valid: np.ndarray, rate: float,
          max_gap_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Interpolate the occluded runs (positions linearly, orientations slerp); one longer than ``max_gap_s`` raises."""
    dropped = ~valid
    max_frames = int(math.floor(max_gap_s * rate + 1e-9))
    d = np.diff(np.concatenate([[0], dropped.astype(np.int8), [0]]))
    n_gaps = 0
    for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)):
        if b - a > max_frames:
            raise C3dError(path, f"frame {frames[a]}: the trunk's markers are lost for {b - a} frames "
                                 f"({1e3 * (b - a) / rate:.1f} ms), longer than max_gap_s = {1e3 * max_gap_s:g} ms")
        s = (np.arange(a, b) - (a - 1)) / (b - a + 1)
        pos[a:b] = pos[a - 1] + s[:, None] * (pos[b] - pos[a - 1])
        quat[a:b] = _slerp(np.broadcast_to(quat[a - 1], (b - a, 4)), np.broadcast_to(quat[b], (b - a, 4)), s)
        n_gaps += 1
    return pos, _qcontinuous(quat), dropped, n_gaps


def write_c3d(path: str | Path, t: np.ndarray, pos: np.ndarray, quat: np.ndarray, *, rigid_body: str = "Robot",
              rate_hz: float = 240.0, markers_body: np.ndarray | None = None, units: str = "mm",
              occluded: tuple[int, ...] = ()) -> Path:
    """Write a C3D file (ezc3d's writer; Z up, X forward) of a trunk's markers from its pose (project frame, m, s).

    ``markers_body``: (n, 3) marker positions in the body frame, m (default: four markers 10 cm around the
    pivot, centred on it). Frames in ``occluded`` get every marker invalid (residual -1). For tests and the surrogate.
    """
    import ezc3d

    from .. import trial_log
    from .timeline import _interp_index

    mk = np.array([[0.1, 0.05, 0.03], [0.1, -0.05, -0.03], [-0.1, 0.05, -0.03], [-0.1, -0.05, 0.03]]) \
        if markers_body is None else np.asarray(markers_body, float)
    t = np.asarray(t, float)
    n = int(np.floor((t[-1] - t[0]) * rate_hz + 1e-9)) + 1
    tf = t[0] + np.arange(n) / rate_hz
    k, s = _interp_index(t, tf)
    k1 = np.minimum(k + 1, len(t) - 1)
    p = pos[k] + s[:, None] * (pos[k1] - pos[k])
    q = _slerp(_qcontinuous(np.asarray(quat, float))[k], _qcontinuous(np.asarray(quat, float))[k1], s)
    R = trial_log.quat_to_matrix(q)
    world = p[:, None, :] + np.einsum("nij,mj->nmi", R, mk)  # (n, markers, 3): x forward, y left, z up (Z up)
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [float(rate_hz)]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(f"{rigid_body}:M{i + 1}" for i in range(len(mk)))
    c["parameters"]["POINT"]["UNITS"]["value"] = [units]
    c.add_parameter("POINT", "Y_SCREEN", ["+Z"])
    pts = np.ones((4, len(mk), n))
    pts[:3] = world.transpose(2, 1, 0) / C3D_UNITS[units]
    res = np.zeros((1, len(mk), n))
    for i in occluded:
        pts[:3, :, i] = np.nan
        res[0, :, i] = -1.0
    c["data"]["points"] = pts
    c["data"]["meta_points"]["residuals"] = res
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.c3d")  # ezc3d writes a .c3d name
    try:
        c.write(str(tmp))
        os.replace(tmp, path)  # atomic: a reader never sees half a file
    finally:
        if tmp.exists():
            tmp.unlink()
    return path
