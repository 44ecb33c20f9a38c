"""The learner's compiled kernels (numba): the small dual QP of the knot solve (:func:`nonneg_qp`).

Compiled because it is a loop of small steps (a few tens of rows, a Cholesky each), where the Python and SciPy call
overhead would be most of its time.
"""

from __future__ import annotations

import numba
import numpy as np

OK, SINGULAR, BUDGET = 0, 1, 2
""":func:`nonneg_qp`'s status: settled; the free block is not positive definite; the step budget is spent."""


RIDGE = 1e-12
"""Relative ridge on the free block's diagonal: rows that repeat others (a left and a right motor of one pair can have
the same row) stay solvable, sharing the multiplier; the rows' slack moves by about RIDGE times the multipliers."""

REFINE = 3
"""Refinement steps of each free-block solve against the block without the ridge."""

BLOW_UP = 1e12
"""A multiplier above BLOW_UP (1 + max |c|) / (the block's largest diagonal entry) means inconsistent rows: an
infeasible QP."""


@numba.njit(cache=True)
def _factor(S, idx, k, ridge, Lm):
    """Lm[:k, :k] = the Cholesky factor of S[idx, idx] + ridge I; False when that block is not positive definite."""
    for a in range(k):
        if not _append(S, idx, a, ridge, Lm):
            return False
    return True


@numba.njit(cache=True)
def _append(S, idx, a, ridge, Lm):
    """Row ``a`` of the Cholesky factor of S[idx, idx] + ridge I, rows 0..a-1 given (adding a row to the free set
    costs O(a^2), not a new factorisation); False when the grown block is not positive definite."""
    i = idx[a]
    for b in range(a):
        v = S[i, idx[b]]
        for p in range(b):
            v -= Lm[a, p] * Lm[b, p]
        Lm[a, b] = v / Lm[b, b]
    v = S[i, i] + ridge
    for p in range(a):
        v -= Lm[a, p] * Lm[a, p]
    if v <= 0.0:
        return False
    Lm[a, a] = np.sqrt(v)
    return True


@numba.njit(cache=True)
def _solve_free(S, c, idx, k, Lm, cmax, scale, z):
    """z[:k] = -(S[idx, idx])^-1 c[idx] from the ridged factor ``Lm`` and :data:`REFINE` refinement steps against the
    unridged block; False when the solution blows up (inconsistent rows)."""
    rhs = np.empty(k)
    for a in range(k):
        rhs[a] = -c[idx[a]]
    _cho_solve_into(Lm, k, rhs, z)
    # refinement against the unridged block: the rows' slack comes back to rounding (not RIDGE times the multiplier)
    r = np.empty(k)
    dz = np.empty(k)
    for _ in range(REFINE):
        for a in range(k):
            v = -c[idx[a]]
            for b in range(k):
                v -= S[idx[a], idx[b]] * z[b]
            r[a] = v
        _cho_solve_into(Lm, k, r, dz)
        for a in range(k):
            z[a] += dz[a]
    for a in range(k):
        if abs(z[a]) * scale > BLOW_UP * (1.0 + cmax):
            return False
    return True


@numba.njit(cache=True)
def _cho_solve_into(Lm, k, rhs, z):
    """z[:k] = (Lm Lm^T)^-1 rhs."""
    for a in range(k):  # forward
        v = rhs[a]
        for p in range(a):
            v -= Lm[a, p] * z[p]
        z[a] = v / Lm[a, a]
    for a in range(k - 1, -1, -1):  # backward
        v = z[a]
        for p in range(a + 1, k):
            v -= Lm[p, a] * z[p]
        z[a] = v / Lm[a, a]


@numba.njit(cache=True)
def _move(S, lam, idx, k, z, g):
    """Lawson-Hanson's step from the free multipliers lam[idx[:k]] towards the free block's solution z: all the way
    where z > 0 (True), else to the first multiplier that reaches 0 (False); the slacks g follow the change."""
    allpos = True
    for a in range(k):
        if z[a] <= 0.0:
            allpos = False
    alpha = 1.0
    if not allpos:
        for a in range(k):
            if z[a] <= 0.0:
                li = lam[idx[a]]
                alpha = min(alpha, li / (li - z[a]))
    for a in range(k):
        i = idx[a]
        d = alpha * (z[a] - lam[i])
        lam[i] = z[a] if allpos else lam[i] + d
        if d != 0.0:
            for p in range(len(g)):
                g[p] += S[p, i] * d
    return allpos


@numba.njit(cache=True)
def _drop(S, lam, free, idx, k, g):
    """The free multipliers at 0 (to rounding: 1e-14 of the largest) leave the free set, their slack contribution
    taken out of g; the number still free (idx[:k] compacted in order)."""
    big = 0.0
    for a in range(k):
        big = max(big, abs(lam[idx[a]]))
    kept = 0
    for a in range(k):
        i = idx[a]
        if lam[i] <= 1e-14 * (1.0 + big):
            if lam[i] != 0.0:
                for p in range(len(g)):
                    g[p] -= S[p, i] * lam[i]
            lam[i] = 0.0
            free[i] = False
        else:
            idx[kept] = i
            kept += 1
    return kept


@numba.njit(cache=True)
def nonneg_qp(S, c, lam, tol, budget):
    """min 1/2 l^T S l + c^T l over l >= 0 by a primal active set on the bounds (Lawson-Hanson's, for a QP), from ``lam``.

    g = S l + c is the primal rows' slack: optimal when g >= -tol where l = 0 and l > 0 solves the free block. Returns
    (l, steps, status) with status :data:`OK`, :data:`SINGULAR` (inconsistent rows) or :data:`BUDGET`.

    A step costs O(m k + k^2) (k free rows of m): g is kept up to date by the change of l, and the free block's
    Cholesky factor grows by a row when a row is freed; it is rebuilt only when rows leave the free set.
    """
    m = len(c)
    lam = lam.copy()
    free = lam > 0.0
    idx = np.empty(m, np.int64)
    z = np.empty(m)
    Lm = np.empty((m, m))
    scale, cmax = 0.0, 0.0
    for i in range(m):
        scale = max(scale, abs(S[i, i]))
        cmax = max(cmax, abs(c[i]))
    ridge = RIDGE * scale
    g = c.copy()
    k = 0
    for i in range(m):
        if free[i]:
            idx[k] = i
            k += 1
            for p in range(m):
                g[p] += S[p, i] * lam[i]
    if not _factor(S, idx, k, ridge, Lm):
        return lam, 0, SINGULAR
    steps = 0
    while True:
        j, gmin = -1, 0.0
        for i in range(m):
            if not free[i] and g[i] < -tol[i] and (j < 0 or g[i] < gmin):
                j, gmin = i, g[i]
        if j < 0:
            return lam, steps, OK
        free[j] = True
        idx[k] = j
        k += 1
        if not _append(S, idx, k - 1, ridge, Lm):
            return lam, steps, SINGULAR
        while True:
            steps += 1
            if steps > budget:
                return lam, steps, BUDGET
            if not _solve_free(S, c, idx, k, Lm, cmax, scale, z):
                return lam, steps, SINGULAR
            if _move(S, lam, idx, k, z, g):
                break
            k = _drop(S, lam, free, idx, k, g)
            if not _factor(S, idx, k, ridge, Lm):
                return lam, steps, SINGULAR


@numba.njit(cache=True)
def torque_map_kernel(q, quat, ly, l1, l2, out):
    """out[t, leg, joint, (x, z)] = the controller's map -J(q)^T R^T / 2 per unit pair force (world x, z), N*m per N.

    Row by row, the arithmetic of the array code it replaced (the rotation of
    :func:`jumpilc_core.io.trial_log.quat_to_matrix`, the leg Jacobian, the contraction over the world axes in order),
    so its results are bitwise that code's (checked when it was written); ``tests/test_ilc.py`` checks it against the
    controller's own kernel (:func:`jumpilc_core.control.feedforward_torques`).
    """
    J = np.empty((3, 3))
    R = np.empty((3, 3))
    for t in range(q.shape[0]):
        w, x, y, z = quat[t, 0], quat[t, 1], quat[t, 2], quat[t, 3]
        R[0, 0], R[0, 1], R[0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
        R[2, 0], R[2, 1], R[2, 2] = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
        for leg in range(4):
            q0, q1, q2 = q[t, 3 * leg], q[t, 3 * leg + 1], q[t, 3 * leg + 2]
            s0, c0, s1, c1 = np.sin(q0), np.cos(q0), np.sin(q1), np.cos(q1)
            s12, c12 = np.sin(q1 + q2), np.cos(q1 + q2)
            pz = -l1 * c1 - l2 * c12
            J[0, 0] = 0.0
            J[1, 0] = -s0 * ly[leg] - c0 * pz
            J[2, 0] = c0 * ly[leg] - s0 * pz
            d1x, d1z, d2x, d2z = -l1 * c1 - l2 * c12, l1 * s1 + l2 * s12, -l2 * c12, l2 * s12
            J[0, 1], J[1, 1], J[2, 1] = d1x, -s0 * d1z, c0 * d1z
            J[0, 2], J[1, 2], J[2, 2] = d2x, -s0 * d2z, c0 * d2z
            for i in range(3):
                for col, k in ((0, 0), (1, 2)):  # world x and z
                    acc = J[0, i] * R[k, 0]
                    acc = acc + J[1, i] * R[k, 1]
                    acc = acc + J[2, i] * R[k, 2]
                    out[t, leg, i, col] = -0.5 * acc


@numba.njit(cache=True)
def reach_kernel(pitch, x, z, bx, bz, footx, footz, hip_x, hip_z, limit, c_out, r_out):
    """The leg-reach rows (:func:`jumpilc_core.ilc.constraints.reach_constraints`) row by row: c = (n_x, n_z, n . d
    hip / d pitch) with n the unit hip-to-foot vector of the logged body, r = ``limit`` - |hip - foot|; the arithmetic
    of the array code it replaced, bitwise (checked when it was written)."""
    for r in range(len(pitch)):
        c0, s0 = np.cos(pitch[r]), np.sin(pitch[r])
        wx, wz = x[r] - bx[r], z[r] - bz[r]
        dbx, dbz = c0 * wx - s0 * wz, s0 * wx + c0 * wz  # the CoM in the trunk frame
        th = pitch[r] + 0.0
        c, s = np.cos(th), np.sin(th)
        ox = x[r] + 0.0 - (c * dbx + s * dbz)
        oz = z[r] + 0.0 - (-s * dbx + c * dbz)
        hx = ox + c * hip_x + s * hip_z - footx[r]
        hz = oz - s * hip_x + c * hip_z - footz[r]
        dist = np.hypot(hx, hz)
        nx, nz = hx / dist, hz / dist
        vx, vz = hip_x - dbx, hip_z - dbz
        dthx, dthz = -s * vx + c * vz, -c * vx - s * vz
        c_out[r, 0], c_out[r, 1], c_out[r, 2] = nx, nz, nx * dthx + nz * dthz
        r_out[r] = limit - dist


@numba.njit(cache=True)
def node_maps(Lend, cols, length, dt, nw, T):
    """T[j] (6, nw): the nodes' states X_j = T[j] w of the knot QP, by its node recursion X_{j+1} = X_j (positions
    += length_j dt velocities) + Lend[j][:, 6:] w_loc(j), w_loc(j) = w[cols[j]] (T[0] = 0)."""
    J = Lend.shape[0]
    T[0, :, :] = 0.0
    for j in range(J):
        h = length[j] * dt
        for i in range(3):
            for c in range(nw):
                T[j + 1, i, c] = T[j, i, c] + h * T[j, 3 + i, c]
                T[j + 1, 3 + i, c] = T[j, 3 + i, c]
        for k in range(cols.shape[1]):
            for i in range(6):
                T[j + 1, i, cols[j, k]] += Lend[j, i, 6 + k]


@numba.njit(cache=True)
def scatter_knot_blocks(cols, M, Hww, qw_loc, K, Pw, qw):
    """K[cols[j, k]] += M[j, k] (the cross terms E_j^T Hwx_j T_j), Pw[cols[j, a], cols[j, b]] += Hww[j, a, b] and
    qw[cols[j, k]] += qw_loc[j, k]: each interval's knot block back onto w."""
    J, nk = cols.shape
    for j in range(J):
        for a in range(nk):
            ca = cols[j, a]
            K[ca, :] += M[j, a, :]
            qw[ca] += qw_loc[j, a]
            for b in range(nk):
                Pw[ca, cols[j, b]] += Hww[j, a, b]
