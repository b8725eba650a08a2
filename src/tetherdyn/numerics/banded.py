"""Band matrices: the half-width of the model's coupling and a banded LU (numba).

:func:`band_lu_factor` / :func:`band_lu_solve` -- Gaussian elimination with partial pivoting
of a band matrix (real or complex), O(n bw^2), no allocation; the native Radau IIA
(:mod:`tetherdyn.numerics.radau`) factorises its shifted systems with them.
"""
from __future__ import annotations

import numpy as np
from numba import njit


def band_half_width(dof: np.ndarray, reach: int) -> int:
    """Largest |index difference| of two coupled free coordinates (the band half-width):
    nodes i and j couple when |i - j| <= ``reach``; ``dof`` is the model's (n_nodes, 3)
    index map (-1 = driven)."""
    n_nodes = dof.shape[0]
    bw = 0
    for i in range(n_nodes):
        mine = dof[i][dof[i] >= 0]
        if mine.size == 0:
            continue
        for j in range(max(0, i - reach), min(n_nodes, i + reach + 1)):
            theirs = dof[j][dof[j] >= 0]
            if theirs.size:
                bw = max(bw, int(np.max(np.abs(mine[:, None] - theirs[None, :]))))
    return bw


@njit(cache=True)
def band_lu_factor(ab, kl, ku, piv):
    """LU factorisation with partial pivoting of a band matrix, in place.

    Row-wise storage ``ab[i, j - i + kl]`` for columns ``j`` in ``i - kl .. i + ku + kl``
    (the last ``kl`` diagonals hold the fill-in from row interchanges; give them as zero),
    ``ab.shape = (n, 2 kl + ku + 1)``. Multipliers stay in the lower part, interchanges
    in ``piv`` (as LAPACK's gbtrf). Returns 0, or k + 1 if the pivot of column k is zero.
    """
    n = ab.shape[0]
    width = ku + kl
    for k in range(n):
        p = k
        amax = abs(ab[k, kl])
        last = min(n - 1, k + kl)
        for i in range(k + 1, last + 1):
            val = abs(ab[i, k - i + kl])
            if val > amax:
                amax = val
                p = i
        piv[k] = p
        if amax == 0.0:
            return k + 1
        right = min(n - 1, k + width)
        if p != k:
            for j in range(k, right + 1):
                tmp = ab[k, j - k + kl]
                ab[k, j - k + kl] = ab[p, j - p + kl]
                ab[p, j - p + kl] = tmp
        pivot = ab[k, kl]
        for i in range(k + 1, last + 1):
            lik = ab[i, k - i + kl] / pivot
            ab[i, k - i + kl] = lik
            if lik != 0.0:
                for j in range(k + 1, right + 1):
                    ab[i, j - i + kl] -= lik * ab[k, j - k + kl]
    return 0


@njit(cache=True)
def band_lu_solve(ab, kl, ku, piv, b):
    """Solve A x = b in place (``b`` becomes x) with the factors of :func:`band_lu_factor`."""
    n = ab.shape[0]
    width = ku + kl
    for k in range(n):
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
        bk = b[k]
        if bk != 0.0:
            for i in range(k + 1, min(n - 1, k + kl) + 1):
                b[i] -= ab[i, k - i + kl] * bk
    for k in range(n - 1, -1, -1):
        acc = b[k]
        for j in range(k + 1, min(n - 1, k + width) + 1):
            acc -= ab[k, j - k + kl] * b[j]
        b[k] = acc / ab[k, kl]
