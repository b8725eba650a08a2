"""Link tensions of the inextensible chain: constraint forces as Lagrange multipliers.

In the numbering of docs/chain-model.md (element j = 1..N joins nodes j-1 and j, d_j = r_j - r_{j-1},
e_j = d_j / |d_j|; the arrays are 0-based, ``tension[j-1]`` is T_j): link j keeps its
length l_j through C_j = (|d_j|^2 - l_j^2)/2 = 0, and its tension T_j pulls node j-1
by +T_j e_j and node j by -T_j e_j. With W_i the inverse mass matrix of node i on its
free axes (zero on driven axes) and a*_i the node's acceleration without the links
(free axes) or its driven acceleration, the node accelerations are

    a_i = a*_i + W_i (T_{i+1} e_{i+1} - T_i e_i).

Baumgarte stabilisation replaces C'' = 0 by C'' + 2 w C' + w^2 C = 0 (critically
damped, w [rad/s]), i.e. e_j.(a_j - a_{j-1}) = b_j with

    b_j = -(|dv_j|^2 + 2 w d_j.dv_j + w^2 (|d_j|^2 - l_j^2)/2) / |d_j|,

dv_j = v_j - v_{j-1}. Inserting a_i gives one symmetric positive definite
tridiagonal system A T = rhs for the N tensions (docs/chain-model.md):

    A_jj = e_j.(W_{j-1} + W_j) e_j,   A_j,j+1 = -e_j.W_j e_{j+1},
    rhs_j = e_j.(a*_j - a*_{j-1}) - b_j,

solved in O(N) by the Thomas algorithm. Kernels are numba-compiled and allocate
nothing.
"""
from __future__ import annotations

import math

from numba import njit

from tetherdyn.environment.atmosphere import air_density
from tetherdyn.physics.balloon import balloon_added_mass
from tetherdyn.physics.base import MOTION_HARMONIC
from tetherdyn.physics.mass import node_acceleration, node_terms


@njit(cache=True)
def base_acceleration(t, motion, out):
    """Acceleration [m/s^2] of a kinematically driven base at time t [s].

    The second derivative of the motion of :func:`base.base_motion_xyz`: for the
    harmonic kind -a w^2 sin(w (t - start) + phase) with w = 2 pi / period
    (t >= start); zero for a base at rest and between the rows of a table (its
    velocity jumps at the rows are taken up by the stabilisation).
    """
    for a in range(3):
        out[a] = 0.0
    if int(motion[0]) == MOTION_HARMONIC:
        tau = t - motion[9]
        if tau >= 0.0:
            omega = 2.0 * math.pi / motion[7]
            s = -omega * omega * math.sin(omega * tau + motion[8])
            for a in range(3):
                out[a] = motion[4 + a] * s


@njit(cache=True)
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def node_mobilities(dof, node_mass, added, has_balloon, balloon_props, atm, r, unit, mob_lo, mob_hi):
    """W_i e_i into ``mob_lo[i]`` and W_i e_{i+1} into ``mob_hi[i]`` [1/kg] (the elements
    below and above node i).

    W_i is the inverse of node i's mass matrix (node mass, half the normal-only
    added mass ``added`` of each adjacent element, the balloon's added mass
    Ca rho(z) V at the top), restricted to the node's free axes: the matrix of
    the extensible model (:mod:`tetherdyn.physics.mass`).
    """
    n_nodes = dof.shape[0]
    top = n_nodes - 1
    balloon_added = 0.0
    if has_balloon:
        balloon_added = balloon_added_mass(air_density(r[top, 2], atm), balloon_props)
    for i in range(n_nodes):
        act0, act1, act2 = dof[i, 0] >= 0, dof[i, 1] >= 0, dof[i, 2] >= 0
        for a in range(3):
            mob_lo[i, a] = 0.0
            mob_hi[i, a] = 0.0
        if not (act0 or act1 or act2):
            continue
        m, extra, lo, e0, e1, e2, hi, h0, h1, h2 = node_terms(i, node_mass, added, unit,
                                                              balloon_added)
        if i > 0:
            mob_lo[i, 0], mob_lo[i, 1], mob_lo[i, 2] = node_acceleration(
                m, extra, lo, e0, e1, e2, hi, h0, h1, h2, e0, e1, e2, act0, act1, act2)
        if i < top:
            mob_hi[i, 0], mob_hi[i, 1], mob_hi[i, 2] = node_acceleration(
                m, extra, lo, e0, e1, e2, hi, h0, h1, h2, h0, h1, h2, act0, act1, act2)


@njit(cache=True)
def link_tensions(t, y, dof, kin_node, kin_source, motion, l0, omega, r, v, length, unit,
                  mob_lo, mob_hi, base_acc, acc, diag, upper, rhs, tension, force, dydt):
    """Solve for the link tensions [N] and add the link forces; return the slack count.

    On entry ``dydt`` holds the derivative without the links (``y``'s velocities and
    the accelerations a*_i of the free axes), ``force`` the nodal forces [N] without
    them, ``mob_lo``/``mob_hi`` the mobilities of :func:`node_mobilities`. On return
    ``tension`` holds T_j, ``force`` includes +-T_j e_j and ``dydt`` the constrained
    accelerations. Driven base nodes (``kin_source`` 0) move with the base's
    acceleration, other driven coordinates are at rest. The count returned is the
    number of links with T_j < 0: a real chain would go slack there.
    """
    n_nodes = r.shape[0]
    n_el = n_nodes - 1
    n_dof = y.shape[0] // 2
    base_acceleration(t, motion, base_acc)
    for i in range(n_nodes):
        for a in range(3):
            acc[i, a] = dydt[n_dof + dof[i, a]] if dof[i, a] >= 0 else 0.0
    for m in range(kin_node.shape[0]):
        if kin_source[m] == 0:
            for a in range(3):
                acc[kin_node[m], a] = base_acc[a]
    for j in range(n_el):
        e = unit[j]
        ell = length[j]
        dv0 = v[j + 1, 0] - v[j, 0]
        dv1 = v[j + 1, 1] - v[j, 1]
        dv2 = v[j + 1, 2] - v[j, 2]
        rate = ell * (e[0] * dv0 + e[1] * dv1 + e[2] * dv2)  # C'_j = d_j . dv_j
        b = -(dv0 * dv0 + dv1 * dv1 + dv2 * dv2 + 2.0 * omega * rate
              + 0.5 * omega * omega * (ell * ell - l0[j] * l0[j])) / ell
        rhs[j] = (e[0] * (acc[j + 1, 0] - acc[j, 0]) + e[1] * (acc[j + 1, 1] - acc[j, 1])
                  + e[2] * (acc[j + 1, 2] - acc[j, 2])) - b
        diag[j] = _dot(e, mob_hi[j]) + _dot(e, mob_lo[j + 1])
        upper[j] = -_dot(e, mob_hi[j + 1]) if j + 1 < n_el else 0.0
    # Thomas algorithm (A is symmetric positive definite: no pivoting needed)
    for j in range(1, n_el):
        w = upper[j - 1] / diag[j - 1]
        diag[j] -= w * upper[j - 1]
        rhs[j] -= w * rhs[j - 1]
    tension[n_el - 1] = rhs[n_el - 1] / diag[n_el - 1]
    for j in range(n_el - 2, -1, -1):
        tension[j] = (rhs[j] - upper[j] * tension[j + 1]) / diag[j]
    slack = 0
    for j in range(n_el):
        if tension[j] < 0.0:
            slack += 1
        for a in range(3):
            f = tension[j] * unit[j, a]
            force[j, a] += f
            force[j + 1, a] -= f
    for i in range(n_nodes):
        t_hi = tension[i] if i < n_el else 0.0
        t_lo = tension[i - 1] if i > 0 else 0.0
        for a in range(3):
            idx = dof[i, a]
            if idx >= 0:
                dydt[n_dof + idx] += t_hi * mob_hi[i, a] - t_lo * mob_lo[i, a]
    return slack
