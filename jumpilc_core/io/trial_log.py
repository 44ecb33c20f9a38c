"""The trial log: one record type for simulated and hardware trials, the learner's only input.

Conventions: x forward, y left, z up (world); pitch positive nose-down, i.e. a right-hand rotation
about the left-pointing y axis; SI units throughout (m, rad, N, N*m, V, s). ``x``, ``z`` are the
trunk's centre of mass (URDF trunk link CoM) in the world; ``pitch`` the trunk's. Joint arrays follow
:data:`jumpilc_core.model.robot.JOINT_NAMES`, foot arrays :data:`jumpilc_core.model.robot.LEGS`; ``u`` is the
applied force profile per 2D leg (front x, front z, rear x, rear z), ground force on the robot.

Everything the learner needs is derived here from the raw rows (base pose and twist, joints, torques,
foot forces): a hardware log (motion capture + robot log) builds the same record through
:meth:`TrialLog.from_rows`. One file per trial: ``.npz`` with every array and the metadata as JSON.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import files
from ..model import robot

BAD_LANDING_PITCH = np.deg2rad(70.0)
"""A landing is bad when |pitch| exceeds 70 degrees after touch-down (paper); see :func:`landing_check`."""
CONTACT_FORCE = 1.0
"""A foot is in contact when its normal force exceeds this (N) in take-off/touch-down detection."""

LOG_ARRAYS = ("t", "base_pos", "base_quat", "base_linvel", "base_angvel", "x", "z", "pitch", "xd", "zd", "pitchd",
              "q", "qd", "tau_pd", "tau_ff", "tau_cmd", "tau_applied", "voltage", "foot_force", "u", "phase",
              "crash")
"""The arrays of a trial log, as :meth:`TrialLog.save` writes them (a skill embeds its last trial's with a prefix)."""


@dataclass(frozen=True, eq=False)
class TrialLog:
    """One trial at 1 kHz; see the module docstring for conventions. ``meta`` holds events and provenance."""

    t: np.ndarray  # (N,) s
    base_pos: np.ndarray  # (N, 3) trunk frame origin, m
    base_quat: np.ndarray  # (N, 4) w, x, y, z
    base_linvel: np.ndarray  # (N, 3) world velocity of the trunk origin, m/s
    base_angvel: np.ndarray  # (N, 3) world angular velocity, rad/s
    x: np.ndarray  # (N,) trunk CoM, m
    z: np.ndarray
    pitch: np.ndarray  # (N,) rad, nose-down positive
    xd: np.ndarray
    zd: np.ndarray
    pitchd: np.ndarray
    q: np.ndarray  # (N, 12) rad
    qd: np.ndarray  # (N, 12) rad/s
    tau_pd: np.ndarray  # (N, 12) N*m
    tau_ff: np.ndarray
    tau_cmd: np.ndarray
    tau_applied: np.ndarray  # after the motor limits
    voltage: np.ndarray  # (N, 12) V, estimated rho*tau_applied + sigma*qd
    foot_force: np.ndarray  # (N, 4, 3) ground force on each foot, world, N
    u: np.ndarray  # (N, 4) applied force profile, N
    phase: np.ndarray  # (N,) int: 0 all-leg, 1 rear-leg, 2 flight, 3 landed
    crash: np.ndarray  # (N,) bool: trunk or knee touching ground/obstacle
    meta: dict = field(default_factory=dict)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_rows(cls, t, base_pos, base_quat, base_linvel, base_angvel, q, qd, foot_force, *, tau_pd=None,
                  tau_ff=None, tau_cmd=None, tau_applied=None, u=None, phase=None, crash=None, n_eval=None,
                  params: robot.RobotParams | None = None, meta: dict | None = None) -> "TrialLog":
        """Build a log from raw per-step rows, deriving CoM, pitch, voltage and events."""
        params = params or robot.RobotParams.default()
        t = np.asarray(t, float)
        n = len(t)
        zeros12 = np.zeros((n, 12))
        base_pos, base_quat = np.asarray(base_pos, float), np.asarray(base_quat, float)
        base_linvel, base_angvel = np.asarray(base_linvel, float), np.asarray(base_angvel, float)
        R = quat_to_matrix(base_quat)
        c = np.array(robot.load_description(params).links["trunk"].com)
        rc = R @ c
        com = base_pos + rc
        vcom = base_linvel + np.cross(base_angvel, rc)
        pitch = np.unwrap(np.arctan2(R[:, 0, 2], R[:, 2, 2]))
        qd = np.asarray(qd, float)
        tau_applied = zeros12 if tau_applied is None else np.asarray(tau_applied, float)
        voltage = params.per_joint(params.rho_kind) * tau_applied + params.per_joint(params.sigma_kind) * qd
        log = cls(t=t, base_pos=base_pos, base_quat=base_quat, base_linvel=base_linvel, base_angvel=base_angvel,
                  x=com[:, 0], z=com[:, 2], pitch=pitch, xd=vcom[:, 0], zd=vcom[:, 2], pitchd=base_angvel[:, 1],
                  q=np.asarray(q, float), qd=qd,
                  tau_pd=zeros12 if tau_pd is None else np.asarray(tau_pd, float),
                  tau_ff=zeros12 if tau_ff is None else np.asarray(tau_ff, float),
                  tau_cmd=zeros12 if tau_cmd is None else np.asarray(tau_cmd, float),
                  tau_applied=tau_applied, voltage=voltage,
                  foot_force=np.asarray(foot_force, float).reshape(n, 4, 3),
                  u=np.zeros((n, 4)) if u is None else np.asarray(u, float),
                  phase=np.full(n, -1, np.int8) if phase is None else np.asarray(phase).astype(np.int8),
                  crash=np.zeros(n, bool) if crash is None else np.asarray(crash, bool),
                  meta=dict(meta or {}))
        log.meta.update(log._events(n_eval, params))
        return log

    def _events(self, n_eval, params) -> dict:
        fz = self.foot_force[:, :, 2]
        airborne = np.all(fz <= CONTACT_FORCE, axis=1)
        takeoff = touchdown = None
        flight = flight_run(airborne, 20)
        if flight is not None:
            takeoff = float(self.t[flight[0]])
            if flight[1] < len(self.t):
                touchdown = float(self.t[flight[1]])
        ev = {"takeoff_t": takeoff, "touchdown_t": touchdown, **landing_check(self.t, self.pitch, takeoff, touchdown),
              "crashed": bool(self.crash.any()),
              "speed_violations": int(np.sum(np.abs(self.qd) > params.per_joint(params.joint_speed_limit))),
              "max_abs_joint_speed": float(np.abs(self.qd).max()) if len(self.qd) else 0.0,
              "max_abs_torque": float(np.abs(self.tau_applied).max()) if len(self.t) else 0.0,
              "max_abs_voltage": float(np.abs(self.voltage).max()) if len(self.t) else 0.0,
              "joint_names": list(robot.JOINT_NAMES), "legs": list(robot.LEGS)}
        if n_eval is not None:
            k = int(min(n_eval, len(self.t) - 1))
            ev["n_eval"] = k
            ev["eval_t"] = float(self.t[k])
            ev["eval_state"] = [float(v[k]) for v in (self.x, self.z, self.pitch, self.xd, self.zd, self.pitchd)]
        return ev

    # ------------------------------------------------------------------ access
    @property
    def takeoff_t(self) -> float | None:
        """Take-off time (s): the start of the flight, the first long run with all feet off the ground (:func:`flight_run`)."""
        return self.meta.get("takeoff_t")

    @property
    def touchdown_t(self) -> float | None:
        """First foot contact after take-off (s)."""
        return self.meta.get("touchdown_t")

    @property
    def bad_landing(self) -> bool:
        """|pitch| above 70 degrees after touch-down."""
        return bool(self.meta.get("bad_landing", False))

    @property
    def bad_landing_angle(self) -> bool:
        """The paper's count: the landing angle (pitch at touch-down) above 70 degrees (:func:`landing_check`)."""
        return bool(self.meta.get("bad_landing_angle", False))

    @property
    def crashed(self) -> bool:
        """Trunk or knee touched the ground or an obstacle."""
        return bool(self.meta.get("crashed", False))

    @property
    def eval_state(self) -> np.ndarray:
        """(x, z, pitch, xd, zd, pitchd) at the evaluation instant t = N (m, rad, m/s, rad/s)."""
        return np.array(self.meta["eval_state"])

    def body_state(self) -> np.ndarray:
        """(N, 6) trunk state (x, z, pitch, xd, zd, pitchd) per step, the SRB model's state."""
        return np.stack([self.x, self.z, self.pitch, self.xd, self.zd, self.pitchd], axis=1)

    def sagittal_q(self) -> np.ndarray:
        """(N, 4) joint angles (front hip, front knee, rear hip, rear knee): mean of left and right."""
        q = self.q.reshape(-1, 4, 3)
        return np.stack([(q[:, 0, 1] + q[:, 1, 1]) / 2, (q[:, 0, 2] + q[:, 1, 2]) / 2,
                         (q[:, 2, 1] + q[:, 3, 1]) / 2, (q[:, 2, 2] + q[:, 3, 2]) / 2], axis=1)

    def __len__(self) -> int:
        return len(self.t)

    # ------------------------------------------------------------------ files
    def to_arrays(self, prefix: str = "") -> dict:
        """The log as npz arrays (``LOG_ARRAYS`` and ``meta_json``), each name behind ``prefix``."""
        arrays = {f"{prefix}{k}": getattr(self, k) for k in LOG_ARRAYS}
        arrays[f"{prefix}meta_json"] = np.array(files.to_json(self.meta))
        return arrays

    @classmethod
    def from_arrays(cls, z, prefix: str = "", source: str | Path = "the file") -> "TrialLog":
        """The log :meth:`to_arrays` wrote into ``z`` (an npz or dict) behind ``prefix``."""
        missing = [k for k in LOG_ARRAYS + ("meta_json",) if f"{prefix}{k}" not in z]
        if missing:
            raise files.FileContentError(f"{source}: not a trial log (missing {[prefix + k for k in missing]})")
        return cls(**{k: np.array(z[f"{prefix}{k}"]) for k in LOG_ARRAYS},
                   meta=json.loads(str(z[f"{prefix}meta_json"])))

    def save(self, path: str | Path, overwrite: bool = False) -> Path:
        """Write the log to ``path`` (.npz) atomically; an existing file is refused unless ``overwrite``."""
        return files.atomic_write_npz(path, self.to_arrays(), overwrite=overwrite)

    @classmethod
    def load(cls, path: str | Path) -> "TrialLog":
        """Read a log written by :meth:`save`."""
        return cls.from_arrays(files.read_npz(path), source=path)

    def equals(self, other: "TrialLog") -> bool:
        """Bit-for-bit equality of every array and of the metadata."""
        return all(np.array_equal(getattr(self, k), getattr(other, k)) for k in LOG_ARRAYS) and \
            files.to_json(self.meta) == files.to_json(other.meta)


def max_friction_ratio(foot_force: np.ndarray, min_normal: float = 1.0) -> float:
    """Largest |f_t| / f_z over feet carrying more than ``min_normal`` N, from (N, 4, 3) forces; 0 if none."""
    fn = foot_force[..., 2]
    ft = np.hypot(foot_force[..., 0], foot_force[..., 1])
    loaded = fn > min_normal
    return float((ft[loaded] / fn[loaded]).max()) if loaded.any() else 0.0


def quat_to_matrix(quat: np.ndarray) -> np.ndarray:
    """(N, 4) unit quaternions (w, x, y, z) to (N, 3, 3) rotation matrices."""
    w, x, y, z = np.moveaxis(np.asarray(quat, float), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def landing_check(t: np.ndarray, pitch: np.ndarray, takeoff_t: float | None, touchdown_t: float | None) -> dict:
    """The landing facts of a trial: ``landing_pitch`` (rad, at touch-down), ``max_abs_pitch_after_touchdown``
    and ``bad_landing``: |pitch| above :data:`BAD_LANDING_PITCH` after touch-down. When no touch-down is
    detected (the feet never came back to the ground, e.g. the robot ended on its back or knees), the check
    runs from take-off, and without a take-off over the whole trial: a trial that tips over counts as a bad
    landing whether or not its feet touched down (``bad_landing_from`` says which).

    ``bad_landing_angle`` is the paper's own count (its Table I, "number of bad landing angle"): the
    *landing angle*, the pitch at touch-down, above :data:`BAD_LANDING_PITCH` -- the state a landing
    controller is handed. ``bad_landing`` also counts the trials our simple landing controller (a PD to
    a crouch) lets tip over after a touch-down at a small angle, so it is the stricter of the two; a
    trial with no detected touch-down has no landing angle and counts in both when it tips over."""
    i_td = None if touchdown_t is None else int(min(np.searchsorted(t, touchdown_t - 1e-9), len(t) - 1))
    after_td = pitch[i_td:] if i_td is not None else pitch[:0]
    if i_td is not None:
        window, start = after_td, "touchdown"
    elif takeoff_t is not None:
        window, start = pitch[int(np.searchsorted(t, takeoff_t - 1e-9)):], "takeoff (no touch-down detected)"
    else:
        window, start = pitch, "start (no take-off detected)"
    bad = bool(np.any(np.abs(window) > BAD_LANDING_PITCH))
    return {"landing_pitch": None if i_td is None else float(pitch[i_td]), "bad_landing": bad,
            "bad_landing_angle": bad if i_td is None else bool(abs(pitch[i_td]) > BAD_LANDING_PITCH),
            "bad_landing_from": start,
            "max_abs_pitch_after_touchdown": float(np.abs(after_td).max()) if len(after_td) else None}


def flight_run(airborne: np.ndarray, min_length: int = 20) -> tuple[int, int] | None:
    """(first, one past the last) sample of the flight: the first airborne run that is long, or None.

    Long: at least ``min_length`` samples and at least half the longest airborne run. A short hop in
    the push-off (all feet off the ground for some 10-60 ms before a rear foot touches again and the
    jump goes on) is not the flight; neither is a fall or a bounce after the landing, which come after it.
    """
    a = np.r_[False, np.asarray(airborne, bool), False]
    edges = np.flatnonzero(np.diff(a.astype(np.int8)))
    starts, ends = edges[0::2], edges[1::2]
    if not len(starts):
        return None
    lengths = ends - starts
    ok = np.flatnonzero((lengths >= min_length) & (lengths >= 0.5 * lengths.max()))
    return (int(starts[ok[0]]), int(ends[ok[0]])) if len(ok) else None
