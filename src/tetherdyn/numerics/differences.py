"""Jacobians by coloured finite differences.

:class:`SparseDifferentiator`: columns that share no row are perturbed together (greedy
colouring), so a banded tether Jacobian costs a few dozen function evaluations whatever N
is. The step for variable i is ``rel_step * max(|x_i|, scale_i)``: one absolute step for
positions of order 10^4 m and velocities of order 1 m/s would be badly scaled.

:func:`acceleration_jacobian` -- the banded blocks d(acceleration)/dq, d(acceleration)/dq'
of the extensible model by forward differences of :func:`tetherdyn.model.extensible.evaluate`,
with the nodes coloured by their index modulo 2 r + 1 (r = 1 without bending, 2 with it):
node i only reaches nodes i - r .. i + r, so 3 (2 r + 1) + 9 evaluations give both blocks at
any N (the cross-check of the analytic :mod:`tetherdyn.numerics.jacobian`, 3-4x dearer).
"""
from __future__ import annotations

from typing import Callable

import numpy as np
import scipy.sparse as sp
from numba import njit

from tetherdyn.model.extensible import evaluate


def colour_columns(pattern: sp.spmatrix) -> np.ndarray:
    """Greedy colouring: columns with disjoint row sets get the same colour."""
    csc = sp.csc_matrix(pattern)
    n_rows, n_cols = csc.shape
    colours = np.full(n_cols, -1, dtype=np.int64)
    row_used: list[set[int]] = []
    for col in range(n_cols):
        rows = set(csc.indices[csc.indptr[col]:csc.indptr[col + 1]].tolist())
        for colour, used in enumerate(row_used):
            if not (used & rows):
                colours[col] = colour
                used |= rows
                break
        else:
            colours[col] = len(row_used)
            row_used.append(set(rows))
    return colours


class SparseDifferentiator:
    """Central-difference Jacobian of ``fun`` on a fixed sparsity pattern."""

    def __init__(self, pattern: sp.spmatrix, scale: np.ndarray, rel_step: float = 1e-6):
        self.pattern = sp.csc_matrix(pattern, dtype=float)
        self.colours = colour_columns(self.pattern)
        self.scale = np.asarray(scale, float)
        self.rel_step = rel_step
        coo = self.pattern.tocoo()
        self._rows, self._cols = coo.row, coo.col
        # per colour: its columns and the pattern entries they own (computed once)
        self._groups = []
        for colour in range(self.n_groups):
            cols = np.nonzero(self.colours == colour)[0]
            sel = np.nonzero(self.colours[self._cols] == colour)[0]
            self._groups.append((cols, sel, self._rows[sel], self._cols[sel]))

    @property
    def n_groups(self) -> int:
        return int(self.colours.max()) + 1 if self.colours.size else 0

    def __call__(self, fun: Callable[[np.ndarray], np.ndarray], x: np.ndarray) -> sp.csc_matrix:
        h = self.rel_step * np.maximum(np.abs(x), self.scale)
        values = np.zeros(self._rows.size)
        step = np.zeros_like(x)
        for cols, sel, rows, owners in self._groups:
            step[cols] = h[cols]
            diff = fun(x + step) - fun(x - step)
            step[cols] = 0.0
            values[sel] = diff[rows] / (2.0 * h[owners])
        return sp.csc_matrix((values, (self._rows, self._cols)), shape=self.pattern.shape)


@njit(cache=True)
def acceleration_jacobian(t, y, f0, args, dof, reach, bw, pos_scale, vel_scale, ytmp, ftmp,
                          jac_q, jac_v):
    """Banded d(acceleration)/dq (``jac_q``) and d(acceleration)/dq' (``jac_v``) at (t, y).

    ``f0`` is dy/dt at (t, y); ``args`` the model's kernel record
    (:meth:`tetherdyn.model.extensible.TetherModel.kernel_args`); ``bw`` the band half-width. Forward
    differences with the step
    ``sqrt(eps) * max(scale, 8 eps |x| / sqrt(eps))`` per coordinate (the element length for
    positions: absolute coordinates of 10^4 m would give steps far above the elastic
    stretch of a stiff element). Returns the number of right-hand-side evaluations.
    """
    n = y.shape[0] // 2
    n_nodes = dof.shape[0]
    root_eps = 1.4901161193847656e-08
    jac_q[:, :] = 0.0
    jac_v[:, :] = 0.0
    for a in range(y.shape[0]):
        ytmp[a] = y[a]
    evaluations = 0
    for which in range(2):
        r = reach if which == 0 else 1
        ncol = 2 * r + 1
        offset = which * n
        scale = pos_scale if which == 0 else vel_scale
        for axis in range(3):
            for colour in range(ncol):
                moved = False
                for i in range(colour, n_nodes, ncol):
                    d = dof[i, axis]
                    if d >= 0:
                        x = y[offset + d]
                        h = root_eps * max(scale, abs(x) * 1.1920928955078125e-07)
                        ytmp[offset + d] = x + h
                        moved = True
                if not moved:
                    continue
                evaluate(t, ytmp, args, ftmp)
                evaluations += 1
                for i in range(colour, n_nodes, ncol):
                    d = dof[i, axis]
                    if d < 0:
                        continue
                    h = ytmp[offset + d] - y[offset + d]  # the step actually taken
                    ytmp[offset + d] = y[offset + d]
                    for jn in range(max(0, i - r), min(n_nodes, i + r + 1)):
                        for b in range(3):
                            row = dof[jn, b]
                            if row < 0:
                                continue
                            val = (ftmp[n + row] - f0[n + row]) / h
                            if which == 0:
                                jac_q[row, d - row + bw] = val
                            else:
                                jac_v[row, d - row + bw] = val
    return evaluations
