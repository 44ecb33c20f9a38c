"""A take's time line: interpolation indices, uniform resampling and velocities by central differences."""

from __future__ import annotations

import math

import numpy as np

from .motive import MocapTake
from .rotations import _qconj, _qcontinuous, _qmul, _rotvec, _slerp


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
