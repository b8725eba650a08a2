"""Tether forces of the extensible lumped-parameter model (thesis §3.1).

::

    node:     0 ---- 1 ---- 2 ---- ... ---- N-1 ---- N
    element:      1      2                      N
    e_j = (r_j - r_{j-1}) / |r_j - r_{j-1}|      (eq. 3.25)

Each force kernel adds its contribution into a force array ``force`` of shape
(N+1, 3) [N] and keeps no state; the right-hand side only sums them. Beside each one,
its ``*_blocks`` kernel gives the 3x3 derivative blocks of the same force (the
integrator's Jacobian and the closed-form tangent matrices assemble them; tests compare
each with central differences of the force kernel). All are numba-compiled
(``cache=True``), allocate nothing and are inlined into their callers
(``inline="always"``), so that the right-hand side compiles to one loop nest.
"""
from __future__ import annotations

import math

from numba import njit

from tetherdyn.environment.atmosphere import air_density, air_density_and_gradient
from tetherdyn.environment.wind import total_shear_xyz, winds_along


@njit(cache=True, inline="always")
def element_geometry(r, length, unit):
    """Current element lengths |r_j - r_{j-1}| [m] and unit vectors e_j (eq. 3.25)."""
    n_el = r.shape[0] - 1
    for j in range(n_el):
        dx = r[j + 1, 0] - r[j, 0]
        dy = r[j + 1, 1] - r[j, 1]
        dz = r[j + 1, 2] - r[j, 2]
        ell = math.sqrt(dx * dx + dy * dy + dz * dz)
        length[j] = ell
        inv = 1.0 / ell if ell > 0.0 else 0.0
        unit[j, 0] = dx * inv
        unit[j, 1] = dy * inv
        unit[j, 2] = dz * inv


@njit(cache=True, inline="always")
def axial_forces(v, length, unit, tether, tension, force):
    """Spring-dashpot tension T_j = k_j (|r_j - r_{j-1}| - l_j) + c_j (v_j - v_{j-1}).e_j.

    Eqs. 3.21-3.24 (``tether`` a :class:`~tetherdyn.physics.records.TetherParams`). With
    ``slack`` an element shorter than its unstretched length carries no force (neither
    spring nor dashpot). Writes ``tension`` [N] and adds +T e_j to node j-1 and -T e_j
    to node j.
    """
    l0, k, c, slack = tether.l0, tether.k, tether.c, tether.slack
    n_el = length.shape[0]
    for j in range(n_el):
        stretch = length[j] - l0[j]
        if slack and stretch <= 0.0:
            tension[j] = 0.0
            continue
        rate = ((v[j + 1, 0] - v[j, 0]) * unit[j, 0] + (v[j + 1, 1] - v[j, 1]) * unit[j, 1]
                + (v[j + 1, 2] - v[j, 2]) * unit[j, 2])
        t = k[j] * stretch + c[j] * rate
        tension[j] = t
        for a in range(3):
            f = t * unit[j, a]
            force[j, a] += f
            force[j + 1, a] -= f


@njit(cache=True, inline="always")
def axial_blocks(v, length, unit, tether, tension, dq, dv):
    """Derivative blocks of every element's pull f = T_j e_j on node j (eqs. 3.21-3.24) into
    ``dq[j]``, ``dv[j]`` (n_el, 3, 3), in one loop (a block function called per element
    would count references to its arrays per element, a branch defeating their pruning).

    ``dq[j]`` = d f / d r_{j+1} = k e e^T + (c/L) e p^T + (T/L)(I - e e^T) (material and
    geometric stiffness, the dashpot turning with the element; p = dv - (dv.e) e) and
    ``dv[j]`` = d f / d v_{j+1} = c e e^T; d f / d r_j = -dq, d f / d v_j = -dv, and node
    j+1 feels -f. Zero blocks for a slack or zero-length element.
    """
    l0, k, c, slack = tether.l0, tether.k, tether.c, tether.slack
    for j in range(length.shape[0]):
        ell = length[j]
        if ell <= 0.0 or (slack and ell - l0[j] <= 0.0):
            for a in range(3):
                for b in range(3):
                    dq[j, a, b] = 0.0
                    dv[j, a, b] = 0.0
            continue
        e0, e1, e2 = unit[j, 0], unit[j, 1], unit[j, 2]
        dv0 = v[j + 1, 0] - v[j, 0]
        dv1 = v[j + 1, 1] - v[j, 1]
        dv2 = v[j + 1, 2] - v[j, 2]
        rate = dv0 * e0 + dv1 * e1 + dv2 * e2
        p0, p1, p2 = dv0 - rate * e0, dv1 - rate * e1, dv2 - rate * e2
        tl = tension[j] / ell
        cl = c[j] / ell
        km = k[j] - tl
        cj = c[j]
        dq[j, 0, 0] = km * e0 * e0 + cl * e0 * p0 + tl
        dq[j, 0, 1] = km * e0 * e1 + cl * e0 * p1
        dq[j, 0, 2] = km * e0 * e2 + cl * e0 * p2
        dq[j, 1, 0] = km * e1 * e0 + cl * e1 * p0
        dq[j, 1, 1] = km * e1 * e1 + cl * e1 * p1 + tl
        dq[j, 1, 2] = km * e1 * e2 + cl * e1 * p2
        dq[j, 2, 0] = km * e2 * e0 + cl * e2 * p0
        dq[j, 2, 1] = km * e2 * e1 + cl * e2 * p1
        dq[j, 2, 2] = km * e2 * e2 + cl * e2 * p2 + tl
        dv[j, 0, 0] = cj * e0 * e0
        dv[j, 0, 1] = cj * e0 * e1
        dv[j, 0, 2] = cj * e0 * e2
        dv[j, 1, 0] = dv[j, 0, 1]
        dv[j, 1, 1] = cj * e1 * e1
        dv[j, 1, 2] = cj * e1 * e2
        dv[j, 2, 0] = dv[j, 0, 2]
        dv[j, 2, 1] = dv[j, 1, 2]
        dv[j, 2, 2] = cj * e2 * e2


@njit(cache=True, inline="always")
def _link_angle(unit, i):
    """(e_i x e_{i+1} as three scalars, its norm sin beta, cos beta) at node i."""
    a0, a1, a2 = unit[i - 1, 0], unit[i - 1, 1], unit[i - 1, 2]
    b0, b1, b2 = unit[i, 0], unit[i, 1], unit[i, 2]
    cx = a1 * b2 - a2 * b1
    cy = a2 * b0 - a0 * b2
    cz = a0 * b1 - a1 * b0
    return cx, cy, cz, math.sqrt(cx * cx + cy * cy + cz * cz), a0 * b0 + a1 * b1 + a2 * b2


@njit(cache=True, inline="always")
def _beta_over_sin(cos_beta, sin_beta):
    """beta / sin(beta) for the angle beta between two links, exact near beta = 0."""
    if sin_beta < 1e-4 and cos_beta > 0.0:
        return 1.0 + sin_beta * sin_beta / 6.0
    return math.atan2(sin_beta, cos_beta) / sin_beta


@njit(cache=True, inline="always")
def bending_forces(length, unit, kb, moment, force):
    """Shear forces of the rotational springs at the nodes (eqs. 3.26-3.37).

    The spring at node i (between links e_i and e_{i+1}) carries the moment
    M_i = k_b,i beta_i n_i, beta_i = arccos(e_i . e_{i+1}), n_i = e_i x e_{i+1} / |..|
    (eq. 3.30). Moment balance on each massless link gives equal and opposite shear
    forces (e x M)/|r_j - r_{j-1}| at its two ends (eqs. 3.31-3.37 written in vector
    form). ``kb`` holds k_b per node (0 at free or pinned ends); ``moment`` receives
    |M_i| [N m]. The same forces are -grad of U = sum 1/2 k_b beta^2 (tested).
    """
    n_nodes = length.shape[0] + 1
    for i in range(1, n_nodes - 1):
        if kb[i] == 0.0:
            moment[i] = 0.0
            continue
        a0, a1, a2 = unit[i - 1, 0], unit[i - 1, 1], unit[i - 1, 2]
        b0, b1, b2 = unit[i, 0], unit[i, 1], unit[i, 2]
        cx, cy, cz, s, cosb = _link_angle(unit, i)
        g = kb[i] * _beta_over_sin(cosb, s)
        mx, my, mz = g * cx, g * cy, g * cz  # M_i = k_b beta n
        moment[i] = g * s
        # link i (nodes i-1, i): shear (e_a x M)/L_a on node i-1, opposite on node i
        inv = 1.0 / length[i - 1]
        fx = (a1 * mz - a2 * my) * inv
        fy = (a2 * mx - a0 * mz) * inv
        fz = (a0 * my - a1 * mx) * inv
        force[i - 1, 0] += fx
        force[i - 1, 1] += fy
        force[i - 1, 2] += fz
        force[i, 0] -= fx
        force[i, 1] -= fy
        force[i, 2] -= fz
        # link i+1 (nodes i, i+1): shear (e_b x M)/L_b on node i+1, opposite on node i
        inv = 1.0 / length[i]
        fx = (b1 * mz - b2 * my) * inv
        fy = (b2 * mx - b0 * mz) * inv
        fz = (b0 * my - b1 * mx) * inv
        force[i + 1, 0] += fx
        force[i + 1, 1] += fy
        force[i + 1, 2] += fz
        force[i, 0] -= fx
        force[i, 1] -= fy
        force[i, 2] -= fz


@njit(cache=True, inline="always")
def bending_blocks(length, unit, kb, hess):
    """Hessian of the spring energy U_i = 1/2 k_b,i beta_i^2 at every inner node i over the
    link vectors d_a = r_i - r_{i-1}, d_b = r_{i+1} - r_i [N/m] (eqs. 3.26-3.37), in one
    loop like :func:`axial_blocks`.

    Writes ``hess[i, 0]`` = d2U/dd_a2, ``hess[i, 1]`` = d2U/dd_a dd_b, ``hess[i, 2]`` =
    d2U/dd_b2 (``hess`` (N+1, 3, 3, 3); rows 0 and N untouched). With c = cos beta,
    g = beta / sin beta, g' = dg/dc, c_a = dc/dd_a = (b - a c)/l_a:
    d2U/dd_x dd_y = -k_b (g' c_x c_y^T + g d2c/dd_x dd_y). The node forces of
    :func:`bending_forces` are -dU/dr, so d f / d r = -(this mapped to the nodes
    i-1, i, i+1). Zero where k_b,i = 0.
    """
    for i in range(1, length.shape[0]):
        if kb[i] == 0.0:
            hess[i] = 0.0
            continue
        la = length[i - 1]
        lb = length[i]
        a0, a1, a2 = unit[i - 1, 0], unit[i - 1, 1], unit[i - 1, 2]
        b0, b1, b2 = unit[i, 0], unit[i, 1], unit[i, 2]
        _, _, _, s, c = _link_angle(unit, i)
        beta = math.atan2(s, c)
        if beta < 1e-4:
            g = 1.0 + beta * beta / 6.0
            gp = -(1.0 / 3.0 + 2.0 * beta * beta / 15.0)
        else:
            g = beta / s
            gp = -(s - beta * c) / (s * s * s)
        av = (a0, a1, a2)
        bv = (b0, b1, b2)
        k = kb[i]
        for x in range(3):
            cax = (bv[x] - av[x] * c) / la
            cbx = (av[x] - bv[x] * c) / lb
            for y in range(3):
                cay = (bv[y] - av[y] * c) / la
                cby = (av[y] - bv[y] * c) / lb
                dxy = 1.0 if x == y else 0.0
                # second derivatives of c = a.b with a = d_a/|d_a|, b = d_b/|d_b|
                haa = -(c * (dxy - av[x] * av[y])) / (la * la) - (av[x] * cay + cax * av[y]) / la
                hbb = -(c * (dxy - bv[x] * bv[y])) / (lb * lb) - (bv[x] * cby + cbx * bv[y]) / lb
                pab = 0.0  # ((I - a a^T)(I - b b^T))_xy
                for q in range(3):
                    dxq = 1.0 if x == q else 0.0
                    dqy = 1.0 if q == y else 0.0
                    pab += (dxq - av[x] * av[q]) * (dqy - bv[q] * bv[y])
                hab = pab / (la * lb)
                hess[i, 0, x, y] = -k * (gp * cax * cay + g * haa)
                hess[i, 1, x, y] = -k * (gp * cax * cby + g * hab)
                hess[i, 2, x, y] = -k * (gp * cbx * cby + g * hbb)


@njit(cache=True, inline="always")
def distributed_loads(t, r, v, unit, tether, air, wind_out, added_mass, force):
    """Weight, buoyancy, drag and cross-flow lift of each element, half to each end node.

    ``tether`` a :class:`~tetherdyn.physics.records.TetherParams`, ``air`` an
    :class:`~tetherdyn.physics.records.Air`. At the element midpoint altitude:
    weight -mu l g e_z; buoyancy rho A_out l g e_z; normal drag
    1/2 rho Cd d l |u_n| u_n (eqs. 3.39-3.40) with u = w - (v_{j-1} + v_j)/2 and
    u_n = u - (u.e)e; tangential drag 1/2 rho Cd_t pi d l |u_t| u_t; lift
    1/2 rho C_L d l |u_n|^2 along e x u_n / |u_n|, normal to both the element and the
    normal relative flow (the cross-flow principle: only u_n loads a cylinder; e x u_n =
    e x u). Loads use the unstretched length l_j. Writes the wind at each element
    midpoint into ``wind_out`` and the normal added mass Ca rho A_out l_j into
    ``added_mass``.
    """
    mu, d, g = tether.mass_per_length, tether.outer_diameter, tether.gravity
    cdn, cdt = tether.drag_coefficient, tether.tangential_drag_coefficient
    ca, cl = tether.added_mass_coefficient, tether.lift_coefficient
    l0 = tether.l0
    area = math.pi * d * d / 4.0
    n_el = l0.shape[0]
    winds_along(r, t, air, True, wind_out)
    for j in range(n_el):
        zm = 0.5 * (r[j, 2] + r[j + 1, 2])
        rho = air_density(zm, air.atm)
        wx, wy, wz = wind_out[j, 0], wind_out[j, 1], wind_out[j, 2]
        lj = l0[j]
        fz = -mu * lj * g
        if tether.buoyancy:
            fz += rho * area * lj * g
        ux = wx - 0.5 * (v[j, 0] + v[j + 1, 0])
        uy = wy - 0.5 * (v[j, 1] + v[j + 1, 1])
        uz = wz - 0.5 * (v[j, 2] + v[j + 1, 2])
        ex, ey, ez = unit[j, 0], unit[j, 1], unit[j, 2]
        ut = ux * ex + uy * ey + uz * ez
        unx, uny, unz = ux - ut * ex, uy - ut * ey, uz - ut * ez
        un = math.sqrt(unx * unx + uny * uny + unz * unz)
        qn = 0.5 * rho * cdn * d * lj * un
        qt = 0.5 * rho * cdt * math.pi * d * lj * abs(ut)
        fx = qn * unx + qt * ut * ex
        fy = qn * uny + qt * ut * ey
        fz += qn * unz + qt * ut * ez
        if cl != 0.0:  # lift 1/2 rho C_L d l |u_n| (e x u)
            ql = 0.5 * rho * cl * d * lj * un
            fx += ql * (ey * uz - ez * uy)
            fy += ql * (ez * ux - ex * uz)
            fz += ql * (ex * uy - ey * ux)
        force[j, 0] += 0.5 * fx
        force[j, 1] += 0.5 * fy
        force[j, 2] += 0.5 * fz
        force[j + 1, 0] += 0.5 * fx
        force[j + 1, 1] += 0.5 * fy
        force[j + 1, 2] += 0.5 * fz
        added_mass[j] = ca * rho * area * lj


@njit(cache=True, inline="always")
def distributed_load_blocks(t, r, v, unit, length, tether, air, wind, du, dr, dz):
    """Derivative blocks of every element's load F_j of :func:`distributed_loads` (half of
    it on each end node) into ``du[j]``, ``dr[j]`` (n_el, 3, 3) and ``dz[j]`` (n_el, 3), at
    the state of the last evaluation (``wind`` its midpoint winds). One loop over the
    elements: the records are read once, not passed per element.

    ``du`` = dF/du (u = w - (v_{j-1} + v_j)/2 the relative wind): kn N P + 2 kt |u_t| e e^T
    with N = |u_n| I + u_n u_n^T / |u_n|, P = I - e e^T; ``dr`` = dF/dr_{j+1} through the
    element direction (dF/de P / L; minus that for r_j); ``dz`` = dF/dz_m at the midpoint
    altitude: density gradient (drag, lift, buoyancy) and wind shear (du s). kn = 1/2 rho Cd d l,
    kt = 1/2 rho Cd_t pi d l (eqs. 3.39-3.40). The lift F_L = kl |u_n| (e x u),
    kl = 1/2 rho C_L d l, adds dF_L/du = kl ((e x u) w^T + |u_n| [e]x) and
    dF_L/de = -kl (u_t (e x u) w^T + |u_n| [u]x), w = u_n / |u_n| and [a]x b = a x b.
    """
    d, grav = tether.outer_diameter, tether.gravity
    cdn, cdt = tether.drag_coefficient, tether.tangential_drag_coefficient
    cl, buoyancy, l0 = tether.lift_coefficient, tether.buoyancy, tether.l0
    atm = air.atm
    spec, table, gusts = air.wind_spec, air.wind_table, air.gusts
    grid, turbulence = air.turbulence_grid, air.turbulence
    area = math.pi * d * d / 4.0
    for j in range(l0.shape[0]):
        lj = l0[j]
        zm = 0.5 * (r[j, 2] + r[j + 1, 2])
        rho, drho = air_density_and_gradient(zm, atm)
        kn = 0.5 * rho * cdn * d * lj
        kt = 0.5 * rho * cdt * math.pi * d * lj
        kl = 0.5 * rho * cl * d * lj
        if kn == 0.0 and kt == 0.0 and kl == 0.0:
            for a in range(3):
                dz[j, a] = 0.0
                for b in range(3):
                    du[j, a, b] = 0.0
                    dr[j, a, b] = 0.0
            if buoyancy:
                dz[j, 2] = drho * area * lj * grav
            continue
        s0, s1, s2 = total_shear_xyz(zm, t, spec, table, gusts, grid, turbulence, False)
        u0 = wind[j, 0] - 0.5 * (v[j, 0] + v[j + 1, 0])
        u1 = wind[j, 1] - 0.5 * (v[j, 1] + v[j + 1, 1])
        u2 = wind[j, 2] - 0.5 * (v[j, 2] + v[j + 1, 2])
        e0, e1, e2 = unit[j, 0], unit[j, 1], unit[j, 2]
        ut = u0 * e0 + u1 * e1 + u2 * e2
        n0, n1, n2 = u0 - ut * e0, u1 - ut * e1, u2 - ut * e2
        un = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        ell = length[j]
        inv_l = 1.0 / ell if ell > 0.0 else 0.0
        aut = abs(ut)
        w0, w1, w2 = (n0 / un, n1 / un, n2 / un) if un > 0.0 else (0.0, 0.0, 0.0)
        # N = |un| I + un un^T / |un| (symmetric): n_ab
        na00 = un + n0 * w0
        na01 = n0 * w1
        na02 = n0 * w2
        na11 = un + n1 * w1
        na12 = n1 * w2
        na22 = un + n2 * w2
        # dF/du = kn N P + 2 kt |ut| e e^T  (N P = |un| P + un un^T/|un|)
        t2 = 2.0 * kt * aut
        du[j, 0, 0] = kn * (un * (1.0 - e0 * e0) + n0 * w0) + t2 * e0 * e0
        du[j, 0, 1] = kn * (-un * e0 * e1 + n0 * w1) + t2 * e0 * e1
        du[j, 0, 2] = kn * (-un * e0 * e2 + n0 * w2) + t2 * e0 * e2
        du[j, 1, 1] = kn * (un * (1.0 - e1 * e1) + n1 * w1) + t2 * e1 * e1
        du[j, 1, 2] = kn * (-un * e1 * e2 + n1 * w2) + t2 * e1 * e2
        du[j, 2, 2] = kn * (un * (1.0 - e2 * e2) + n2 * w2) + t2 * e2 * e2
        du[j, 1, 0] = du[j, 0, 1]
        du[j, 2, 0] = du[j, 0, 2]
        du[j, 2, 1] = du[j, 1, 2]
        # dF/de = -kn N (e u^T + ut I) + kt (|ut| ut I + 2 |ut| e u^T)
        ne0 = na00 * e0 + na01 * e1 + na02 * e2  # N e
        ne1 = na01 * e0 + na11 * e1 + na12 * e2
        ne2 = na02 * e0 + na12 * e1 + na22 * e2
        a1 = kt * aut * ut
        dr[j, 0, 0] = -kn * (ne0 * u0 + ut * na00) + a1 + t2 * e0 * u0
        dr[j, 0, 1] = -kn * (ne0 * u1 + ut * na01) + t2 * e0 * u1
        dr[j, 0, 2] = -kn * (ne0 * u2 + ut * na02) + t2 * e0 * u2
        dr[j, 1, 0] = -kn * (ne1 * u0 + ut * na01) + t2 * e1 * u0
        dr[j, 1, 1] = -kn * (ne1 * u1 + ut * na11) + a1 + t2 * e1 * u1
        dr[j, 1, 2] = -kn * (ne1 * u2 + ut * na12) + t2 * e1 * u2
        dr[j, 2, 0] = -kn * (ne2 * u0 + ut * na02) + t2 * e2 * u0
        dr[j, 2, 1] = -kn * (ne2 * u1 + ut * na12) + t2 * e2 * u1
        dr[j, 2, 2] = -kn * (ne2 * u2 + ut * na22) + a1 + t2 * e2 * u2
        fd0 = kn * un * n0 + kt * aut * ut * e0  # the load without weight and buoyancy
        fd1 = kn * un * n1 + kt * aut * ut * e1
        fd2 = kn * un * n2 + kt * aut * ut * e2
        if kl != 0.0:  # lift kl |u_n| x, x = e x u
            x0, x1, x2 = e1 * u2 - e2 * u1, e2 * u0 - e0 * u2, e0 * u1 - e1 * u0
            ku = kl * un
            fd0 += ku * x0
            fd1 += ku * x1
            fd2 += ku * x2
            du[j, 0, 0] += kl * x0 * w0
            du[j, 0, 1] += kl * x0 * w1 - ku * e2
            du[j, 0, 2] += kl * x0 * w2 + ku * e1
            du[j, 1, 0] += kl * x1 * w0 + ku * e2
            du[j, 1, 1] += kl * x1 * w1
            du[j, 1, 2] += kl * x1 * w2 - ku * e0
            du[j, 2, 0] += kl * x2 * w0 - ku * e1
            du[j, 2, 1] += kl * x2 * w1 + ku * e0
            du[j, 2, 2] += kl * x2 * w2
            kx = -kl * ut
            dr[j, 0, 0] += kx * x0 * w0
            dr[j, 0, 1] += kx * x0 * w1 + ku * u2
            dr[j, 0, 2] += kx * x0 * w2 - ku * u1
            dr[j, 1, 0] += kx * x1 * w0 - ku * u2
            dr[j, 1, 1] += kx * x1 * w1
            dr[j, 1, 2] += kx * x1 * w2 + ku * u0
            dr[j, 2, 0] += kx * x2 * w0 + ku * u1
            dr[j, 2, 1] += kx * x2 * w1 - ku * u0
            dr[j, 2, 2] += kx * x2 * w2
        # times P / L: derivative with respect to r_{j+1} (minus for r_j)
        for a in range(3):
            ge = (dr[j, a, 0] * e0 + dr[j, a, 1] * e1 + dr[j, a, 2] * e2) * inv_l
            dr[j, a, 0] = dr[j, a, 0] * inv_l - ge * e0
            dr[j, a, 1] = dr[j, a, 1] * inv_l - ge * e1
            dr[j, a, 2] = dr[j, a, 2] * inv_l - ge * e2
        # midpoint altitude: density gradient (drag and buoyancy) and wind shear
        ratio = drho / rho if rho > 0.0 else 0.0
        dz[j, 0] = fd0 * ratio + du[j, 0, 0] * s0 + du[j, 0, 1] * s1 + du[j, 0, 2] * s2
        dz[j, 1] = fd1 * ratio + du[j, 1, 0] * s0 + du[j, 1, 1] * s1 + du[j, 1, 2] * s2
        dz[j, 2] = fd2 * ratio + du[j, 2, 0] * s0 + du[j, 2, 1] * s1 + du[j, 2, 2] * s2
        if buoyancy:
            dz[j, 2] += drho * area * lj * grav
