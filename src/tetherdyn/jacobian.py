"""Jacobians: coloured finite differences (sparse, any function) and the banded
Jacobian and banded LU that the native implicit integrator uses.

:class:`SparseDifferentiator`: columns that share no row are perturbed together
(greedy colouring), so a banded tether Jacobian costs a few dozen function
evaluations whatever N is. The step for variable i is ``rel_step * max(|x_i|, scale_i)``:
one absolute step for positions of order 10^4 m and velocities of order 1 m/s would be
badly scaled (code-anchors §2).

Numba kernels (docs/performance.md):

* :func:`force_blocks` -- dF/dq and dF/dq' of the extensible model's node forces,
  assembled from the derivative blocks that sit beside each force kernel in
  :mod:`tetherdyn.physics` (also the closed-form tangent matrices' source);
* :func:`acceleration_jacobian_analytic` -- those blocks through the node mass matrices:
  d(acceleration)/dq and d(acceleration)/dq' (the native integrator's Jacobian), stored as
  bands ``B[i, j - i + bw]``;
* :func:`acceleration_jacobian` -- the same blocks by forward differences of
  :func:`tetherdyn.model.evaluate`, with the nodes coloured by their index modulo 2 r + 1
  (r = 1 without bending, 2 with it): node i only reaches nodes i - r .. i + r, so
  3 (2 r + 1) + 9 evaluations give both blocks at any N (a cross-check, 3-4x dearer);
* :func:`band_lu_factor` / :func:`band_lu_solve` -- Gaussian elimination with partial
  pivoting of a band matrix (real or complex), O(n bw^2), no allocation.
"""
from __future__ import annotations

from typing import Callable, NamedTuple

import numpy as np
import scipy.sparse as sp
from numba import njit

from .environment.atmosphere import air_density
from .model import evaluate
from .physics.balloon import balloon_added_mass, balloon_blocks
from .physics.base import ship_hydrodynamic_blocks
from .physics.mass import inverse_entries, node_mass_inverse, node_terms
from .physics.ship import dp_blocks, ship_mass_entries
from .physics.tether import axial_blocks, bending_blocks, distributed_load_blocks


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


# --------------------------------------------------------------------------- banded (numba)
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
def acceleration_jacobian(t, y, f0, args, dof, reach, bw, pos_scale, vel_scale, ytmp, ftmp,
                          jac_q, jac_v):
    """Banded d(acceleration)/dq (``jac_q``) and d(acceleration)/dq' (``jac_v``) at (t, y).

    ``f0`` is dy/dt at (t, y); ``args`` the model's kernel record
    (:meth:`tetherdyn.model.TetherModel.kernel_args`); ``bw`` the band half-width. Forward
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


@njit(cache=True, inline="always")
def _add_block(blk, i, o, sign, g):
    for a in range(3):
        for b in range(3):
            blk[i, o, a, b] += sign * g[a, b]


@njit(cache=True)
def force_blocks(t, y, args, reach, work):
    """dF/dq and dF/dq' of the net node forces at (t, y), as node blocks, by assembling
    the derivative blocks of :mod:`tetherdyn.physics` (no derivative is written here).

    ``work`` = :func:`analytic_jacobian_work`; on return ``blk_q[i, o]`` (3x3) is
    dF_i / dr_{i+o-reach}, ``blk_v[i, o]`` dF_i / dv_{i+o-1}, ``load_du[j]`` dF_j/du of
    element j's distributed load and ``balloon_du`` that of the balloon's drag (for wind
    inputs). The work arrays of ``args`` describe (t, y) afterwards.
    """
    blk_q, blk_v, load_du, balloon_du = work.blk_q, work.blk_v, work.load_du, work.balloon_du
    dz, g, hh, hess = work.dz, work.g, work.hh, work.hess
    evaluate(t, y, args, work.ftmp)  # the work arrays now describe (t, y)
    tether, air, w = args.tether, args.air, args.work
    r, v, length, unit = w.r, w.v, w.length, w.unit
    n_nodes = r.shape[0]
    n_el = n_nodes - 1
    blk_q[:, :, :, :] = 0.0
    blk_v[:, :, :, :] = 0.0
    R = reach
    # axial spring-dashpot, element j between nodes j and j + 1: f = T e on node j
    for j in range(n_el):
        if axial_blocks(j, v, length, unit, tether, w.tension, g, hh):
            _add_block(blk_q, j, R + 1, 1.0, g)
            _add_block(blk_q, j, R, -1.0, g)
            _add_block(blk_q, j + 1, R, -1.0, g)
            _add_block(blk_q, j + 1, R - 1, 1.0, g)
            _add_block(blk_v, j, 2, 1.0, hh)
            _add_block(blk_v, j, 1, -1.0, hh)
            _add_block(blk_v, j + 1, 1, -1.0, hh)
            _add_block(blk_v, j + 1, 0, 1.0, hh)
    # bending springs: f = -dU/dr with U's Hessian over the link vectors d_a, d_b
    if R >= 2:
        for i in range(1, n_nodes - 1):
            if not bending_blocks(i, length, unit, tether.kb, hess):
                continue
            for a in range(3):
                for b in range(3):
                    uaa, uab, ubb = hess[0, a, b], hess[1, a, b], hess[2, a, b]
                    uba = hess[1, b, a]
                    blk_q[i - 1, R, a, b] -= uaa
                    blk_q[i - 1, R + 1, a, b] -= uab - uaa
                    blk_q[i - 1, R + 2, a, b] += uab
                    blk_q[i, R - 1, a, b] -= uba - uaa
                    blk_q[i, R, a, b] -= uaa - uab - uba + ubb
                    blk_q[i, R + 1, a, b] -= uab - ubb
                    blk_q[i + 1, R - 2, a, b] += uba
                    blk_q[i + 1, R - 1, a, b] -= uba - ubb
                    blk_q[i + 1, R, a, b] -= ubb
    # distributed loads, half of each element's load F_j to each end node
    for j in range(n_el):
        du = load_du[j]
        distributed_load_blocks(t, j, r, v, unit, length, tether, air, w.wind, du, g, dz)
        for node in range(j, j + 2):
            o_hi = j + 1 - node + R
            o_lo = j - node + R
            for a in range(3):
                for b in range(3):
                    blk_q[node, o_hi, a, b] += 0.5 * g[a, b]
                    blk_q[node, o_lo, a, b] -= 0.5 * g[a, b]
                    blk_v[node, j + 2 - node, a, b] -= 0.25 * du[a, b]
                    blk_v[node, j + 1 - node, a, b] -= 0.25 * du[a, b]
                blk_q[node, o_hi, a, 2] += 0.25 * dz[a]  # the midpoint altitude moves
                blk_q[node, o_lo, a, 2] += 0.25 * dz[a]  # with both end nodes
    # balloon at the top node
    top = n_nodes - 1
    if args.has_balloon:
        balloon_blocks(t, r[top], v[top], args.balloon, air, w.balloon_wind, w.dwdt, balloon_du,
                       dz)
        for a in range(3):
            for b in range(3):
                blk_v[top, 1, a, b] -= balloon_du[a, b]
            blk_q[top, R, a, 2] += dz[a]
    # ship: water resistance on node 0
    if args.is_ship:
        ship_hydrodynamic_blocks(v[0, 0], v[0, 1], args.ship, hh)
        _add_block(blk_v, 0, 1, 1.0, hh)
        if args.ship.dp:  # the DP loop's thrust (physics/ship.py)
            dp_blocks(t, r[0, 0], r[0, 1], v[0, 0], v[0, 1], args.ship, args.reference,
                      args.thrust, g, hh)
            _add_block(blk_q, 0, R, 1.0, g)
            _add_block(blk_v, 0, 1, 1.0, hh)


@njit(cache=True)
def acceleration_jacobian_analytic(t, y, args, dof, reach, bw, work):
    """Banded d(acceleration)/dq and d(acceleration)/dq' at (t, y): M_i^-1 times the force
    blocks of :func:`force_blocks`, stored as bands ``B[i, j - i + bw]``.

    The node mass matrices are taken at (t, y): the term (dM/dq) a of the added masses is
    left out (it is below 1e-3 of the stiffness on every case here; the Jacobian only
    steers Newton's iteration). ``work`` = :func:`analytic_jacobian_work`. Writes
    ``jac_q, jac_v`` (the last two arrays of ``work``); returns the number of
    right-hand-side evaluations (1).
    """
    force_blocks(t, y, args, reach, work)
    blk_q, blk_v, minv, jac_q, jac_v = work.blk_q, work.blk_v, work.minv, work.jac_q, work.jac_v
    w = args.work
    r, unit, added, node_mass = w.r, w.unit, w.added, args.nodes.mass
    n_nodes = r.shape[0]
    top = n_nodes - 1
    balloon_added = 0.0
    if args.has_balloon:
        balloon_added = balloon_added_mass(air_density(r[top, 2], args.air.atm), args.balloon)
    for i in range(n_nodes):
        i0, i1, i2 = dof[i, 0], dof[i, 1], dof[i, 2]
        if i0 < 0 and i1 < 0 and i2 < 0:
            continue
        m, extra, lo, e0, e1, e2, hi, h0, h1, h2 = node_terms(i, node_mass, added, unit,
                                                              balloon_added)
        if args.is_ship and i == 0:
            m00, m01, m02, m11, m12, m22 = ship_mass_entries(m, extra, lo, e0, e1, e2, hi, h0, h1,
                                                             h2, i0 >= 0, i1 >= 0, i2 >= 0,
                                                             args.ship)
            inverse_entries(m00, m01, m02, m11, m12, m22, i0 >= 0, i1 >= 0, i2 >= 0, minv)
        else:
            node_mass_inverse(m, extra, lo, e0, e1, e2, hi, h0, h1, h2, i0 >= 0, i1 >= 0,
                              i2 >= 0, minv)
        for which in range(2):
            half = reach if which == 0 else 1
            blk = blk_q if which == 0 else blk_v
            jac = jac_q if which == 0 else jac_v
            for o in range(2 * half + 1):
                jn = i + o - half
                if jn < 0 or jn >= n_nodes:
                    continue
                for b in range(3):
                    col = dof[jn, b]
                    if col < 0:
                        continue
                    f0 = blk[i, o, 0, b]
                    f1 = blk[i, o, 1, b]
                    f2 = blk[i, o, 2, b]
                    for a in range(3):
                        row = dof[i, a]
                        if row >= 0:
                            jac[row, col - row + bw] = minv[a, 0] * f0 + minv[a, 1] * f1 + minv[a, 2] * f2
    return 1


class JacobianWork(NamedTuple):
    """Work arrays of :func:`force_blocks` and :func:`acceleration_jacobian_analytic`."""

    blk_q: np.ndarray  # (n_nodes, 2 reach + 1, 3, 3) dF_i / dr_(i+o-reach) [N/m]
    blk_v: np.ndarray  # (n_nodes, 3, 3, 3) dF_i / dv_(i+o-1) [N s/m]
    load_du: np.ndarray  # (n_el, 3, 3) dF_j / du of each element's distributed load [N s/m]
    balloon_du: np.ndarray  # (3, 3) dF / du of the balloon's drag [N s/m]
    dz: np.ndarray  # (3,) scratch
    g: np.ndarray  # (3, 3) scratch
    hh: np.ndarray  # (3, 3) scratch
    hess: np.ndarray  # (3, 3, 3) scratch (bending Hessian)
    ftmp: np.ndarray  # (2 n_dof,) the right-hand side at (t, y)
    minv: np.ndarray  # (3, 3) a node's inverse mass matrix
    jac_q: np.ndarray  # (n_dof, 2 bw + 1) band of d(acceleration)/dq [1/s^2]
    jac_v: np.ndarray  # (n_dof, 2 bw + 1) band of d(acceleration)/dq' [1/s]


def analytic_jacobian_work(n_nodes: int, n_dof: int, reach: int, bw: int) -> JacobianWork:
    """Work arrays of :func:`force_blocks` and :func:`acceleration_jacobian_analytic`
    (``bw`` the band half-width; the last two are the bands d(acceleration)/dq and
    d(acceleration)/dq', shape (n_dof, 2 bw + 1))."""
    return JacobianWork(
        blk_q=np.zeros((n_nodes, 2 * reach + 1, 3, 3)), blk_v=np.zeros((n_nodes, 3, 3, 3)),
        load_du=np.zeros((n_nodes - 1, 3, 3)), balloon_du=np.zeros((3, 3)), dz=np.zeros(3),
        g=np.zeros((3, 3)), hh=np.zeros((3, 3)), hess=np.zeros((3, 3, 3)),
        ftmp=np.zeros(2 * n_dof), minv=np.zeros((3, 3)), jac_q=np.zeros((n_dof, 2 * bw + 1)),
        jac_v=np.zeros((n_dof, 2 * bw + 1)))
