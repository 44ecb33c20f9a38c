"""The learner's settings (:class:`ILCConfig`), the contact schedule and the stage windows (:class:`Schedule`)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .. import control

STAGES = {1: "contact priority", 2: "hybrid", 3: "goal priority", 0: "whole trajectory"}
"""Stage number -> name (0: the whole-trajectory window of the ILC-MPC baseline)."""


class ILCError(RuntimeError):
    """A learning update failed (infeasible QP, solver failure, constraint violation)."""


@dataclass(frozen=True)
class ILCConfig:
    """Settings of the learner (SI units; weights as in the paper)."""

    stage1_trials: int = 5
    stage2_trials: int = 5
    qe: tuple[float, ...] = (1.0, 3.0, 3.0, 0.01, 0.01, 0.01)
    qu: float = 3e-6  # per qu_dt of force; the paper: 1e-5 (module docstring: why lower, and what it changes)
    qu_dt: float = 0.01  # s: Q^u weighs one force sample of this length (the paper's 10 ms grid; see docstring)
    mu: float = 0.6
    f_min: float = 5.0  # N per 2D leg (two feet)
    f_max: float = 500.0
    tol_x: float = 0.01
    tol_z: float = 0.02
    tol_pitch: float = float(np.deg2rad(2.0))
    solver: str = "clarabel"  # or "osqp" (see the module docstring for why Clarabel is the default)
    check_tol: float = 1e-6
    stages: str = "three"  # 'three' (proposed), 'goal' (Stage III only: skills), 'whole' (ILC-MPC)
    follow_reference: bool = True  # joint reference follows the learned forces (see the module docstring)
    follow_blend_s: float = 0.06  # s after each leg's scheduled lift-off over which the offset fades out
    reach_margin: float | None = 0.003  # m inside the leg's reach for the predicted stance motion; None: off
    stance_trust: float = 0.05  # weight on the predicted stance-motion change (x, z, pitch) per instant
    knee_margin: float | None = 0.005  # m of knee clearance above the ground for the predicted stance; None: off
    ballistic_after_touchdown: bool = True  # errors after an early touch-down from the flight model (learning_errors)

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

    def paper_literal(self) -> "ILCConfig":
        """This config with the four additions switched off: the paper's QP as written (module docstring)."""
        return dataclasses.replace(self, qu=1e-5, follow_reference=False, reach_margin=None, knee_margin=None, stance_trust=0.0,
                                   qu_dt=0.001, ballistic_after_touchdown=False)

    def qu_at(self, dt: float) -> float:
        """Q^u per force sample of length ``dt`` (s): the cost of a profile does not depend on its resolution."""
        return self.qu * dt / self.qu_dt

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "ILCConfig":
        """From :meth:`to_dict`'s JSON (lists back to tuples)."""
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})


@dataclass(frozen=True)
class Schedule:
    """Sample counts at 1 ms: all-leg contact ``n_dc``, end of contact ``n_c``, evaluation instant ``n``."""

    n_dc: int
    n_c: int
    n: int
    dt: float = 0.001

    @classmethod
    def of(cls, command: control.JumpCommand) -> "Schedule":
        """The schedule of a command."""
        dt = command.u_dt
        return cls(int(round(command.t_dc / dt)), int(round(command.t_contact / dt)), command.n_eval, dt)

    def window(self, stage: int) -> np.ndarray:
        """Instants t (1..N) whose errors the stage weighs."""
        return {1: np.arange(1, self.n_c + 1), 2: np.arange(self.n_dc, self.n + 1), 3: np.array([self.n]),
                0: np.arange(1, self.n + 1)}[stage]

    def stance_mask(self) -> np.ndarray:
        """(n_c, 4) True where u may be non-zero: front legs during all-leg contact, rear legs in contact."""
        m = np.zeros((self.n_c, 4), bool)
        m[: self.n_dc, :2] = True
        m[:, 2:] = True
        return m

    def stance_legs(self) -> tuple[tuple[int, str, int], ...]:
        """Per 2D leg: (index 0/1, name 'front'/'rear', end of its scheduled stance in samples)."""
        return ((0, "front", self.n_dc), (1, "rear", self.n_c))
