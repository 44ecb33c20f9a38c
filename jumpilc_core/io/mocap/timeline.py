"""A take's time line: interpolation indices, uniform resampling, and velocities.

Velocities (:func:`filtered_velocities`, what the learner uses): a Savitzky-Golay derivative
(quadratic over :data:`VELOCITY_WINDOW_S`, about 25 ms) on the take's own samples, then interpolated
to the log's grid. A quadratic is exact for a ballistic flight's height; the window's -3 dB
bandwidth is about 0.35 (p + 1) / window, i.e. about 40 Hz for a 25 ms quadratic, well above a
jump's body motion (a few Hz) and far below the MoCap's frame rate. Raw central differences of
240 Hz poses resampled to 1 kHz (:func:`take_velocities`) have a pitch-rate noise of about
1.2 rad/s at 0.2 deg rotation noise (issue #16), as large in the learner's cost as a 3 deg pitch
error; the filtered derivative has about 0.15 rad/s.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import savgol_filter

from .motive import MocapTake
from .rotations import _qconj, _qcontinuous, _qmul, _qnormalize, _rotvec, _slerp

VELOCITY_WINDOW_S = 0.025
"""Length (s) of the Savitzky-Golay window of :func:`filtered_velocities`."""
VELOCITY_POLYORDER = 2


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
    return resample_at(take, t[0] + np.arange(n) / rate_hz, rate_hz)


def resample_at(take: MocapTake, t_new: np.ndarray, rate_hz: float) -> MocapTake:
    """``take`` at the instants ``t_new`` (s, uniform at ``rate_hz``): positions linear, orientations slerp.

    An instant before the first sample holds it (and is flagged ``dropped``), as one after the last holds that.
    """
    t = take.t
    k, s = _interp_index(t, t_new)
    pos = take.pos[k] + s[:, None] * (take.pos[k + 1] - take.pos[k])
    quat = _qcontinuous(_slerp(take.quat[k], take.quat[k + 1], s))
    eps = 1e-9
    dropped = (take.dropped[k] & (s < 1 - eps)) | (take.dropped[k + 1] & (s > eps)) | (t_new < t[0] - eps) | \
        (t_new > t[-1] + eps)
    meta = dict(take.meta, resampled_from_hz=take.rate_hz)
    return MocapTake(t=np.asarray(t_new, float), pos=pos, quat=quat, dropped=dropped, rate_hz=float(rate_hz), meta=meta)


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


def filtered_velocities(take: MocapTake, t_out: np.ndarray | None = None,
                        window_s: float = VELOCITY_WINDOW_S) -> tuple[np.ndarray, np.ndarray]:
    """World linear (m/s) and angular (rad/s) velocity of ``take``, Savitzky-Golay filtered, at ``t_out``.

    The derivative is taken on the take's own (uniform) samples: a quadratic fit over ``window_s``
    (an odd number of samples, at least 5); angular velocity is 2 * qdot * conj(q) of the filtered
    quaternion components. The result is interpolated linearly to ``t_out`` (default: the take's times).
    """
    t = take.t
    t_out = t if t_out is None else np.asarray(t_out, float)
    n = len(t)
    m = max(5, int(round(window_s * take.rate_hz)) // 2 * 2 + 1)
    if n < m:
        lin, ang = take_velocities(take)
    else:
        dt = 1.0 / take.rate_hz
        sg = lambda a, d: savgol_filter(a, m, VELOCITY_POLYORDER, deriv=d, delta=dt, axis=0, mode="interp")  # noqa: E731
        lin = sg(take.pos, 1)
        q = _qcontinuous(take.quat)
        qs, qd = _qnormalize(sg(q, 0)), sg(q, 1)
        ang = 2.0 * _qmul(qd, _qconj(qs))[:, 1:]
    interp = lambda a: np.stack([np.interp(t_out, t, a[:, i]) for i in range(3)], axis=1)  # noqa: E731
    return interp(lin), interp(ang)
