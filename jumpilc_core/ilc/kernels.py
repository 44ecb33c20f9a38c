"""The learner's compiled kernels (numba): the small dual QP of the knot solve (:func:`nonneg_qp`).

Compiled because it is a loop of small steps (a few tens of rows, a Cholesky each), where the Python and SciPy call
overhead would be most of its time.
"""

from __future__ import annotations

import numba
import numpy as np

OK, SINGULAR, BUDGET = 0, 1, 2
""":func:`nonneg_qp`'s status: settled; the free block is not positive definite; the step budget is spent."""


@numba.njit(cache=True)
def _solve_free(S, c, idx, k, z):
    """z[:k] = -(S[idx, idx])^-1 c[idx] by Cholesky; False when the block is not positive definite."""
    Lm = np.empty((k, k))
    scale = 0.0
    for a in range(k):
        scale = max(scale, abs(S[idx[a], idx[a]]))
    for a in range(k):
        for b in range(a + 1):
            v = S[idx[a], idx[b]]
            for p in range(b):
                v -= Lm[a, p] * Lm[b, p]
            if a == b:
                if v <= 1e-13 * scale:
                    return False
                Lm[a, a] = np.sqrt(v)
            else:
                Lm[a, b] = v / Lm[b, b]
    for a in range(k):  # forward
        v = -c[idx[a]]
        for p in range(a):
            v -= Lm[a, p] * z[p]
        z[a] = v / Lm[a, a]
    for a in range(k - 1, -1, -1):  # backward
        v = z[a]
        for p in range(a + 1, k):
            v -= Lm[p, a] * z[p]
        z[a] = v / Lm[a, a]
    return True


@numba.njit(cache=True)
def nonneg_qp(S, c, lam, tol, budget):
    """min 1/2 l^T S l + c^T l over l >= 0 by a primal active set on the bounds (Lawson-Hanson's, for a QP), from ``lam``.

    g = S l + c is the primal rows' slack: optimal when g >= -tol where l = 0 and l > 0 solves the free block. Returns
    (l, steps, status) with status :data:`OK`, :data:`SINGULAR` or :data:`BUDGET`.
    """
    m = len(c)
    lam = lam.copy()
    free = lam > 0.0
    idx = np.empty(m, np.int64)
    z = np.empty(m)
    steps = 0
    while True:
        j, gmin = -1, 0.0
        for i in range(m):
            if not free[i]:
                g = c[i]
                for p in range(m):
                    g += S[i, p] * lam[p]
                if g < -tol[i] and (j < 0 or g < gmin):
                    j, gmin = i, g
        if j < 0:
            return lam, steps, OK
        free[j] = True
        while True:
            steps += 1
            if steps > budget:
                return lam, steps, BUDGET
            k = 0
            for i in range(m):
                if free[i]:
                    idx[k] = i
                    k += 1
            if not _solve_free(S, c, idx, k, z):
                return lam, steps, SINGULAR
            allpos = True
            for a in range(k):
                if z[a] <= 0.0:
                    allpos = False
            if allpos:
                for i in range(m):
                    lam[i] = 0.0
                for a in range(k):
                    lam[idx[a]] = z[a]
                break
            alpha = 1.0
            for a in range(k):
                if z[a] <= 0.0:
                    li = lam[idx[a]]
                    alpha = min(alpha, li / (li - z[a]))
            big = 0.0
            for a in range(k):
                i = idx[a]
                lam[i] = lam[i] + alpha * (z[a] - lam[i])
                big = max(big, abs(lam[i]))
            for a in range(k):
                i = idx[a]
                if lam[i] <= 1e-14 * (1.0 + big):
                    lam[i] = 0.0
                    free[i] = False
