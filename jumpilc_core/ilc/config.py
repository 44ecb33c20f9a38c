"""The learner's settings (:class:`ILCConfig`): the paper's parameters and the additions we adopted.

Q^u convention (one, everywhere): ``ILCConfig.qu`` weighs the squared change of one force sample of
:data:`QU_DT` = 1 ms, the learner's (and the paper's 1 kHz) grid, per force component and 2D leg:
the cost is sum_t qu |Delta u_t|^2 over the 1 ms samples t < N_c, exactly the paper's
sum_t Delta u_t^T Q^u Delta u_t with Q^u = qu I. The paper's value, 1e-5, is ``qu = 1e-5`` in this
unit. (Read instead as per 10 ms TO sample, the paper's value would be 1e-6 here; both readings are
among the candidates of the tuning study, :mod:`jumpilc_core.experiments.tuning`.) At another force resolution
dt the weight per sample is qu * dt / QU_DT (:meth:`ILCConfig.qu_at`), so a profile's cost does not
depend on its resolution. ``--qu`` sets it, with or without ``--paper-literal``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

QU_DT = 0.001
"""s: the force-sample length Q^u is stated for (module docstring)."""

TRANSFERS = ("skill", "correction")
"""``ILCConfig.transfer`` values: what a run from a skill starts from (:mod:`.transfer`)."""

FORMULATIONS = ("1ms", "knots")
"""``ILCConfig.formulation`` values: the 1 ms QP (:mod:`.problem`, the reference and the paper's) or the knot QP on the
reference's 10 ms grid (:mod:`.knots`, the fast formulation of issue 40)."""

STAGES = {1: "contact priority", 2: "hybrid", 3: "goal priority", 0: "whole trajectory"}
"""Stage number -> name (0: the whole-trajectory window of the ILC-MPC baseline)."""


class ILCError(RuntimeError):
    """A learning update failed (infeasible QP, solver failure, constraint violation)."""


@dataclass(frozen=True)
class ILCConfig:
    """Settings of the learner (SI units; weights as in the paper)."""

    stage1_trials: int = 1  # trials of Stage I in a run from scratch (the paper's 5; chosen on the tuning set)
    stage2_trials: int = 5  # trials of Stage II after it (the paper's 5; tuning set)
    qe: tuple[float, ...] = (1.0, 3.0, 3.0, 0.01, 0.01, 0.01)
    qu: float = 3e-7  # per 1 ms force sample (module docstring); chosen on the tuning set (figures/tuning.md)
    mu: float = 0.6
    f_min: float = 5.0  # N per 2D leg (two feet)
    f_max: float = 500.0
    tol_x: float = 0.01
    tol_z: float = 0.02
    tol_pitch: float = float(np.deg2rad(2.0))
    solver: str = "piqp"  # or "clarabel", "osqp" (jumpilc_core.ilc.solve: why PIQP is the default)
    formulation: str = "knots"  # the QP on the reference's 10 ms knot grid (.knots; with fallback_solver the 1 ms QP
                                # where it finds no checked solution; issue 40) or "1ms" (the reference formulation)
    check_tol: float = 1e-6
    stages: str = "three"  # 'three' (proposed), 'goal' (Stage III only: skills), 'whole' (ILC-MPC)
    follow_reference: bool = True  # joint reference follows the learned forces (see the module docstring)
    follow_blend_s: float = 0.06  # s after each leg's scheduled lift-off over which the offset fades out
    reach_margin: float | None = 0.001  # m inside the leg's reach for the predicted stance motion (tuning set); None: off
    stance_trust: float = 0.05  # weight on the predicted stance-motion change (x, z, pitch) per instant (tuning set)
    knee_margin: float | None = 0.01  # m of knee clearance for the predicted stance (tuning set); None: off
    ballistic_after_touchdown: bool = True  # errors after an early touch-down from the flight model (learning_errors)
    target_velocity_shift: bool = True  # a moved target gets the matching final velocity (Start.target_state)
    relax_band: bool = True  # band rows u_k itself breaks at trial k's speeds may stay as far outside (solve)
    relax_workspace: bool = True  # leg reach / knee rows trial k's stance itself breaks may get no worse (solve;
                                  # issue 15, thirteenth session: a plant with other legs than the model's)
    fallback_solver: bool = True  # a stalled solver: the other one, once (solve)
    accept_almost_solved: bool = True  # a stalled solver's last iterate, if the full check passes (solve)
    skill_prior: bool = True  # from a skill: command 1 is already an update, from the skill's own last trial (its
                              # measured log; Stage III) towards the new target (ilc.run.first_command; issue 15)
    transfer: str = "correction"  # from a skill: "skill", its own command (the paper's); "correction", its learned
                             # correction on the target's own TO reference (.transfer; issue 15; tuning set)
    skill_qu: float | None = 1e-7  # Q^u of a run that learns from a skill's own command (the paper's transfer, or a
                                   # correction that is the skill itself); None: qu (.transfer; tuning set)
    goal_gain: tuple[float, float, float] = (1.0, 1.0, 1.5)  # Stage III asks for this multiple of the errors at N
                                                            # (x, z, pitch and their rates; a learning gain; tuning set)
    history_trials: int = 3  # W > 0: Stage III corrects the SRB final sensitivity from the last W updates
                             # (.sensitivity; swept on the tuning set, which chose 3)
    history_ridge: float = 20.0  # pull of the fitted 3x3 map towards the model's (I), in tolerance-scaled units
    history_max_gain: float = 2.0  # the corrected final error is at most this times the measured one (scaled norm;
                                   # swept on the tuning set)

    def __post_init__(self):
        if self.formulation not in FORMULATIONS:
            raise ValueError(f"ILCConfig.formulation must be one of {FORMULATIONS}, got {self.formulation!r}")
        if self.transfer not in TRANSFERS:
            raise ValueError(f"ILCConfig.transfer must be one of {TRANSFERS}, got {self.transfer!r}")

    def stage(self, k: int) -> int:
        """Stage of the update after trial ``k`` (1-based): 1, 2, 3, or 0 for the whole-trajectory window."""
        if self.stages == "whole":
            return 0
        if self.stages == "goal":
            return 3
        if k <= self.stage1_trials:
            return 1
        if k <= self.stage1_trials + self.stage2_trials:
            return 2
        return 3

    def stage_bounds(self) -> tuple[int, ...]:
        """The last trials of Stages I and II in a three-stage run (none for the other schedules)."""
        return (self.stage1_trials, self.stage1_trials + self.stage2_trials) if self.stages == "three" else ()

    def paper_literal(self) -> "ILCConfig":
        """This config with every addition to the paper's QP switched off, the paper's Q^u = 1e-5 and its stages
        (5 trials of Stage I, 5 of Stage II).

        Off: the following joint reference, the leg-reach and knee rows, the stance trust region, the
        flight model after an early touch-down, the moved target's velocity, the band and workspace relaxations,
        both solver fallbacks, the knot formulation (the paper's QP is at 1 ms), the update from a skill's own last
        trial before trial 1, the transfer of a
        skill's correction instead of the skill (the paper transfers the skill), the history-corrected
        sensitivity and Stage III's goal gain. Where that QP is infeasible or unsolved, the run says so and stops.
        """
        return dataclasses.replace(self, qu=1e-5, stage1_trials=5, stage2_trials=5, follow_reference=False,
                                   reach_margin=None, knee_margin=None,
                                   stance_trust=0.0, ballistic_after_touchdown=False, target_velocity_shift=False,
                                   relax_band=False, relax_workspace=False, fallback_solver=False,
                                   accept_almost_solved=False, skill_prior=False, transfer="skill", skill_qu=None,
                                   history_trials=0, goal_gain=(1.0, 1.0, 1.0), formulation="1ms")

    @property
    def is_paper_literal(self) -> bool:
        """Whether every addition is off (the weights and stages may differ from the paper's)."""
        lit = self.paper_literal()
        return all(getattr(self, f) == getattr(lit, f) for f in ADDITIONS)

    def qu_at(self, dt: float) -> float:
        """Q^u per force sample of length ``dt`` (s): the cost of a profile does not depend on its resolution."""
        return self.qu * dt / QU_DT

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "ILCConfig":
        """From :meth:`to_dict`'s JSON (lists back to tuples). A field of a switch since removed (``docs/decisions.md``)
        is dropped when it holds its off value (a run folder made before its removal); an unknown field, or a removed
        switch that was on, is an error that names it."""
        known = {f.name for f in dataclasses.fields(cls)}
        removed_on = sorted(k for k in set(d) & set(REMOVED) if d[k] != REMOVED[k])
        if removed_on:
            raise ValueError(f"ILCConfig fields {removed_on} were switches tried and removed (docs/decisions.md); this "
                             f"config has them on ({', '.join(f'{k}={d[k]!r}' for k in removed_on)}); the code that "
                             "ran them is in git history")
        unknown = sorted(set(d) - known - set(REMOVED))
        if unknown:
            raise ValueError(f"unknown ILCConfig fields {unknown} (known: {sorted(known)})")
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items() if k in known})


ADDITIONS = ("follow_reference", "reach_margin", "knee_margin", "stance_trust", "ballistic_after_touchdown",
             "target_velocity_shift", "relax_band", "relax_workspace", "fallback_solver", "accept_almost_solved",
             "skill_prior", "transfer", "skill_qu", "history_trials", "goal_gain", "formulation")
"""The :class:`ILCConfig` fields that switch our additions to the paper's QP (off in :meth:`ILCConfig.paper_literal`)."""

PAPER_READING: dict[str, tuple[str, str]] = {
    "stage1_trials": ("paper", "Stage I for trials 1-5 (data/paper/paper.json: schedule)"),
    "stage2_trials": ("paper", "Stage II for trials 6-10 (schedule)"),
    "qe": ("paper", "Q^e = diag(1, 3, 3, 0.01, 0.01, 0.01) (weights)"),
    "qu": ("paper", "Q^u = 1e-5 per 1 ms force sample (weights; module docstring for the unit)"),
    "mu": ("paper", "the linearised friction cone, mu = 0.6 (fixed: friction)"),
    "f_min": ("silent", "f_min <= f_z <= f_max without the values: 5 N per 2D leg keeps a stance foot loaded"),
    "f_max": ("silent", "500 N per 2D leg, above any force the A1's motors can press"),
    "tol_x": ("silent", "the paper reports about 1 cm; our target tolerance"),
    "tol_z": ("silent", "our target tolerance, 2 cm"),
    "tol_pitch": ("silent", "the paper reports about 1 deg; our tolerance, 2 deg"),
    "solver": ("silent", "the paper names no QP solver: PIQP (jumpilc_core.ilc.solve)"),
    "check_tol": ("silent", "our independent check's tolerance (no part of the paper's QP)"),
    "stages": ("paper", "the three stages (Sec. on the proposed ILC)"),
    "follow_blend_s": ("unused", "read only with follow_reference, which is off"),
    "history_ridge": ("unused", "read only with history_trials > 0, which is off"),
    "history_max_gain": ("unused", "read only with history_trials > 0, which is off"),
    **{f: ("addition", "ours, off in the paper's method as written") for f in ADDITIONS},
}
"""How :meth:`ILCConfig.paper_literal` reads each field: ``paper`` (the paper's value, from ``data/paper/paper.json``
where it gives a number), ``addition`` (ours, off), ``silent`` (the paper gives no value: ours, and why), ``unused``
(read only by an addition that is off). ``tests/test_paper_method.py`` checks every field is here and every ``paper``
value against the paper's numbers."""

REMOVED = {"rear_only_fixed": None, "measured_contact": False, "feedback_headroom": None, "clipped_hold": None,
           "safeguard": False, "safeguard_ratio": 1.5, "safeguard_min_scale": 0.125, "history_diagonal": False,
           "joint_range_hold": False}
"""Switches tried on the tuning set and removed (``docs/decisions.md``), with the off value a run folder made before
their removal records."""
