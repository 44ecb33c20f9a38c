"""The model's compiled kernels (numba): the knee of a moved body over a fixed foot (:func:`knee_heights_kernel`).

Row by row, the same arithmetic in the same order as the array code it replaced (:func:`jumpilc_core.model.srb.moved_trunk`,
the inverse kinematics of :meth:`jumpilc_core.model.legs.LegGeometry.inverse` with the calf clamped only where the
links cannot reach, the thigh's end): its results are bitwise those of that code (checked when it was written; ``tests/test_ilc.py`` re-derives the knee by another
construction). The learner evaluates it at seven points per stance instant each update (:mod:`jumpilc_core.ilc.constraints`).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def knee_heights_kernel(pitch, x, z, bx, bz, dx, footx, footz, hip_x, hip_z, l1, l2, out):
    """out[r] = world z of the knee: body (CoM ``x``, ``z``, ``pitch``; trunk origin ``bx``, ``bz``) moved by ``dx[r]``,
    foot at (``footx[r]``, ``footz[r]``), the leg's inverse kinematics (knee bent backwards, calf clamped only where the
    links cannot reach)."""
    for r in range(len(pitch)):
        c0, s0 = np.cos(pitch[r]), np.sin(pitch[r])
        wx, wz = x[r] - bx[r], z[r] - bz[r]
        dbx, dbz = c0 * wx - s0 * wz, s0 * wx + c0 * wz  # the CoM in the trunk frame
        th = pitch[r] + dx[r, 2]
        if th == pitch[r]:  # no pitch change: the same angle, the same cos and sin
            c, s = c0, s0
        else:
            c, s = np.cos(th), np.sin(th)
        ox = x[r] + dx[r, 0] - (c * dbx + s * dbz)
        oz = z[r] + dx[r, 1] - (-s * dbx + c * dbz)
        rx, rz = footx[r] - ox, footz[r] - oz
        px, pz = (c * rx - s * rz) - hip_x, (s * rx + c * rz) - hip_z
        c2 = (px * px + pz * pz - l1 ** 2 - l2 ** 2) / (2 * l1 * l2)
        q2 = -np.arccos(min(max(c2, -1.0), 1.0))
        q1 = np.arctan2(-px, -pz) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
        kx, kz = hip_x - l1 * np.sin(q1), hip_z - l1 * np.cos(q1)
        out[r] = oz - s * kx + c * kz


@numba.njit(cache=True)
def knee_gradient_kernel(pitch, x, z, bx, bz, footx, footz, hip_x, hip_z, l1, l2, out):
    """out[r] = d (world z of the knee) / d (x, z, pitch) of the body at its logged state, foot fixed: the derivative of
    :func:`knee_heights_kernel` at ``dx = 0`` by the chain rule, step by step through the same construction (the
    trunk moved, the foot in the hip frame, the leg's inverse kinematics, the thigh's end). Zero through the calf
    where the links cannot reach (the clamp)."""
    for r in range(len(pitch)):
        c, s = np.cos(pitch[r]), np.sin(pitch[r])
        wx, wz = x[r] - bx[r], z[r] - bz[r]
        dbx, dbz = c * wx - s * wz, s * wx + c * wz  # the CoM in the trunk frame
        ox = x[r] - (c * dbx + s * dbz)
        oz = z[r] - (-s * dbx + c * dbz)
        rx, rz = footx[r] - ox, footz[r] - oz
        px, pz = (c * rx - s * rz) - hip_x, (s * rx + c * rz) - hip_z
        c2 = (px * px + pz * pz - l1 ** 2 - l2 ** 2) / (2 * l1 * l2)
        q2 = -np.arccos(min(max(c2, -1.0), 1.0))
        sa, ca = l2 * np.sin(q2), l1 + l2 * np.cos(q2)
        q1 = np.arctan2(-px, -pz) - np.arctan2(sa, ca)
        kx, kz = hip_x - l1 * np.sin(q1), hip_z - l1 * np.cos(q1)
        for j in range(3):  # d/dx, d/dz, d/dpitch
            dc, ds = (-s, c) if j == 2 else (0.0, 0.0)
            dox = (1.0 if j == 0 else 0.0) + (s * dbx - c * dbz if j == 2 else 0.0)
            doz = (1.0 if j == 1 else 0.0) + (c * dbx + s * dbz if j == 2 else 0.0)
            drx, drz = -dox, -doz
            dpx = c * drx - s * drz + dc * rx - ds * rz
            dpz = s * drx + c * drz + ds * rx + dc * rz
            dc2 = (px * dpx + pz * dpz) / (l1 * l2)
            dq2 = dc2 / np.sqrt(1.0 - c2 * c2) if -1.0 < c2 < 1.0 else 0.0
            dsa, dca = l2 * np.cos(q2) * dq2, -l2 * np.sin(q2) * dq2
            dq1 = (pz * dpx - px * dpz) / (px * px + pz * pz) - (ca * dsa - sa * dca) / (sa * sa + ca * ca)
            dkx, dkz = -l1 * np.cos(q1) * dq1, l1 * np.sin(q1) * dq1
            out[r, j] = doz - ds * kx - s * dkx + dc * kz + c * dkz
