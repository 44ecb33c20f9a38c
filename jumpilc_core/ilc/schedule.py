"""The contact schedule of a command at 1 ms and the instants each learning stage weighs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import control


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
