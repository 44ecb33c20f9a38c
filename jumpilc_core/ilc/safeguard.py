"""A safeguarded learning step: a trial much worse than the best one is not built on; the step is retried shorter.

Tried for issue 15 and not adopted (``ILCConfig.safeguard`` is off; ``bench/learner_variants.py``).
The paper's update always starts from the last trial. When the plant answers a step far from the
SRB model's prediction (the ``paper`` surrogate: pitch at 0.06-0.6 of the predicted move and after
a few trials against it; ``bench/ilc_response.py``), the next trial can be much worse, and the update
linearised at it goes on from there: Stage II and III diverged into bad landings and crashes.

With the safeguard on, the update after trial k (in the same stage as the update before it):

1. scores every trial j <= k with the coming update's own objective, from the logs only: first
   whether it landed badly or crashed (a clean trial beats any unsafe one), then the stage cost
   sum_{t in S} e_{j,t}^T Q^e e_{j,t} over the stage's window (:func:`stage_cost`);
2. rejects trial k if it is unsafe while the best trial is clean, or if its cost exceeds
   ``safeguard_ratio`` times the best trial's: the QP is then solved again at the trial the last
   step came from, asking for half the last step (not below ``safeguard_min_scale``);
3. otherwise steps from trial k with the full step.

A stage's first update steps from the last trial, as the paper. The shorter step asks the QP to
remove ``scale`` times that trial's errors (:func:`jumpilc_core.ilc.ilc_update`, ``step_scale``),
so it is the solution of a QP under every constraint and is checked as any other. (Scaling the
full step's solution instead is not feasible in general: that trial's own command came from the
QP at the trial before and need not meet the rows linearised at it; tried, it failed the torque
and voltage checks.) Reports record ``step_from`` and ``safeguard_scale``.

Measured (tuning set, simulation state; cost 272 -> 335): on the nominal plant a rejected step
cost trials (forward 55 cm from scratch 9 -> 13 trials, box (45, 15) cm 8 -> 12), and on the
``paper`` surrogate it stalled rather than converged: a step of an eighth of the length gave the same bad
landing as the full one (the plant's answer there is not smooth in the force change), so a line
search along the QP's direction does not help. The PD-type ILC baseline keeps its own law.
"""

from __future__ import annotations

import numpy as np

from .. import trial
from .config import ILCConfig, Schedule
from .error_signal import learning_errors


def stage_cost(log: trial.TrialLog, body_ref: np.ndarray, sched: Schedule, stage: int, cfg: ILCConfig) -> float:
    """The stage's tracking cost of a trial: sum over the stage window of e^T Q^e e (the QP's cost at Delta u = 0)."""
    e = learning_errors(log, body_ref, sched.n, cfg.ballistic_after_touchdown)[sched.window(stage)]
    return float(np.sum(e ** 2 * np.asarray(cfg.qe, float)))


def score(log: trial.TrialLog, body_ref: np.ndarray, sched: Schedule, stage: int, cfg: ILCConfig) -> tuple[bool, float]:
    """(unsafe, stage cost): lower is better; a bad landing or crash ranks behind every clean trial."""
    return bool(log.bad_landing or log.crashed), stage_cost(log, body_ref, sched, stage, cfg)


def choose_step(k: int, logs: dict, reports: dict, body_ref: np.ndarray, sched: Schedule,
                cfg: ILCConfig) -> tuple[int, float]:
    """(b, scale) for the update after trial k: the trial to step from and the step's scale (module docstring).

    ``logs``: trial j -> its log for j = 1..k; ``reports``: the run's update reports (str(j) -> dict).
    """
    stage = cfg.stage(k)
    last = reports.get(str(k - 1), {})
    if k == 1 or last.get("stage") != stage or "step_from" not in last:
        return k, 1.0  # a stage's first step: from the last trial, as the paper
    base = last["step_from"]
    scores = {j: score(logs[j], body_ref, sched, stage, cfg) for j in range(1, k + 1)}
    best = min(scores, key=lambda j: (scores[j], j))
    unsafe_k, cost_k = scores[k]
    unsafe_b, cost_b = scores[best]
    if (unsafe_k and not unsafe_b) or cost_k > cfg.safeguard_ratio * cost_b:
        return base, max(0.5 * float(last.get("safeguard_scale", 1.0)), cfg.safeguard_min_scale)
    return k, 1.0
