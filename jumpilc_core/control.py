"""The 1 kHz jump controller: joint PD on the reference plus contact-force feed-forward (paper App. B).

    tau = Kp (q_d - q) + Kd (qd_d - qd) + tau_ff,    tau_ff = -J(q)^T R^T u + tau_j

``tau_j`` is an optional joint-torque feed-forward per sagittal joint (front thigh, front calf, rear
thigh, rear calf; N*m per motor, the same on the left and right leg) at 1 ms until touch-down: the
input of the PD-type ILC baseline (:mod:`jumpilc_core.baselines`); empty for the proposed method.

``u`` is the ground reaction force *on the robot* per 2D leg (front, rear; world x and z, N), the
quantity of the single-rigid-body model; each of the leg pair's two feet is asked for half of it.
J is the foot-position Jacobian of each leg's (abduction, thigh, calf) joints in the trunk frame and
R the trunk orientation, so -J^T R^T u are the joint torques that press the foot on the ground with
force u (the paper writes J^T R^T u for the force the foot applies to the ground). Kinematics come
from :func:`jumpilc_core.robot.leg_geometry` (the URDF); no simulator state is read.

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
tuning set (:mod:`jumpilc_core.tuning`): until issue 15's ninth session it chose 0 (a lead of 20-100 ms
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

from . import robot

PHASES = ("all-leg contact", "rear-leg contact", "flight", "landed")

# one sensor row: trunk origin position (3), quaternion w,x,y,z (4), world linear velocity of the
# origin (3), world angular velocity (3), q (12), qd (12), ground force per foot (4 x 3)
SENSOR_LAYOUT = {"pos": (0, 3), "quat": (3, 7), "linvel": (7, 10), "angvel": (10, 13), "q": (13, 25),
                 "qd": (25, 37), "foot_force": (37, 49)}
SENSOR_SIZE = 49
# one command row: tau_pd (12), tau_ff (12), tau_cmd (12), u (front x, front z, rear x, rear z), phase, and what a
# robot's motor drivers receive (a Unitree LowCmd: per motor q, dq, Kp, Kd; tau is tau_ff): the PD set-points and
# gains, so that a plant with a command latency can close the PD on its own, present joint state (sim._motor_pd_kernel)
COMMAND_LAYOUT = {"tau_pd": (0, 12), "tau_ff": (12, 24), "tau_cmd": (24, 36), "u": (36, 40), "phase": (40, 41),
                  "q_des": (41, 53), "qd_des": (53, 65), "kp": (65, 77), "kd": (77, 89)}
COMMAND_SIZE = 89
CMD_TAU_FF, CMD_Q_DES, CMD_QD_DES, CMD_KP, CMD_KD = (COMMAND_LAYOUT[k][0] for k in ("tau_ff", "q_des", "qd_des", "kp", "kd"))
"""First columns of the row's feed-forward and LowCmd parts (the compiled kernels index the row with them)."""


def sagittal_joint_ranges(params: robot.RobotParams | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) (4,) rad of the command's sagittal joints (front thigh, front calf, rear thigh, rear calf): the
    URDF's limits of each pair's right leg (the left legs mirror them). Here rather than in :mod:`jumpilc_core.robot`,
    whose source is part of every TO reference's digest (:func:`jumpilc_core.to.cache.reference_digest`)."""
    desc = robot.load_description(params)
    joints = [desc.joint(f"{robot.LEG_PAIRS[pair][0]}_{kind}_joint") for pair in ("front", "rear")
              for kind in ("thigh", "calf")]
    return np.array([j.lower for j in joints], float), np.array([j.upper for j in joints], float)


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


class JumpController:
    """The jump controller for one trial: call :meth:`compute` once per control step."""

    def __init__(self, command: JumpCommand, config: ControllerConfig | None = None,
                 params: robot.RobotParams | None = None):
        self.command = command
        self.config = cfg = config or ControllerConfig()
        g = robot.leg_geometry(params)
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


@numba.njit(cache=True)
def leg_jacobian(q0: float, q1: float, q2: float, ly: float, l1: float, l2: float, J: np.ndarray) -> None:
    """Foot-position Jacobian (3x3, trunk frame, m/rad) of one leg's (abduction, thigh, calf) joints."""
    s0, c0 = np.sin(q0), np.cos(q0)
    s1, c1 = np.sin(q1), np.cos(q1)
    s12, c12 = np.sin(q1 + q2), np.cos(q1 + q2)
    pz = -l1 * c1 - l2 * c12
    J[0, 0] = 0.0
    J[1, 0] = -s0 * ly - c0 * pz
    J[2, 0] = c0 * ly - s0 * pz
    # thigh and calf columns: R_x(q0) (dpx, 0, dpz)
    d1x, d1z = -l1 * c1 - l2 * c12, l1 * s1 + l2 * s12
    d2x, d2z = -l2 * c12, l2 * s12
    J[0, 1] = d1x
    J[1, 1] = -s0 * d1z
    J[2, 1] = c0 * d1z
    J[0, 2] = d2x
    J[1, 2] = -s0 * d2z
    J[2, 2] = c0 * d2z


@numba.njit(cache=True)
def _quat_to_rot(w, x, y, z, R):
    R[0, 0] = 1 - 2 * (y * y + z * z)
    R[0, 1] = 2 * (x * y - w * z)
    R[0, 2] = 2 * (x * z + w * y)
    R[1, 0] = 2 * (x * y + w * z)
    R[1, 1] = 1 - 2 * (x * x + z * z)
    R[1, 2] = 2 * (y * z - w * x)
    R[2, 0] = 2 * (x * z - w * y)
    R[2, 1] = 2 * (y * z + w * x)
    R[2, 2] = 1 - 2 * (x * x + y * y)


@numba.njit(cache=True)
def _set_points(out, j, q_des, qd_des, kp, kd):
    """Motor ``j``'s PD set-points and gains into the command row (the LowCmd part of :data:`COMMAND_LAYOUT`)."""
    out[CMD_Q_DES + j] = q_des
    out[CMD_QD_DES + j] = qd_des
    out[CMD_KP + j] = kp
    out[CMD_KD + j] = kd


@numba.njit(cache=True)
def control_kernel(t, sensor, out, state, prm, q_ref, qd_ref, u, tau_j):
    """One control step: sensor row -> command row (layouts above); ``state`` = [phase, touch-down time, thigh offset]."""
    kpa, kda = prm[8], prm[9]
    l1, l2 = prm[14], prm[15]
    R = np.empty((3, 3))
    _quat_to_rot(sensor[3], sensor[4], sensor[5], sensor[6], R)
    pitch = np.arctan2(R[0, 2], R[2, 2])  # + nose down (trial.TrialLog's pitch)
    phase = _update_phase(t, sensor, state, prm)
    qs = np.empty(4)
    qds = np.empty(4)
    gp, gd = _joint_reference(t, phase, prm, q_ref, qd_ref, qs, qds)
    _place_feet(t, phase, prm, state, pitch, qs)
    uf = np.zeros(4)
    k = _force_profile(t, phase, prm[3], u, uf)
    for j in range(4):
        out[36 + j] = uf[j]
    out[40] = phase
    J = np.empty((3, 3))
    for leg in range(4):
        pair = 0 if leg < 2 else 1  # FR, FL front; RR, RL rear
        base = 3 * leg
        q0, q1, q2 = sensor[13 + base], sensor[14 + base], sensor[15 + base]
        v0, v1, v2 = sensor[25 + base], sensor[26 + base], sensor[27 + base]
        # PD: abduction to 0, thigh/calf to the sagittal reference (stance gains on legs in contact)
        stance = phase == 0.0 or (phase == 1.0 and pair == 1)
        kpl_, kdl_ = (prm[24], prm[25]) if stance else (gp, gd)
        out[base] = kpa * (0.0 - q0) + kda * (0.0 - v0)
        out[base + 1] = kpl_ * (qs[2 * pair] - q1) + kdl_ * (qds[2 * pair] - v1)
        out[base + 2] = kpl_ * (qs[2 * pair + 1] - q2) + kdl_ * (qds[2 * pair + 1] - v2)
        _set_points(out, base, 0.0, 0.0, kpa, kda)
        _set_points(out, base + 1, qs[2 * pair], qds[2 * pair], kpl_, kdl_)
        _set_points(out, base + 2, qs[2 * pair + 1], qds[2 * pair + 1], kpl_, kdl_)
        # feed-forward: half the pair's force on each foot, world -> trunk frame
        fx, fz = 0.5 * uf[2 * pair], 0.5 * uf[2 * pair + 1]
        fb0 = R[0, 0] * fx + R[2, 0] * fz
        fb1 = R[0, 1] * fx + R[2, 1] * fz
        fb2 = R[0, 2] * fx + R[2, 2] * fz
        if fx != 0.0 or fz != 0.0:
            leg_jacobian(q0, q1, q2, prm[16 + leg], l1, l2, J)
            for c in range(3):
                out[12 + base + c] = -(J[0, c] * fb0 + J[1, c] * fb1 + J[2, c] * fb2)
        else:
            for c in range(3):
                out[12 + base + c] = 0.0
        if phase < 3.0 and k < tau_j.shape[0]:  # joint-torque feed-forward until touch-down
            out[12 + base + 1] += tau_j[k, 2 * pair]
            out[12 + base + 2] += tau_j[k, 2 * pair + 1]
    for j in range(12):
        out[24 + j] = out[j] + out[12 + j]


@numba.njit(cache=True)
def feedforward_torques(q, quat, u, ly, l1, l2, out):
    """Force-profile feed-forward tau = -J(q)^T R^T (u/2) of :func:`control_kernel` at many instants, into ``out``.

    Row i is one instant: joint angles ``q`` (n, 12), trunk quaternion ``quat`` (n, 4; w, x, y, z) and
    force ``u`` (n, 4; front x, front z, rear x, rear z) give the 12 motors' torques ``out`` (n, 12),
    N*m, by the kernel's own rotation and :func:`leg_jacobian` (``ly`` (4,): lateral thigh offsets,
    ``l1``, ``l2``: link lengths). No phase logic: every leg gets half its pair's force as given.
    """
    R = np.empty((3, 3))
    J = np.empty((3, 3))
    for i in range(q.shape[0]):
        _quat_to_rot(quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3], R)
        for leg in range(4):
            pair = 0 if leg < 2 else 1
            base = 3 * leg
            fx, fz = 0.5 * u[i, 2 * pair], 0.5 * u[i, 2 * pair + 1]
            fb0 = R[0, 0] * fx + R[2, 0] * fz
            fb1 = R[0, 1] * fx + R[2, 1] * fz
            fb2 = R[0, 2] * fx + R[2, 2] * fz
            leg_jacobian(q[i, base], q[i, base + 1], q[i, base + 2], ly[leg], l1, l2, J)
            for c in range(3):
                out[i, base + c] = -(J[0, c] * fb0 + J[1, c] * fb1 + J[2, c] * fb2)


@numba.njit(cache=True)
def _update_phase(t, sensor, state, prm):
    """Phase logic: the time schedule, then touch-down (a foot's normal force above the threshold, at least
    ``min_flight`` after the scheduled take-off) latches phase 3; writes ``state`` and returns the phase."""
    t_dc, t_sc, f_td, min_fl = prm[0], prm[1], prm[12], prm[13]
    t_c = t_dc + t_sc
    phase = state[0]
    if phase < 3.0:
        if t < t_dc:
            phase = 0.0
        elif t < t_c:
            phase = 1.0
        else:
            phase = 2.0
            if t >= t_c + min_fl:
                for i in range(4):
                    if sensor[37 + 3 * i + 2] > f_td:
                        phase = 3.0
                        state[1] = t
                        break
    state[0] = phase
    return phase


@numba.njit(cache=True)
def _joint_reference(t, phase, prm, q_ref, qd_ref, qs, qds):
    """Sagittal joint reference at ``t`` into ``qs``, ``qds`` (linearly interpolated; the landing posture at rest
    once landed); returns the thigh/calf PD gains of the phase."""
    t0, dt_ref = prm[4], prm[5]
    kp, kd, kpl, kdl = prm[6], prm[7], prm[10], prm[11]
    if phase == 3.0:
        for j in range(4):
            qs[j] = prm[20 + j]
            qds[j] = 0.0
        gp, gd = kpl, kdl
    else:
        n = q_ref.shape[0]
        tc, rate = _reference_clock(t, prm[0] + prm[1], prm[2], prm[26]) if phase == 2.0 else (t, 1.0)
        s = (tc - t0) / dt_ref
        if s <= 0.0:
            i0, a = 0, 0.0
        elif s >= n - 1:
            i0, a = n - 2, 1.0
        else:
            i0 = int(s)
            a = s - i0
        for j in range(4):
            qs[j] = (1 - a) * q_ref[i0, j] + a * q_ref[i0 + 1, j]
            qds[j] = rate * ((1 - a) * qd_ref[i0, j] + a * qd_ref[i0 + 1, j])
        gp, gd = kp, kd
    return gp, gd


@numba.njit(cache=True)
def _place_feet(t, phase, prm, state, pitch, qs):
    """Landing foot placement (``ControllerConfig.land_pitch_gain`` g = ``prm[27]``; module docstring): in flight the
    thigh set-points turn by -g w(t) x the trunk pitch, w rising linearly from 0 at the scheduled take-off to 1 where
    the flight's reference ends (``swing_lead`` before the scheduled touch-down); after touch-down the offset stays
    at its last flight value (``state[2]``), so the planted legs keep their stiffness."""
    g = prm[27]
    if g == 0.0:
        return
    if phase == 2.0:
        t_c, span = prm[0] + prm[1], max(prm[2] - prm[26], 1e-3)
        state[2] = -g * min(1.0, max(0.0, (t - t_c) / span)) * pitch
    elif phase != 3.0:
        return
    qs[0] += state[2]
    qs[2] += state[2]


@numba.njit(cache=True)
def _reference_clock(t, t_c, t_fl, lead):
    """(reference time, its rate) at flight time ``t`` >= ``t_c``: the flight of length ``t_fl`` played so
    that it ends ``lead`` s early, then held at its end (rate 0); ``lead`` 0 is the identity."""
    if lead <= 0.0:
        return t, 1.0
    r = t_fl / (t_fl - lead)
    tc = t_c + (t - t_c) * r
    if tc >= t_c + t_fl:
        return t_c + t_fl, 0.0
    return tc, r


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


@numba.njit(cache=True)
def _force_profile(t, phase, u_dt, u, uf):
    """Force profile at ``t`` into ``uf`` (zero in flight and after landing, the front pair's zero in rear-leg
    contact); returns its 1 ms sample index."""
    k = int(t / u_dt + 1e-9)
    if phase < 2.0 and k < u.shape[0]:
        for j in range(4):
            uf[j] = u[k, j]
        if phase == 1.0:
            uf[0] = 0.0
            uf[1] = 0.0
    return k


def sagittal_reference_from_keyframes(times, postures, dt: float = 0.01) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Piecewise-linear joint reference through keyframe ``postures`` (k, 4) at ``times`` (k,), sampled at ``dt``.

    Returns (t_ref, q_ref, qd_ref); qd_ref is the slope of each segment.
    """
    times = np.asarray(times, float)
    postures = np.asarray(postures, float)
    t = np.arange(0.0, times[-1] + dt / 2, dt)
    q = np.stack([np.interp(t, times, postures[:, j]) for j in range(4)], axis=1)
    qd = np.gradient(q, dt, axis=0)
    return t, q, qd


def handset_jump(distance_hint: float = 0.36, params: robot.RobotParams | None = None) -> JumpCommand:
    """A hand-set nominal forward jump (no optimisation) for demos and benchmarks.

    Crouch (trunk at the robot's crouch height, A1: 0.20 m) for 0.15 s carrying the weight, push with all legs for 0.25 s (vertical
    force rising to 1.8 m g in a half-sine, forward force a share of it), push with the rear legs for
    0.15 s, tuck in a 0.35 s flight window, land in a crouch. The forward share is
    0.4 * distance_hint / 0.36 (capped below the friction coefficient); at the default the plant on
    hard ground jumps about 0.24 m with a 0.19 s flight and touches down at 21 deg pitch, without a crash at
    0-6 ms of latency (found by a small grid search over the phase forces and postures, keeping pitch
    small; since the floor's friction became 0.8, :class:`jumpilc_core.sim.Ground`, the rear knee at
    take-off is -0.9 rad instead of -0.7: with feet that no longer slide, -0.7 pitched the jump 35 deg
    and crashed it). Not a trajectory-optimised reference.
    """
    m = robot.load_description(params).total_mass
    W = m * 9.81
    st = robot.standing_configuration((params or robot.RobotParams.default()).crouch_height, params)
    crouch = (st["hip"], st["knee"]) * 2
    t_hold, t_push, t_sc, t_fl = 0.15, 0.25, 0.15, 0.35
    t_dc = t_hold + t_push
    share = float(np.clip(0.4 * distance_hint / 0.36, 0.0, 0.55))
    n = int(round((t_dc + t_sc) / 0.001))
    t = np.arange(n) * 0.001
    u = np.zeros((n, 4))
    w = np.sin(np.pi * np.clip((t - t_hold) / t_push, 0.0, 1.0)) * (t >= t_hold) * (t < t_dc)
    fz = np.where(t < t_dc, W * (1.0 + 0.8 * w), 0.0)
    u[:, 1] = u[:, 3] = fz / 2  # front z, rear z
    u[:, 0] = u[:, 2] = share * fz / 2 * w  # forward push
    ws = np.sin(np.pi * np.clip((t - t_dc) / t_sc, 0.0, 1.0)) * (t >= t_dc)
    u[:, 3] += 0.3 * W * ws
    u[:, 2] += share * 0.3 * W * ws
    tuck = (1.0, -2.0, 1.0, -2.0)
    land = (0.8, -1.6, 0.8, -1.6)
    times = [0.0, t_hold, t_dc, t_dc + t_sc, t_dc + t_sc + 0.12, t_dc + t_sc + t_fl, t_dc + t_sc + t_fl + 0.3]
    postures = [crouch, crouch, (0.3, -0.8, 0.6, -1.3), (1.0, -2.0, 0.9, -0.9), tuck, land, land]
    t_ref, q_ref, qd_ref = sagittal_reference_from_keyframes(times, postures)
    return JumpCommand(t_ref, q_ref, qd_ref, u, t_dc, t_sc, t_fl, np.array(land), name="handset_jump",
                       meta={"source": "handset", "distance_hint_m": distance_hint})
