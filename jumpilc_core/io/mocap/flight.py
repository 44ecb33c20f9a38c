"""Take-off and touch-down from the MoCap alone (the fallback without foot forces): a ballistic-segment detector."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .motive import MocapTake

GRAVITY = 9.81
"""Gravitational acceleration (m/s^2) used by :func:`detect_flight`."""


@dataclass(frozen=True)
class FlightEvents:
    """Take-off and touch-down times (s, on the take's time line) of a ballistic segment; None if not seen."""

    takeoff_s: float | None
    touchdown_s: float | None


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
        lo, hi = _free_fall_segment(t, z, a, b, g, pos_tol)
        if t[hi] - t[lo] + 1e-9 >= min_flight_s and (best is None or hi - lo > best[1] - best[0]):
            best = (lo, hi)
    if best is None:
        return FlightEvents(None, None)
    lo, hi = best
    return FlightEvents(takeoff_s=None if lo == 0 else float(t[lo]),
                        touchdown_s=None if hi == n - 1 else float(t[hi]))


def _free_fall_segment(t: np.ndarray, z: np.ndarray, a: int, b: int, g: float, pos_tol: float) -> tuple[int, int]:
    """First and last sample of the free fall grown from the core a..b (inclusive) while z stays on its parabola."""
    n = len(t)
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
    return lo, hi
