"""The 1 kHz jump controller: joint PD on the reference plus contact-force feed-forward (paper App. B).

    tau = Kp (q_d - q) + Kd (qd_d - qd) + tau_ff,    tau_ff = -J(q)^T R^T u + tau_j

``tau_j`` is an optional joint-torque feed-forward per sagittal joint (front thigh, front calf, rear
thigh, rear calf; N*m per motor, the same on the left and right leg) at 1 ms until touch-down: the
input of the PD-type ILC baseline (:mod:`jumpilc_core.ilc.pd_type`); empty for the proposed method.

``u`` is the ground reaction force *on the robot* per 2D leg (front, rear; world x and z, N), the
quantity of the single-rigid-body model; each of the leg pair's two feet is asked for half of it.
J is the foot-position Jacobian of each leg's (abduction, thigh, calf) joints in the trunk frame and
R the trunk orientation, so -J^T R^T u are the joint torques that press the foot on the ground with
force u (the paper writes J^T R^T u for the force the foot applies to the ground). Kinematics come
from :func:`jumpilc_core.model.legs.leg_geometry` (the URDF); no simulator state is read.

Contact schedule (time-based, from the command): all-leg contact for t < T_dc (feed-forward on all
legs), rear-leg contact until T_dc + T_sc (feed-forward on the rear legs only), then flight (PD only,
no force). After touch-down (a foot's measured normal force above ``touchdown_force`` at least
``min_flight`` after the scheduled take-off) a landing controller holds a crouch: PD to the
command's landing posture with the landing gains. Joint references come at 10 ms (any uniform grid)
and are linearly interpolated to the control instant; the force profile is given at 1 ms.

Swing lead (``ControllerConfig.swing_lead``, :func:`reference_clock`): in flight the joint reference is
played on a clock that runs t_fl / (t_fl - lead) times faster, so the swing the reference plans to end
at the scheduled touch-down ends ``lead`` s before it, and the landing posture is held from then on
(reference rates scaled alike, zero once held). The swing legs' PD (Kp 100, Kd 2) lags a fast swing
(the TO's front thighs swing at up to 16 rad/s in the last 50 ms of the box jumps' flights), and a
touch-down that comes a little early (a nose-down trunk lowers the front feet) then catches the front
legs behind the trunk: on box (60, 30) cm from scratch the front feet landed 7.6 cm ahead of the CoM at
1.35 m/s and the robot vaulted over them (|pitch| > 70 deg after touching down at 9 deg); with a 30-80 ms
lead the same command lands and settles at 0.4 deg. Stance is not touched. The value is chosen on the
tuning set (:mod:`jumpilc_core.experiments.tuning`): until issue 15's ninth session it chose 0 (a lead of 20-100 ms
cost the tuning set's tall box, box (55, 30) cm from the 40 cm jump, 1-3 trials); with the tuning set's gap
plant and Stage III's goal gain 1.5 on the pitch it chose 20 ms (``figures/tuning.md``). ``swing_lead = 0``
plays the reference as planned.

Landing foot placement (``ControllerConfig.land_pitch_gain`` g, :func:`_place_feet`; issue 15, twelfth session):
the landing posture is a crouch in the trunk frame, so a trunk that comes down pitched nose-down by theta
puts its feet theta behind where the crouch means them, and the robot vaults over its front feet (the bad
landings left in the tuning set: +30 and +48 deg at touch-down on its gap plant; Table II's mild surrogate
boxes from scratch: +21 deg at trial 1, the TO reference's own trial). With g > 0 the thigh set-points in
flight turn by -g w(t) theta (measured pitch, + nose down; w rises from 0 at the scheduled take-off, where the
plan itself is pitched, to 1 where the flight's reference ends), so at g = 1 the legs come down pointing as
the posture points them on a level trunk; after touch-down the last flight offset stays on the landing
posture (not the present pitch: the planted legs keep their stiffness against the trunk's rotation). The
calves, the stance and g = 0 are untouched. It is a feedback law of the robot's controller (the trunk
attitude it has from its IMU), not part of the command: a robot's controller implements it from
``config.json``'s "controller". The gain is chosen on the tuning set (``figures/tuning.md``);
``bench/landing_placement.py`` replays single trials with it.

Phase labels: 0 all-leg contact, 1 rear-leg contact, 2 flight, 3 landed.

The inner loop is compiled with numba (:func:`control_kernel`); it reads one sensor row (see
:data:`SENSOR_LAYOUT`) and writes one command row, so the same code serves simulation and a robot.
:func:`feedforward_torques` evaluates its force feed-forward at many instants at once (for the
learner's independent check, :mod:`jumpilc_core.ilc.check`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass, field

import numba
import numpy as np

from ..model import robot
from .kernels import _reference_clock


@dataclass(frozen=True, eq=False)
class JumpCommand:
    """What one trial executes: joint references, force profile and contact schedule (SI units).

    ``t_ref`` (n,) uniform grid of the joint references ``q_ref``, ``qd_ref`` (n, 4) over (front hip,
    front knee, rear hip, rear knee); ``u`` (N, 4): (front x, front z, rear x, rear z) ground force on
    the robot per 2D leg at ``u_dt`` (1 ms); ``t_dc``, ``t_sc``, ``t_fl``: phase durations;
    ``q_land`` (4,): landing posture; ``tau_j`` (M, 4): joint-torque feed-forward per sagittal
    joint at ``u_dt`` until touch-down (N*m per motor; empty: none).
    """

    t_ref: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    u: np.ndarray
    t_dc: float
    t_sc: float
    t_fl: float
    q_land: np.ndarray
    u_dt: float = 0.001
    name: str = "command"
    meta: dict = field(default_factory=dict)
    tau_j: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))

    def __post_init__(self):
        t = np.asarray(self.t_ref, float)
        if t.ndim != 1 or len(t) < 2 or np.any(np.diff(t) <= 0):
            raise ValueError("t_ref must be an increasing 1D grid with at least 2 points")
        if np.ptp(np.diff(t)) > 1e-9:
            raise ValueError("t_ref must be uniform")
        for name, arr, cols in (("q_ref", self.q_ref, 4), ("qd_ref", self.qd_ref, 4)):
            if np.shape(arr) != (len(t), cols):
                raise ValueError(f"{name} must have shape ({len(t)}, {cols}), got {np.shape(arr)}")
        if np.ndim(self.u) != 2 or np.shape(self.u)[1] != 4:
            raise ValueError(f"u must have shape (N, 4), got {np.shape(self.u)}")
        if np.ndim(self.tau_j) != 2 or np.shape(self.tau_j)[1] != 4:
            raise ValueError(f"tau_j must have shape (M, 4), got {np.shape(self.tau_j)}")

    @property
    def t_contact(self) -> float:
        """End of the last contact phase (scheduled take-off), s."""
        return self.t_dc + self.t_sc

    @property
    def n_eval(self) -> int:
        """Index (1 kHz) of the evaluation instant t = N = T_dc + T_sc + T_fl."""
        return int(round((self.t_dc + self.t_sc + self.t_fl) / self.u_dt))

    def with_u(self, u: np.ndarray, **meta) -> "JumpCommand":
        """The same command with another force profile (the learner's output)."""
        return dataclasses.replace(self, u=np.asarray(u, float), meta={**self.meta, **meta})

    def with_tau_j(self, tau_j: np.ndarray, **meta) -> "JumpCommand":
        """The same command with another joint-torque feed-forward (M, 4), N*m per motor."""
        return dataclasses.replace(self, tau_j=np.asarray(tau_j, float), meta={**self.meta, **meta})

    def with_joint_offset(self, dq: np.ndarray, bounds: tuple[np.ndarray, np.ndarray] | None = None) -> "JumpCommand":
        """The command with its joint reference moved by ``dq`` (M, 4; rad, sample i at t = i u_dt, zero after).

        The reference is resampled to the ``u_dt`` grid (exact for a reference already on it) and
        ``qd_ref`` gets the offset's time derivative. ``bounds`` (lower, upper) (4,) rad: the moved reference is
        held within them (the joints' ranges, :func:`sagittal_joint_ranges`), the rate following
        the offset that remains. A zero offset returns the command unchanged.
        """
        dq = np.asarray(dq, float)
        if not np.any(dq):
            return self
        t = self.t_ref[0] + self.u_dt * np.arange(int(round((self.t_ref[-1] - self.t_ref[0]) / self.u_dt)) + 1)
        off = np.zeros((len(t), 4))
        i = np.rint(t / self.u_dt).astype(int)
        ok = (i >= 0) & (i < len(dq))
        off[ok] = dq[i[ok]]
        q = np.stack([np.interp(t, self.t_ref, self.q_ref[:, j]) for j in range(4)], axis=1)
        qd = np.stack([np.interp(t, self.t_ref, self.qd_ref[:, j]) for j in range(4)], axis=1)
        if bounds is not None:  # within the joint ranges (a reference already outside is brought back to them)
            off = np.clip(q + off, bounds[0], bounds[1]) - q
        return dataclasses.replace(self, t_ref=t, q_ref=q + off, qd_ref=qd + np.gradient(off, self.u_dt, axis=0))

    def digest(self) -> str:
        """Content hash (sha256, 16 hex) of every number in the command."""
        h = hashlib.sha256()
        for a in (self.t_ref, self.q_ref, self.qd_ref, self.u, self.q_land):
            h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
        if len(self.tau_j):  # (digests of commands without it are unchanged)
            h.update(np.ascontiguousarray(self.tau_j, dtype=np.float64).tobytes())
        h.update(json.dumps([self.t_dc, self.t_sc, self.t_fl, self.u_dt]).encode())
        return h.hexdigest()[:16]

    def to_arrays(self) -> dict:
        """Arrays and scalars for an npz file."""
        out = {"t_ref": self.t_ref, "q_ref": self.q_ref, "qd_ref": self.qd_ref, "u": self.u,
               "q_land": self.q_land, "schedule": np.array([self.t_dc, self.t_sc, self.t_fl, self.u_dt])}
        if len(self.tau_j):
            out["tau_j"] = self.tau_j
        return out

    @classmethod
    def from_arrays(cls, a, name: str = "command", meta: dict | None = None) -> "JumpCommand":
        """Inverse of :meth:`to_arrays`."""
        t_dc, t_sc, t_fl, u_dt = (float(v) for v in a["schedule"])
        tau_j = np.asarray(a["tau_j"]) if "tau_j" in getattr(a, "files", a) else np.zeros((0, 4))
        return cls(np.asarray(a["t_ref"]), np.asarray(a["q_ref"]), np.asarray(a["qd_ref"]), np.asarray(a["u"]),
                   t_dc, t_sc, t_fl, np.asarray(a["q_land"]), u_dt, name, dict(meta or {}), tau_j)


def reference_clock(t: np.ndarray, command: "JumpCommand", lead: float) -> tuple[np.ndarray, np.ndarray]:
    """The controller's reference time and its rate at instants ``t`` (s, array) for ``command`` with swing lead
    ``lead`` (s): identity before the scheduled take-off (stance), :func:`_reference_clock` from it on (as the
    kernel plays it in flight; after a touch-down the kernel holds the landing posture instead)."""
    t = np.asarray(t, float)
    t_c = command.t_dc + command.t_sc
    out = np.array([_reference_clock(x, t_c, command.t_fl, lead) if x >= t_c else (x, 1.0) for x in t.ravel()])
    return out[:, 0].reshape(t.shape), out[:, 1].reshape(t.shape)


def reference_at(t: np.ndarray, command: "JumpCommand", lead: float) -> tuple[np.ndarray, np.ndarray]:
    """The sagittal joint reference and its rate the controller plays at ``t`` (before a touch-down), (len(t), 4)."""
    tc, rate = reference_clock(t, command, lead)
    q = np.stack([np.interp(tc, command.t_ref, command.q_ref[:, j]) for j in range(4)], axis=1)
    qd = np.stack([np.interp(tc, command.t_ref, command.qd_ref[:, j]) for j in range(4)], axis=1) * rate[:, None]
    return q, qd


