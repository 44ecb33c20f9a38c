"""The result: :class:`Reference`, a solved jump at 10 ms knots (and 1 ms interpolations), and its files.

Trunk CoM body trajectory p_d, pitch, joint q_d, qd_d, forces f_d per 2D leg (ground force on the
robot), tau_d, schedule, solver status; :meth:`Reference.to_command` gives the controller's
first-trial command. Units: SI. Forces ``f`` are (front x, front z, rear x, rear z).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import control
from ..io import files
from ..model import robot

FORCE_COLS = ("front_x", "front_z", "rear_x", "rear_z")
JOINT_COLS = ("front_hip", "front_knee", "rear_hip", "rear_knee")
STATE_COLS = ("x", "z", "pitch", "xd", "zd", "pitchd")


@dataclass(frozen=True, eq=False)
class Reference:
    """A solved jump reference: 10 ms knots (``t``, N+1) and the force/torque per interval (N)."""

    t: np.ndarray  # (N+1,) s
    q: np.ndarray  # (N+1, 7) x, z, pitch (trunk frame) and the 4 joints
    v: np.ndarray  # (N+1, 7)
    body: np.ndarray  # (N+1, 6) trunk CoM x, z, pitch and rates
    f: np.ndarray  # (N, 4) ground force on the robot per 2D leg
    tau: np.ndarray  # (N, 4) lumped joint torques
    n_dc: int
    n_sc: int
    n_fl: int
    dt: float
    meta: dict = field(default_factory=dict)

    @property
    def joints(self) -> np.ndarray:
        """(N+1, 4) joint angles, rad."""
        return self.q[:, 3:]

    @property
    def joint_speeds(self) -> np.ndarray:
        """(N+1, 4) joint speeds, rad/s."""
        return self.v[:, 3:]

    def motor_torque_voltage(self, params: robot.RobotParams | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Per-motor torque (N*m; the 2D model lumps a left/right pair) and voltage rho*tau + sigma*qd (V), (N, 4)."""
        p = params or robot.RobotParams.default()
        tau = self.tau / 2
        return tau, p.per_sagittal(p.rho_kind) * tau + p.per_sagittal(p.sigma_kind) * self.joint_speeds[:-1]

    def force_1ms(self) -> np.ndarray:
        """f_d at 1 ms over the contact phases, (N_c * 10, 4), N: linear between knots of the same phase,
        the phase's last knot held to its end (no ramp towards the next phase's zero)."""
        n_c = self.n_dc + self.n_sc
        steps = int(round(self.dt / 0.001))
        t1 = np.arange(n_c * steps) * 0.001
        out = np.zeros((len(t1), 4))
        for cols, n_end in (((0, 1), self.n_dc), ((2, 3), n_c)):
            tk = self.t[:n_end]
            sel = t1 < n_end * self.dt - 1e-9
            for j in cols:
                out[sel, j] = np.interp(t1[sel], tk, self.f[:n_end, j])  # np.interp holds the last knot
        return out

    def body_1ms(self) -> np.ndarray:
        """Body trajectory (trunk CoM x, z, pitch and rates) interpolated to 1 ms, (N*10+1, 6)."""
        t1 = np.arange(int(round(self.t[-1] / 0.001)) + 1) * 0.001
        return np.stack([np.interp(t1, self.t, self.body[:, j]) for j in range(6)], axis=1)

    def to_command(self) -> control.JumpCommand:
        """The first trial's command: PD on q_d, qd_d (10 ms) and the TO force f_d as feed-forward."""
        return control.JumpCommand(self.t, self.joints, self.joint_speeds, self.force_1ms(),
                                   self.n_dc * self.dt, self.n_sc * self.dt, self.n_fl * self.dt,
                                   self.joints[-1].copy(), name=self.meta.get("name", "reference"),
                                   meta={"source": "trajectory optimisation", "reference": self.meta.get("name")})

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (.npz) and its JSON metadata beside it (``.json``), atomically."""
        path = Path(path)
        arrays = {k: getattr(self, k) for k in ("t", "q", "v", "body", "f", "tau")}
        arrays["schedule"] = np.array([self.n_dc, self.n_sc, self.n_fl, self.dt])
        arrays["meta_json"] = np.array(files.to_json(self.meta))
        arrays["t_1ms"] = np.arange(len(self.body_1ms())) * 0.001
        arrays["body_1ms"] = self.body_1ms()
        arrays["f_1ms"] = self.force_1ms()
        files.atomic_write_npz(path, arrays)
        files.atomic_write_json(path.with_suffix(".json"), self.meta)
        return path

    @classmethod
    def load(cls, path: str | Path) -> "Reference":
        """Read a reference written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as z:
            n_dc, n_sc, n_fl, dt = z["schedule"]
            return cls(z["t"], z["q"], z["v"], z["body"], z["f"], z["tau"], int(n_dc), int(n_sc), int(n_fl),
                       float(dt), json.loads(str(z["meta_json"])))
