"""The MoCap readers' compiled kernels (numba): the clock search's mismatch per offset (:func:`offset_costs`).

Compiled because the search tries a thousand offsets over the stance's samples: in NumPy each step is a (offsets,
samples) temporary, in a loop it is a pass over the samples per offset.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def offset_costs(take_t, base_z, pitch, t_robot, bx, bz, calf, force, grid, plain, full):
    """For each offset d of ``grid`` (each covered by the take), into ``plain`` and ``full``: the r.m.s. of
    r = z(t + d) - (sin(theta) b_x - cos(theta) b_z) less its mean (plain), and less its least-squares fit on
    [1, cos(theta + calf), force] (full; ``force`` empty: on the first two), theta the take's pitch at t + d
    (:func:`jumpilc_core.io.mocap.clock._costs`)."""
    n = len(t_robot)
    k = 3 if len(force) else 2
    r = np.empty(n)
    c1 = np.empty(n)
    A = np.empty((k, k))
    b = np.empty(k)
    for g in range(len(grid)):
        x = t_robot + grid[g]
        th_all, z_all = np.interp(x, take_t, pitch), np.interp(x, take_t, base_z)
        mean = 0.0
        for i in range(n):
            th = th_all[i]
            r[i] = z_all[i] - (np.sin(th) * bx[i] - np.cos(th) * bz[i])
            c1[i] = np.cos(th + calf[i])
            mean += r[i]
        mean /= n
        ss = 0.0
        for i in range(n):
            ss += (r[i] - mean) ** 2
        plain[g] = np.sqrt(ss / n)
        A[:] = 0.0
        b[:] = 0.0
        for i in range(n):
            A[0, 0] += 1.0
            A[0, 1] += c1[i]
            A[1, 1] += c1[i] * c1[i]
            b[0] += r[i]
            b[1] += c1[i] * r[i]
            if k == 3:
                A[0, 2] += force[i]
                A[1, 2] += c1[i] * force[i]
                A[2, 2] += force[i] * force[i]
                b[2] += force[i] * r[i]
        for p in range(k):
            A[p, p] += 1e-12
            for q in range(p):
                A[p, q] = A[q, p]
        coef = np.linalg.solve(A, b)
        ss = 0.0
        for i in range(n):
            e = r[i] - coef[0] - coef[1] * c1[i]
            if k == 3:
                e -= coef[2] * force[i]
            ss += e * e
        full[g] = np.sqrt(max(ss / n, 0.0))
