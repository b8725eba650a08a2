"""The extensible model's analytic Jacobian (numba kernels, docs/performance.md).

* :func:`force_blocks` -- dF/dq and dF/dq' of the extensible model's node forces,
  assembled from the derivative blocks that sit beside each force kernel in
  :mod:`tetherdyn.physics` (also the closed-form tangent matrices' source);
* :func:`acceleration_jacobian_analytic` -- those blocks through the node mass matrices:
  d(acceleration)/dq and d(acceleration)/dq' (the native integrator's Jacobian), stored as
  bands ``B[i, j - i + bw]``.

The same bands by finite differences: :mod:`tetherdyn.numerics.differences`; their half-width
and LU: :mod:`tetherdyn.numerics.banded`.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from tetherdyn.environment.atmosphere import air_density
from tetherdyn.model.extensible import evaluate
from tetherdyn.physics.balloon import balloon_added_mass, balloon_blocks
from tetherdyn.physics.base import ship_hydrodynamic_blocks
from tetherdyn.physics.mass import inverse_entries, node_mass_inverse, node_terms
from tetherdyn.physics.ship import dp_blocks, ship_mass_entries
from tetherdyn.physics.tether import axial_blocks, bending_blocks, distributed_load_blocks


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
    axial_dq, axial_dv, hess = work.axial_dq, work.axial_dv, work.hess
    load_dr, load_dz, dz, g, hh = work.load_dr, work.load_dz, work.dz, work.g, work.hh
    evaluate(t, y, args, work.ftmp)  # the work arrays now describe (t, y)
    tether, air, w = args.tether, args.air, args.work
    r, v, length, unit = w.r, w.v, w.length, w.unit
    n_nodes = r.shape[0]
    n_el = n_nodes - 1
    blk_q.reshape(-1)[:] = 0.0  # flat: the 4-D slice assignment costs ten times as much
    blk_v.reshape(-1)[:] = 0.0
    R = reach
    # axial spring-dashpot, element j between nodes j and j + 1: f = T e on node j
    axial_blocks(v, length, unit, tether, w.tension, axial_dq, axial_dv)
    for j in range(n_el):
        for a in range(3):
            for b in range(3):
                gq, gv = axial_dq[j, a, b], axial_dv[j, a, b]
                blk_q[j, R + 1, a, b] += gq
                blk_q[j, R, a, b] -= gq
                blk_q[j + 1, R, a, b] -= gq
                blk_q[j + 1, R - 1, a, b] += gq
                blk_v[j, 2, a, b] += gv
                blk_v[j, 1, a, b] -= gv
                blk_v[j + 1, 1, a, b] -= gv
                blk_v[j + 1, 0, a, b] += gv
    # bending springs: f = -dU/dr with U's Hessian over the link vectors d_a, d_b
    if R >= 2:
        bending_blocks(length, unit, tether.kb, hess)
        for i in range(1, n_nodes - 1):
            for a in range(3):
                for b in range(3):
                    uaa, uab, ubb = hess[i, 0, a, b], hess[i, 1, a, b], hess[i, 2, a, b]
                    uba = hess[i, 1, b, a]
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
    distributed_load_blocks(t, r, v, unit, length, tether, air, w.wind, load_du, load_dr, load_dz)
    for j in range(n_el):
        for node in range(j, j + 2):
            o_hi = j + 1 - node + R
            o_lo = j - node + R
            for a in range(3):
                for b in range(3):
                    blk_q[node, o_hi, a, b] += 0.5 * load_dr[j, a, b]
                    blk_q[node, o_lo, a, b] -= 0.5 * load_dr[j, a, b]
                    blk_v[node, j + 2 - node, a, b] -= 0.25 * load_du[j, a, b]
                    blk_v[node, j + 1 - node, a, b] -= 0.25 * load_du[j, a, b]
                blk_q[node, o_hi, a, 2] += 0.25 * load_dz[j, a]  # the midpoint altitude moves
                blk_q[node, o_lo, a, 2] += 0.25 * load_dz[j, a]  # with both end nodes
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
        _band_rows(i, reach, blk_q, minv, dof, bw, jac_q)
        _band_rows(i, 1, blk_v, minv, dof, bw, jac_v)
    return 1


@njit(cache=True, inline="always")
def _band_rows(i, half, blk, minv, dof, bw, jac):
    """Node i's rows of a band ``jac``: ``minv`` (node i's M^-1) times its force blocks
    ``blk[i, o]`` (o = 0 .. 2 half, on node i + o - half)."""
    n_nodes = dof.shape[0]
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


class JacobianWork(NamedTuple):
    """Work arrays of :func:`force_blocks` and :func:`acceleration_jacobian_analytic`."""

    blk_q: np.ndarray  # (n_nodes, 2 reach + 1, 3, 3) dF_i / dr_(i+o-reach) [N/m]
    blk_v: np.ndarray  # (n_nodes, 3, 3, 3) dF_i / dv_(i+o-1) [N s/m]
    load_du: np.ndarray  # (n_el, 3, 3) dF_j / du of each element's distributed load [N s/m]
    load_dr: np.ndarray  # (n_el, 3, 3) dF_j / dr_(j+1) of it through the element's direction [N/m]
    load_dz: np.ndarray  # (n_el, 3) dF_j / dz of it at the midpoint altitude [N/m]
    balloon_du: np.ndarray  # (3, 3) dF / du of the balloon's drag [N s/m]
    dz: np.ndarray  # (3,) scratch
    g: np.ndarray  # (3, 3) scratch
    hh: np.ndarray  # (3, 3) scratch
    axial_dq: np.ndarray  # (n_el, 3, 3) dF / dr_(j+1) of each element's axial pull [N/m]
    axial_dv: np.ndarray  # (n_el, 3, 3) dF / dv_(j+1) of it [N s/m]
    hess: np.ndarray  # (n_nodes, 3, 3, 3) each node's bending Hessian [N/m]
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
        load_du=np.zeros((n_nodes - 1, 3, 3)), load_dr=np.zeros((n_nodes - 1, 3, 3)),
        load_dz=np.zeros((n_nodes - 1, 3)), balloon_du=np.zeros((3, 3)), dz=np.zeros(3),
        g=np.zeros((3, 3)), hh=np.zeros((3, 3)), axial_dq=np.zeros((n_nodes - 1, 3, 3)),
        axial_dv=np.zeros((n_nodes - 1, 3, 3)), hess=np.zeros((n_nodes, 3, 3, 3)),
        ftmp=np.zeros(2 * n_dof), minv=np.zeros((3, 3)), jac_q=np.zeros((n_dof, 2 * bw + 1)),
        jac_v=np.zeros((n_dof, 2 * bw + 1)))
