"""The 2D legs of the sagittal model: hip positions, link lengths, forward and inverse kinematics, joint ranges.

Every figure comes from the URDF (:func:`jumpilc_core.model.robot.load_description`); a leg pair (front, rear) lumps its
left and right legs, joint order (thigh, calf).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .robot import LEG_PAIRS, LEGS, RobotParams, load_description


@dataclass(frozen=True)
class LegGeometry:
    """Sagittal leg geometry from the URDF: hip (thigh-joint) x, z in the trunk frame (m) and link lengths (m)."""

    hip_x: dict[str, float]
    hip_z: dict[str, float]
    thigh_length: float
    calf_length: float
    calf_range: tuple[float, float] = (-np.inf, np.inf)  # URDF calf-joint limits, rad

    def foot(self, pair: str, q1, q2) -> tuple[np.ndarray, np.ndarray]:
        """Foot centre (x, z) in the trunk frame of the ``pair`` leg at thigh ``q1`` and calf ``q2`` (rad), m."""
        l1, l2 = self.thigh_length, self.calf_length
        return (self.hip_x[pair] - l1 * np.sin(q1) - l2 * np.sin(q1 + q2),
                self.hip_z[pair] - l1 * np.cos(q1) - l2 * np.cos(q1 + q2))

    def inverse(self, pair: str, bx, bz) -> tuple[np.ndarray, np.ndarray]:
        """Thigh and calf angles (rad, knee bent backwards) putting the foot at (bx, bz) in the trunk frame.

        Targets out of reach are moved onto the reachable annulus of the calf-joint range along
        the hip-foot line (the closest posture the leg can take). (The geometric posture, clamped only where the
        links cannot reach, is :func:`jumpilc_core.model.kernels.knee_heights_kernel`'s: a measured leg whose calf is
        beyond its joint range keeps its true knee there.)
        """
        l1, l2 = self.thigh_length, self.calf_length
        px, pz = np.asarray(bx, float) - self.hip_x[pair], np.asarray(bz, float) - self.hip_z[pair]
        c2 = (px ** 2 + pz ** 2 - l1 ** 2 - l2 ** 2) / (2 * l1 * l2)
        lo, hi = np.cos(np.clip(self.calf_range, -np.pi, 0.0))  # cos(lower) <= c2 <= cos(upper) within the joint range
        q2 = -np.arccos(np.clip(c2, min(lo, hi), max(lo, hi)))
        q1 = np.arctan2(-px, -pz) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
        return q1, q2


def sagittal_joint_limits(params: RobotParams | None = None) -> tuple[np.ndarray, np.ndarray]:
    """URDF angle limits (rad) of the 2D joints (front hip, knee, rear hip, knee): the right legs' thigh and
    calf joints of each pair (front and rear ranges differ on the Go2)."""
    desc = load_description(params)
    names = [f"{leg}_{kind}_joint" for leg in ("FR", "RR") for kind in ("thigh", "calf")]
    return (np.array([desc.joint(n).lower for n in names]), np.array([desc.joint(n).upper for n in names]))


def leg_geometry(params: RobotParams | None = None) -> LegGeometry:
    """Hip positions per 2D leg (front, rear) and thigh/calf lengths, from the URDF."""
    desc = load_description(params)
    hx, hz = {}, {}
    for pair, (right, _left) in LEG_PAIRS.items():
        hip = desc.joint(f"{right}_hip_joint")
        th = desc.joint(f"{right}_thigh_joint")
        hx[pair] = hip.xyz[0] + th.xyz[0]
        hz[pair] = hip.xyz[2] + th.xyz[2]
    calf = desc.joint("FR_calf_joint")
    foot = desc.joint("FR_foot_fixed")
    return LegGeometry(hx, hz, float(-calf.xyz[2]), float(-foot.xyz[2]), (float(calf.lower), float(calf.upper)))


def standing_configuration(height: float = 0.30, params: RobotParams | None = None) -> dict[str, float]:
    """Sagittal joint angles (rad) that put the feet under the hips with the trunk at ``height`` (m).

    Returns {'hip': ..., 'knee': ...} for a symmetric knee-backward stance (A1 convention).
    """
    g = leg_geometry(params)
    r = load_description(params).params.foot_radius
    d = height - r + g.hip_z["front"]  # hip-to-foot-centre distance straight down
    l1, l2 = g.thigh_length, g.calf_length
    if not abs(l1 - l2) < d < l1 + l2:
        raise ValueError(f"standing height {height} m is out of the legs' reach")
    knee = -np.arccos((d**2 - l1**2 - l2**2) / (2 * l1 * l2))
    hip = -np.arctan2(l2 * np.sin(knee), l1 + l2 * np.cos(knee))
    return {"hip": float(hip), "knee": float(knee)}


def sagittal_to_joints(sagittal_q, abduction: float = 0.0) -> np.ndarray:
    """2D joint values (front hip, front knee, rear hip, rear knee) to the 12 joints, left = right."""
    fh, fk, rh, rk = sagittal_q
    per_leg = {"FR": (abduction, fh, fk), "FL": (-abduction, fh, fk), "RR": (abduction, rh, rk), "RL": (-abduction, rh, rk)}
    return np.array([v for leg in LEGS for v in per_leg[leg]], dtype=float)
