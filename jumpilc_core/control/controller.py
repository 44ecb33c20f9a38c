"""TODO: docstring (split from jumpilc_core/control.py)."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass, field

import numba
import numpy as np

from ..model import legs, robot
from .command import JumpCommand
from .kernels import control_kernel


@dataclass(frozen=True)
class ControllerConfig:
    """Gains and detection thresholds of the jump controller (SI units)."""

    kp: float = 100.0  # N*m/rad
    kd: float = 2.0  # N*m*s/rad
    kp_abduction: float = 100.0  # N*m/rad, holds abduction at 0
    kd_abduction: float = 2.0
    kp_land: float = 100.0
    kd_land: float = 5.0  # more damping than in the jump: absorbs the landing without bouncing
    kp_stance: float | None = None  # N*m/rad on legs in scheduled contact; None: kp (the paper)
    kd_stance: float | None = None  # N*m*s/rad on legs in scheduled contact; None: kd
    touchdown_force: float = 20.0  # N, normal force of one foot
    min_flight: float = 0.05  # s after the scheduled take-off before touch-down can be detected
    swing_lead: float = 0.02  # s: the flight's joint reference ends this long before the scheduled touch-down
                             # (module docstring, reference_clock); chosen on the tuning set (figures/tuning.md)
    land_pitch_gain: float = 0.0  # foot placement for the landing (module docstring, _place_feet): in flight the
                                  # thighs turn by up to -gain x the measured trunk pitch, held after touch-down; 0: none

    def __post_init__(self):
        if not 0.0 <= self.swing_lead < 0.2:
            raise ValueError(f"ControllerConfig.swing_lead must be in [0, 0.2) s, got {self.swing_lead!r}")
        if not 0.0 <= self.land_pitch_gain <= 2.0:
            raise ValueError(f"ControllerConfig.land_pitch_gain must be in [0, 2], got {self.land_pitch_gain!r}")

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "ControllerConfig":
        """From :meth:`to_dict`'s JSON; a record made before ``swing_lead`` (``land_pitch_gain``) existed played
        the reference as planned (held the landing posture as given): 0, whatever today's default."""
        return cls(**{"swing_lead": 0.0, "land_pitch_gain": 0.0, **d})


class JumpController:
    """The jump controller for one trial: call :meth:`compute` once per control step."""

    def __init__(self, command: JumpCommand, config: ControllerConfig | None = None,
                 params: robot.RobotParams | None = None):
        self.command = command
        self.config = cfg = config or ControllerConfig()
        g = legs.leg_geometry(params)
        desc = robot.load_description(params)
        # lateral offset of each leg's thigh joint from its abduction axis (URDF)
        self._ly = np.array([desc.joint(f"{leg}_thigh_joint").xyz[1] for leg in robot.LEGS])
        c = command
        # packed parameters of the kernel: schedule (6), gains (8), link lengths (2), lateral offsets (4),
        # landing posture (4), stance gains (2), swing lead (1), landing pitch gain (1)
        self.packed = np.concatenate([
            [c.t_dc, c.t_sc, c.t_fl, c.u_dt, c.t_ref[0], c.t_ref[1] - c.t_ref[0]],
            [cfg.kp, cfg.kd, cfg.kp_abduction, cfg.kd_abduction, cfg.kp_land, cfg.kd_land, cfg.touchdown_force,
             cfg.min_flight],
            [g.thigh_length, g.calf_length], self._ly, np.asarray(c.q_land, float),
            [cfg.kp if cfg.kp_stance is None else cfg.kp_stance, cfg.kd if cfg.kd_stance is None else cfg.kd_stance],
            [cfg.swing_lead, cfg.land_pitch_gain]])
        self.q_ref = np.ascontiguousarray(c.q_ref, float)
        self.qd_ref = np.ascontiguousarray(c.qd_ref, float)
        self.u = np.ascontiguousarray(c.u, float)
        self.tau_j = np.ascontiguousarray(c.tau_j, float).reshape(-1, 4)
        self.state = np.zeros(3)  # [phase, touchdown time (or -1), landing thigh offset (rad, _place_feet)]
        self.reset()

    def reset(self) -> None:
        """Start a new trial."""
        self.state[:] = (0.0, -1.0, 0.0)

    @property
    def touchdown_time(self) -> float | None:
        """Detected touch-down time, s (None before)."""
        return None if self.state[1] < 0 else float(self.state[1])

    def compute(self, t: float, sensor: np.ndarray, out: np.ndarray) -> None:
        """Fill the command row ``out`` (:data:`COMMAND_LAYOUT`) from the sensor row at time ``t`` (s)."""
        control_kernel(t, sensor, out, self.state, self.packed, self.q_ref, self.qd_ref, self.u, self.tau_j)


