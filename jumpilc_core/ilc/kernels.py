"""The learner's compiled kernels (numba): the knot solve's active sets (:func:`dual_active_set`,
:func:`qr_active_set`), the knot QP's condensing (:func:`node_maps`, :func:`state_cost_to_go`,
:func:`scatter_knot_blocks`), the candidate rows' maps and the joint reference's slew limit (:func:`slew_limit`).

Compiled because they are loops of small steps (a row at a time, a few tens to hundreds of rows), where the Python and
SciPy call overhead would be most of their time.
"""

from __future__ import annotations

import numba
import numpy as np

OK, INFEASIBLE, BUDGET = 0, 1, 2
"""The active-set kernels' status: settled; no step can restore the chosen row (the rows are inconsistent: an
infeasible QP, or, for :func:`dual_active_set`, rows it took for dependent); the step budget is spent."""

DEPENDENT = 1e-10
"""A row whose part outside the held rows' span (its Schur complement in the dual Gram matrix, relative to its own
diagonal entry) is below this counts as dependent on them: it enters only by a held row leaving."""


# ============================================================================================
# Goldfarb-Idnani's dual active set, twice: on the dual Gram matrix (fast) and on a QR factor (robust)
# ============================================================================================
# min 1/2 w^T P w + q^T w  s.t.  C w <= h, from the unconstrained optimum, a row at a time: the most violated row
# (its slack over its row norm) enters; the step towards it moves the held rows' multipliers, and a held row whose
# multiplier would turn negative leaves first (a partial step); a row that depends on the held ones enters only by
# such a drop (Goldfarb and Idnani, Math. Programming 27, 1983). Every iterate is the optimum of the rows held, so
# the kernels can be continued after more rows join the pool (constraint generation) and the objective only rises.


@numba.njit(cache=True)
def _partial_step(u, r, q):
    """Both kernels' partial step: the longest step t1 along the held multipliers' change -r before one of them
    reaches 0, and that held row's position (np.inf, -1: no multiplier falls)."""
    t1, kdrop = np.inf, -1
    for a in range(q):
        if r[a] > 0.0 and u[a] / r[a] < t1:
            t1, kdrop = u[a] / r[a], a
    return t1, kdrop


@numba.njit(cache=True)
def dual_active_set(S, c, tol, act, u, Lc, q, budget):
    """Goldfarb-Idnani in the multipliers' space: the pool's rows by their Gram matrix S = V^T V (V = L^-1 C^T, P = L
    L^T) and slacks at zero multipliers c = h - C w0; the rows held act[:q], their multipliers u[:q], and Lc[:q, :q]
    the lower Cholesky factor of S[act, act], all continued in place (q = 0 to start). A step costs O(q^2 + m q).

    Slack of row i: c_i + sum_a S[i, act[a]] u[a]; a row is violated below -tol[i]. The knots follow as
    w = w0 - L^-T V[:, act] u. Returns (q, steps, status) (:data:`OK`, :data:`INFEASIBLE`, :data:`BUDGET`).
    Dependence is judged from a Cholesky Schur complement, which loses accuracy as the rows held approach the
    dimension of w: :func:`qr_active_set` is the robust one.
    """
    m = len(c)
    s = c.copy()
    for a in range(q):
        j = act[a]
        for i in range(m):
            s[i] += S[i, j] * u[a]
    active = np.zeros(m, np.bool_)
    for a in range(q):
        active[act[a]] = True
    y = np.empty(m)
    r = np.empty(m)
    steps = 0
    while True:
        p, worst = -1, 0.0
        for i in range(m):
            if not active[i] and s[i] < -tol[i]:
                v = s[i] / np.sqrt(S[i, i]) if S[i, i] > 0.0 else s[i]
                if v < worst:
                    p, worst = i, v
        if p < 0:
            return q, steps, OK
        up = 0.0
        while True:
            steps += 1
            if steps > budget:
                return q, steps, BUDGET
            for a in range(q):  # y = Lc^-1 S[act, p]; r = Lc^-T y = S[act, act]^-1 S[act, p]
                v = S[act[a], p]
                for b in range(a):
                    v -= Lc[a, b] * y[b]
                y[a] = v / Lc[a, a]
            schur = S[p, p]
            for a in range(q):
                schur -= y[a] * y[a]
            for a in range(q - 1, -1, -1):
                v = y[a]
                for b in range(a + 1, q):
                    v -= Lc[b, a] * r[b]
                r[a] = v / Lc[a, a]
            t1, kdrop = _partial_step(u, r, q)
            full = schur > DEPENDENT * S[p, p]
            t2 = -s[p] / schur if full else np.inf
            if not full and kdrop < 0:
                return q, steps, INFEASIBLE
            t = min(t1, t2)
            if t > 0.0:
                for i in range(m):
                    v = S[i, p]
                    for a in range(q):
                        v -= S[i, act[a]] * r[a]
                    s[i] += t * v
                for a in range(q):
                    u[a] -= t * r[a]
                up += t
            if full and t2 <= t1:  # p enters: Lc grows by the row (y, sqrt(schur))
                for b in range(q):
                    Lc[q, b] = y[b]
                Lc[q, q] = np.sqrt(schur)
                act[q], u[q], active[p] = p, up, True
                q += 1
                break
            active[act[kdrop]] = False  # kdrop leaves: its row of Lc out, then Givens on columns back to triangular
            for a in range(kdrop, q - 1):
                act[a], u[a] = act[a + 1], u[a + 1]
                for b in range(a + 2):
                    Lc[a, b] = Lc[a + 1, b]
            q -= 1
            for a in range(kdrop, q):
                x1, x2 = Lc[a, a], Lc[a, a + 1]
                rr = np.hypot(x1, x2)
                cs, sn = x1 / rr, x2 / rr
                for i in range(a, q):
                    v1, v2 = Lc[i, a], Lc[i, a + 1]
                    Lc[i, a] = cs * v1 + sn * v2
                    Lc[i, a + 1] = -sn * v1 + cs * v2
                Lc[a, a + 1] = 0.0


@numba.njit(cache=True)
def _rotate_rows(M, i, j, c, s):
    """Rows i and j of M by the Givens rotation (c, s)."""
    for k in range(M.shape[1]):
        a, b = M[i, k], M[j, k]
        M[i, k] = c * a + s * b
        M[j, k] = -s * a + c * b


@numba.njit(cache=True)
def _givens(a, b):
    r = np.hypot(a, b)
    if r == 0.0:
        return 1.0, 0.0, 0.0
    return a / r, b / r, r


@numba.njit(cache=True)
def qr_active_set(ptr, col, val, h, tol, w, JT, R, act, u, q, budget):
    """Goldfarb-Idnani as published: the pool's rows C (CSR: ``ptr``, ``col``, ``val``) and right-hand sides h; the
    knots w, JT = J^T with J = L^-T Q (Q of the QR factor of L^-1 C[act]^T: J's first q columns span the held rows),
    R[:q, :q] upper triangular, act[:q], u[:q], continued in place (w = w0, JT = L^-1, q = 0 to start). A step costs
    O(n^2) (n = len(w)); dependence is judged from orthogonal factors, so it holds where the held rows fill the
    space of w. Returns (q, steps, status) (:data:`OK`, :data:`INFEASIBLE`, :data:`BUDGET`)."""
    m, n = len(h), len(w)
    norm = np.empty(m)
    for i in range(m):
        v = 0.0
        for e in range(ptr[i], ptr[i + 1]):
            v += val[e] * val[e]
        norm[i] = np.sqrt(v) if v > 0.0 else 1.0
    d = np.empty(n)
    z = np.empty(n)
    r = np.empty(n)
    active = np.zeros(m, np.bool_)
    for a in range(q):
        active[act[a]] = True
    steps = 0
    while True:
        p, worst, sp = -1, 0.0, 0.0
        for i in range(m):
            if active[i]:
                continue
            v = h[i]
            for e in range(ptr[i], ptr[i + 1]):
                v -= val[e] * w[col[e]]
            if v < -tol[i] and v / norm[i] < worst:
                p, worst, sp = i, v / norm[i], v
        if p < 0:
            return q, steps, OK
        up = 0.0
        while True:
            steps += 1
            if steps > budget:
                return q, steps, BUDGET
            dd, d2 = 0.0, 0.0
            for k in range(n):  # d = J^T n+ with the row's inward normal n+ = -C[p]
                v = 0.0
                for e in range(ptr[p], ptr[p + 1]):
                    v -= JT[k, col[e]] * val[e]
                d[k] = v
                dd += v * v
                if k >= q:
                    d2 += v * v
            for i in range(n):
                z[i] = 0.0
            for k in range(q, n):  # the primal step z = J[:, q:] d[q:]
                dk = d[k]
                for i in range(n):
                    z[i] += dk * JT[k, i]
            for a in range(q - 1, -1, -1):  # the multipliers' step R r = d[:q]
                v = d[a]
                for b in range(a + 1, q):
                    v -= R[a, b] * r[b]
                r[a] = v / R[a, a]
            t1, kdrop = _partial_step(u, r, q)
            full = d2 > DEPENDENT * dd
            t2 = -sp / d2 if full else np.inf
            if not full and kdrop < 0:
                return q, steps, INFEASIBLE
            t = min(t1, t2)
            if full:
                for i in range(n):
                    w[i] += t * z[i]
                sp += t * d2
            for a in range(q):
                u[a] -= t * r[a]
            up += t
            if full and t2 <= t1:  # p enters: rotate d[q:] onto d[q], R grows by the column d[:q + 1]
                for k in range(n - 1, q, -1):
                    if d[k] != 0.0:
                        c, sn, rr = _givens(d[k - 1], d[k])
                        d[k - 1], d[k] = rr, 0.0
                        _rotate_rows(JT, k - 1, k, c, sn)
                for a in range(q + 1):
                    R[a, q] = d[a]
                act[q], u[q], active[p] = p, up, True
                q += 1
                break
            active[act[kdrop]] = False  # kdrop leaves: its column of R out, Givens on rows back to triangular
            for a in range(kdrop, q - 1):
                act[a], u[a] = act[a + 1], u[a + 1]
                for b in range(a + 2):
                    R[b, a] = R[b, a + 1]
            q -= 1
            for a in range(kdrop, q):
                c, sn, rr = _givens(R[a, a], R[a + 1, a])
                R[a, a], R[a + 1, a] = rr, 0.0
                for b in range(a + 1, q):
                    x1, x2 = R[a, b], R[a + 1, b]
                    R[a, b] = c * x1 + sn * x2
                    R[a + 1, b] = -sn * x1 + c * x2
                _rotate_rows(JT, a, a + 1, c, sn)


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


@numba.njit(cache=True)
def state_cost_to_go(Hxx, Hf, Lend, length, dt, BSA, BSB):
    """The nodes' state cost carried onto the knots by its cost to go, without the dense product T^T Hxx T.

    With the node recursion of :func:`node_maps`, X_{j+1} = A_j X_j + B_j w_loc(j) (A_j = [[I, h_j I], [0, I]],
    h_j = length_j dt, B_j = Lend[j][:, 6:]) and X_0 = 0, the state cost sum_j X_j^T Hxx[j] X_j + X_J^T Hf X_J equals
    sum_j (2 w_loc(j)^T B_j^T S_{j+1} A_j X_j + w_loc(j)^T B_j^T S_{j+1} B_j w_loc(j)), S_J = Hf,
    S_j = Hxx[j] + A_j^T S_{j+1} A_j (telescoping X_{j+1}^T S_{j+1} X_{j+1} - X_j^T S_j X_j). Writes
    BSA[j] = B_j^T S_{j+1} A_j (8, 6) and BSB[j] = B_j^T S_{j+1} B_j (8, 8): the same form as the intervals' own
    knot-state and knot-knot blocks (:func:`scatter_knot_blocks`).
    """
    J = Lend.shape[0]
    nk = Lend.shape[2] - 6
    S = Hf.copy()
    SA = np.empty((6, 6))
    for j in range(J - 1, -1, -1):
        h = length[j] * dt
        # S A_j: columns 0..2 as S's, columns 3..5 += h times columns 0..2
        for r in range(6):
            for c in range(3):
                SA[r, c] = S[r, c]
                SA[r, 3 + c] = S[r, 3 + c] + h * S[r, c]
        for a in range(nk):
            for c in range(6):
                acc = 0.0
                for r in range(6):
                    acc += Lend[j, r, 6 + a] * SA[r, c]
                BSA[j, a, c] = acc
            for b in range(nk):
                acc = 0.0
                for r in range(6):
                    sb = 0.0
                    for c in range(6):
                        sb += S[r, c] * Lend[j, c, 6 + b]
                    acc += Lend[j, r, 6 + a] * sb
                BSB[j, a, b] = acc
        # S_j = Hxx[j] + A_j^T (S A_j): rows 3..5 of A^T S A += h times rows 0..2
        for r in range(3):
            for c in range(6):
                S[r, c] = SA[r, c] + Hxx[j, r, c]
                S[3 + r, c] = SA[3 + r, c] + h * SA[r, c] + Hxx[j, 3 + r, c]


# ============================================================================================
# The joint reference's slew limit (update.within_joint_range)
# ============================================================================================
@numba.njit(cache=True)
def slew_limit(q, cap, out):
    """``out`` (M, J): ``q`` with each step from sample i-1 to i at most ``cap[i-1]`` in size, from the first sample on
    (a loop over samples: each depends on the one before)."""
    for j in range(q.shape[1]):
        out[0, j] = q[0, j]
    for i in range(1, q.shape[0]):
        for j in range(q.shape[1]):
            lo, hi = out[i - 1, j] - cap[i - 1, j], out[i - 1, j] + cap[i - 1, j]
            out[i, j] = min(max(q[i, j], lo), hi)
