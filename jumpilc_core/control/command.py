"""What one trial executes (:class:`JumpCommand`: joint reference, force profile, contact schedule) and the joint
reference the controller plays at each instant (:func:`reference_at`, with the swing lead of
:mod:`jumpilc_core.control.controller`)."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass, field

import numpy as np

from .kernels import reference_clocks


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

    def with_joint_offset(self, dq: np.ndarray) -> "JumpCommand":
        """The command with its joint reference moved by ``dq`` (M, 4; rad, sample i at t = i u_dt, zero after).

        The reference is resampled to the ``u_dt`` grid (exact for a reference already on it) and
        ``qd_ref`` gets the offset's time derivative. A zero offset returns the command unchanged.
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
    ``lead`` (s): identity before the scheduled take-off (stance), the kernel's own clock from it on
    (:func:`jumpilc_core.control.kernels.reference_clocks`, as it plays it in flight; after a touch-down the kernel
    holds the landing posture instead)."""
    t = np.asarray(t, float)
    flat = np.ascontiguousarray(t.ravel())
    tc, rate = np.empty_like(flat), np.empty_like(flat)
    reference_clocks(flat, command.t_dc + command.t_sc, command.t_fl, float(lead), tc, rate)
    return tc.reshape(t.shape), rate.reshape(t.shape)


def reference_at(t: np.ndarray, command: "JumpCommand", lead: float) -> tuple[np.ndarray, np.ndarray]:
    """The sagittal joint reference and its rate the controller plays at ``t`` (before a touch-down), (len(t), 4)."""
    tc, rate = reference_clock(t, command, lead)
    q = np.stack([np.interp(tc, command.t_ref, command.q_ref[:, j]) for j in range(4)], axis=1)
    qd = np.stack([np.interp(tc, command.t_ref, command.qd_ref[:, j]) for j in range(4)], axis=1) * rate[:, None]
    return q, qd


