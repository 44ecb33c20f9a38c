"""The plant's sensitivity at the evaluation instant, estimated from the run's own history (the paper's future work).

The window W and the ridge are chosen on the tuning set (``make tuning``, ``figures/tuning.md``; W = 0 is the
paper's update).

Each update predicts, through the SRB model, how much its force change moves the body's position
at t = N (x, z, pitch); the next trial measures how much it did move. On the ``paper`` surrogate
x moved by 0.6-0.9 of the predicted move at first and 0.35-0.55 later, pitch by 0.06-0.6 and after
some trials against it (``jumpilc diagnose``), so the goal-stage update drove pitch away. With ``ILCConfig.history_trials`` = W > 0, the goal-stage update after
trial k

1. collects the last W pairs (predicted change p_j, measured change m_j) of the updates j < k
   (from the update reports and the trial logs only), each scaled by
   the tolerances (1 cm, 2 cm, 2 deg) so the three components weigh alike;
2. fits the 3x3 map M with m ~ M p by least squares pulled towards the model (M = I) with weight
   ``history_ridge``: M = (sum m p^T + r I)(sum p p^T + r I)^-1;
3. asks the QP for the predicted change that M turns into the measured error: e' = M^-1 e at N
   (positions; velocities as measured), capped at ``history_max_gain`` times |e| (scaled norm) so a
   badly conditioned M cannot ask for an arbitrary step.

With no pairs yet (the first update, or W = 0) M = I and the update is the paper's. Stage I and II
(trajectory windows) are unchanged. The learner still sees only trial logs and its own reports.
"""

from __future__ import annotations

import numpy as np

from .config import ILCConfig
from .schedule import Schedule
from .error_signal import learning_errors


def scale_of(cfg: ILCConfig) -> np.ndarray:
    """Per component (x, z, pitch): 1 / tolerance, making the three dimensionless."""
    return 1.0 / np.array([cfg.tol_x, cfg.tol_z, cfg.tol_pitch])


def history_pairs(k: int, logs: dict, reports: dict, body_ref: np.ndarray, sched: Schedule,
                  cfg: ILCConfig) -> tuple[np.ndarray, np.ndarray]:
    """(P, M) (m, 3) each: predicted and measured changes of (x, z, pitch) at N of the last W updates before k, scaled."""
    s = scale_of(cfg)
    window = range(max(1, k - cfg.history_trials), k)
    err = {j: learning_errors(logs[j], body_ref, sched.n, cfg.ballistic_after_touchdown)[sched.n, :3]
           for j in (*window, k) if j in logs}  # the window's trials and the one after each
    pred, meas = [], []
    for j in window:
        rep = reports.get(str(j), {})
        if "predicted_final_change" not in rep or j + 1 not in err:
            continue
        pred.append(s * np.asarray(rep["predicted_final_change"], float)[:3])
        meas.append(s * (err[j] - err[j + 1]))  # e = x_ref - x: the body moved by e_j - e_{j+1}
    return np.reshape(pred, (-1, 3)), np.reshape(meas, (-1, 3))


def estimate_map(pred: np.ndarray, meas: np.ndarray, ridge: float) -> np.ndarray:
    """M (3, 3) with meas ~ M pred, least squares pulled towards I with weight ``ridge``."""
    a = meas.T @ pred + ridge * np.eye(3)
    b = pred.T @ pred + ridge * np.eye(3)
    return np.linalg.solve(b.T, a.T).T


def corrected_final_error(e_n: np.ndarray, m: np.ndarray, cfg: ILCConfig) -> np.ndarray:
    """e' (3,) = M^-1 e (positions at N), capped at ``history_max_gain`` |e| in the scaled norm."""
    s = scale_of(cfg)
    es = s * np.asarray(e_n, float)[:3]
    try:
        want = np.linalg.solve(m, es)
    except np.linalg.LinAlgError:
        return np.asarray(e_n, float)[:3]
    cap = cfg.history_max_gain * np.linalg.norm(es)
    nw = np.linalg.norm(want)
    if nw > cap > 0:
        want *= cap / nw
    return want / s
