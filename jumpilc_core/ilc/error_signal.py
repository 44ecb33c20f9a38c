"""The error signal the learner uses: e_{k,t} = x_ref,t - x_{k,t}, with the flight continued after an early touch-down."""

from __future__ import annotations

import numpy as np

from ..io import trial_log
from ..model import srb
from .config import ILCError


def body_errors(log: trial_log.TrialLog, body_ref: np.ndarray, n: int) -> np.ndarray:
    """e_{k,t} = x_ref,t - x_{k,t} for t = 0..n (n+1, 6); x measured from the trial's start."""
    x = log.body_state()[: n + 1].copy()
    if len(x) < n + 1:
        raise ILCError(f"trial log has {len(x)} samples, the schedule needs {n + 1}")
    x[:, 0] -= log.x[0]
    return body_ref[: n + 1] - x


def learning_errors(log: trial_log.TrialLog, body_ref: np.ndarray, n: int, ballistic: bool = True) -> np.ndarray:
    """The errors the learner uses (n+1, 6): :func:`body_errors`, continued ballistically after an early touch-down.

    The SRB model holds the robot in flight until t = N. When trial k touches down before N, the
    measured state after touch-down is the landing's (legs compressing, impact pitch rates), not
    anything the force profile can steer through the flight model; for t at or after the touch-down
    sample the state is replaced by the ballistic continuation of the last airborne sample (gravity
    on z, constant velocities otherwise). A trial that lands at or after N is unchanged.
    """
    e = body_errors(log, body_ref, n)
    td = log.touchdown_t
    if not ballistic or td is None or log.takeoff_t is None:
        return e
    i_td = int(np.searchsorted(log.t, td - 1e-9))
    if i_td > n or i_td < 1:
        return e
    x = log.body_state()[: n + 1].copy()
    x[:, 0] -= log.x[0]
    last = x[i_td - 1]
    s = log.t[i_td: n + 1] - log.t[i_td - 1]
    cont = np.empty((len(s), 6))
    cont[:, 0] = last[0] + last[3] * s
    cont[:, 1] = last[1] + last[4] * s - 0.5 * srb.GRAVITY * s ** 2
    cont[:, 2] = last[2] + last[5] * s
    cont[:, 3] = last[3]
    cont[:, 4] = last[4] - srb.GRAVITY * s
    cont[:, 5] = last[5]
    e[i_td:] = body_ref[i_td: n + 1] - cont
    return e
