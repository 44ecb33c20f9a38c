"""Quaternions (w, x, y, z; vectorised over leading axes), Euler orders, pitch, and the Motive -> project axes."""

from __future__ import annotations

import numpy as np

from .. import trial_log

ROTATION_ORDERS: tuple[str, ...] = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")
"""Euler orders Motive can export (intrinsic, degrees)."""
UP_AXES: tuple[str, ...] = ("y", "z")
FORWARD_AXES: dict[str, tuple[str, ...]] = {"y": ("+x", "-x", "+z", "-z"), "z": ("+x", "-x", "+y", "-y")}
"""Allowed ``forward_axis`` per ``up_axis``."""


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a * b."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], axis=-1)


def _qconj(q: np.ndarray) -> np.ndarray:
    """Conjugate (the inverse of a unit quaternion)."""
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def _qnormalize(q: np.ndarray) -> np.ndarray:
    """Unit quaternions."""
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
    R = trial_log.quat_to_matrix(np.atleast_2d(quat))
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
