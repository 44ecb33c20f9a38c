"""Writing Motive exports (the hardware surrogate and tests): the inverse of :func:`~jumpilc_core.io.mocap.read_take`."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import files, trial_log
from .rotations import _qcontinuous, _qmul, _slerp, axis_mapping
from .timeline import _interp_index


def write_take(path: str | Path, t: np.ndarray, pos: np.ndarray, quat: np.ndarray, *, rigid_body: str = "Robot",
               rate_hz: float = 240.0, up_axis: str = "y", forward_axis: str = "+x", noise_pos_m: float = 0.0,
               noise_rot_deg: float = 0.0, occluded: tuple[int, ...] = (), seed: int = 0,
               overwrite: bool = False, capture_start: str = "2026-01-01 10.00.00.000 AM") -> Path:
    """Write a Motive 1.23 CSV export (Quaternion X,Y,Z,W, Meters, Global) of one rigid body, atomically.

    ``t`` (s), ``pos`` (N, 3, m) and ``quat`` (N, 4, w, x, y, z) are in our frame (x forward, z up) and
    are resampled at ``rate_hz`` and mapped into Motive's frame (the inverse of :func:`axis_mapping`);
    optional Gaussian noise (m, deg) and occluded frames (blank cells) make it look like a capture.
    ``capture_start``: the Capture Start Time it records (with the Take Name, the file's stem, it names the capture).
    """
    p, q = _captured_pose(t, pos, quat, rate_hz, noise_pos_m, noise_rot_deg, seed)
    pm, qm = _to_motive_frame(p, q, up_axis, forward_axis)
    text = _motive_text(path, pm, qm, rigid_body, rate_hz, noise_pos_m, occluded, capture_start)
    return files.atomic_write_bytes(path, text.encode(), overwrite=overwrite)


def _captured_pose(t, pos, quat, rate_hz: float, noise_pos_m: float, noise_rot_deg: float,
                   seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Positions and quaternions (our frame) on the ``rate_hz`` frame grid from ``t[0]``, with the optional noise."""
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
    return p, q


def _to_motive_frame(p: np.ndarray, q: np.ndarray, up_axis: str, forward_axis: str) -> tuple[np.ndarray, np.ndarray]:
    """Positions and quaternions (w, x, y, z) in Motive's frame: p_motive = M^T p, R_motive = M^T R M."""
    n = len(p)
    M = axis_mapping(up_axis, forward_axis)  # p_ours = M p_motive
    pm = p @ M  # = (M^T p^T)^T
    R = trial_log.quat_to_matrix(q)
    Rm = np.einsum("ji,njk,kl->nil", M, R, M)  # M^T R M
    import mujoco  # its rotation-matrix -> quaternion routine

    qm = np.zeros((n, 4))
    for i in range(n):
        mujoco.mju_mat2Quat(qm[i], Rm[i].ravel())
    return pm, qm


def _motive_text(path: str | Path, pm: np.ndarray, qm: np.ndarray, rigid_body: str, rate_hz: float,
                 noise_pos_m: float, occluded: tuple[int, ...], capture_start: str) -> str:
    """The CSV text (CRLF) of a Motive 1.23 export of one rigid body named after ``path``; ``occluded`` frames blank."""
    n = len(pm)
    occ = set(int(i) for i in occluded)
    meta = ["Format Version", "1.23", "Take Name", Path(path).stem, "Take Notes", "", "Capture Frame Rate",
            f"{rate_hz:.6f}", "Export Frame Rate", f"{rate_hz:.6f}", "Capture Start Time",
            capture_start, "Total Frames in Take", str(n), "Total Exported Frames", str(n),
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
    return "\r\n".join(lines) + "\r\n"
