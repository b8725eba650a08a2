"""The ship at the base beyond an isotropic point mass: the surge/sway mass and the dynamic-
positioning (DP) loop of the motion input (docs/control.md, "Ship input models").

Horizontal 2x2 quantities are X = X_w I + dX h h^T (sway value X_w, surge excess dX along
the surge axis h = (cos psi, sin psi), psi the heading; :class:`~tetherdyn.physics.records.ShipParams`).

**Mass.** The ship node's mass matrix is that of :mod:`tetherdyn.physics.mass` (tether share,
ship mass and sway added mass isotropic, the tether's added mass) plus dM h h^T on x, y.

**DP loop** (``input = "motion"``). The controller commands the reference acceleration a;
the reference (r_ref, v_ref) is its double integral, held in ``reference`` =
(t_k, x_k, y_k, vx_k, vy_k, ax, ay) for t >= t_k:
r_ref = r_k + v_k tau + a tau^2 / 2, v_ref = v_k + a tau, tau = t - t_k. The thrust is

    u = u_b + M_s (a + omega^2 (r_ref - r) + 2 zeta omega (v_ref - v))

(u_b the bias thrust, the steady pull's feed-forward; M_s the ship's mass + added mass), a
second-order position loop of natural frequency omega and damping ratio zeta on the ship
alone, then each thruster group (surge along h, sway along h_perp) is clipped to its
maximum. As omega grows the ship follows the reference: the ideal kinematic base.
"""
from __future__ import annotations

from numba import njit

from tetherdyn.physics.mass import free_force, node_mass_entries, solve_entries

REF_T, REF_X, REF_Y, REF_VX, REF_VY, REF_AX, REF_AY = range(7)
N_REFERENCE = 7


@njit(cache=True, inline="always")
def ship_mass_entries(m, extra, lo, e0, e1, e2, hi, h0, h1, h2, act0, act1, act2, ship):
    """:func:`~tetherdyn.physics.mass.node_mass_entries` of the ship node plus the surge
    excess dM h h^T on its free horizontal axes [kg]."""
    m00, m01, m02, m11, m12, m22 = node_mass_entries(m, extra, lo, e0, e1, e2, hi, h0, h1, h2,
                                                     act0, act1, act2)
    d = ship.mass_surge
    if act0:
        m00 += d * ship.hx * ship.hx
    if act1:
        m11 += d * ship.hy * ship.hy
    if act0 and act1:
        m01 += d * ship.hx * ship.hy
    return m00, m01, m02, m11, m12, m22


@njit(cache=True, inline="always")
def _ship_times(ship, gx, gy):
    """M_s g [N] of the ship's own mass matrix M_s = M_w I + dM h h^T."""
    p = ship.mass_surge * (ship.hx * gx + ship.hy * gy)
    return ship.mass * gx + p * ship.hx, ship.mass * gy + p * ship.hy


@njit(cache=True, inline="always")
def dp_thrust_xy(t, x, y, vx, vy, ship, reference, bias):
    """The DP loop's thrust ``(u_x, u_y, surge_free, sway_free)`` [N] on the ship at
    (x, y) [m] moving at (vx, vy) [m/s] at time t [s] (module docstring); ``*_free`` tell
    which thruster groups are inside their limits (their derivative is not zero)."""
    tau = t - reference[REF_T]
    ax, ay = reference[REF_AX], reference[REF_AY]
    rx = reference[REF_X] + (reference[REF_VX] + 0.5 * ax * tau) * tau
    ry = reference[REF_Y] + (reference[REF_VY] + 0.5 * ay * tau) * tau
    wx = reference[REF_VX] + ax * tau
    wy = reference[REF_VY] + ay * tau
    w2 = ship.omega * ship.omega
    d = 2.0 * ship.zeta * ship.omega
    mx, my = _ship_times(ship, ax + w2 * (rx - x) + d * (wx - vx), ay + w2 * (ry - y) + d * (wy - vy))
    ux, uy = bias[0] + mx, bias[1] + my
    hx, hy = ship.hx, ship.hy
    us = hx * ux + hy * uy  # surge group
    uw = -hy * ux + hx * uy  # sway group
    surge_free = abs(us) <= ship.max_surge
    sway_free = abs(uw) <= ship.max_sway
    if not surge_free:
        us = ship.max_surge if us > 0.0 else -ship.max_surge
    if not sway_free:
        uw = ship.max_sway if uw > 0.0 else -ship.max_sway
    if surge_free and sway_free:
        return ux, uy, True, True
    return hx * us - hy * uw, hy * us + hx * uw, surge_free, sway_free


@njit(cache=True, inline="always")
def dp_gain_matrix(ship, surge_free, sway_free, out):
    """P M_s [kg] into ``out`` (3x3, z row and column zero): the ship's mass matrix M_s
    seen through the thruster groups inside their limits (P the projection on them).
    d u / d a_ref = P M_s, d u / d r = -omega^2 P M_s, d u / d v = -2 zeta omega P M_s."""
    hx, hy = ship.hx, ship.hy
    for a in range(3):
        for b in range(3):
            out[a, b] = 0.0
    ps = 1.0 if surge_free else 0.0
    pw = 1.0 if sway_free else 0.0
    p00 = ps * hx * hx + pw * hy * hy
    p01 = (ps - pw) * hx * hy
    p11 = ps * hy * hy + pw * hx * hx
    c0x, c0y = _ship_times(ship, 1.0, 0.0)  # M_s columns (symmetric)
    c1x, c1y = _ship_times(ship, 0.0, 1.0)
    out[0, 0] = p00 * c0x + p01 * c0y
    out[0, 1] = p00 * c1x + p01 * c1y
    out[1, 0] = p01 * c0x + p11 * c0y
    out[1, 1] = p01 * c1x + p11 * c1y


@njit(cache=True, inline="always")
def dp_blocks(t, x, y, vx, vy, ship, reference, bias, dq, dv):
    """d u / d r and d u / d v of :func:`dp_thrust_xy` [N/m, N s/m] into ``dq``, ``dv``
    (3x3): -omega^2 P M_s and -2 zeta omega P M_s (:func:`dp_gain_matrix`)."""
    _, _, surge_free, sway_free = dp_thrust_xy(t, x, y, vx, vy, ship, reference, bias)
    dp_gain_matrix(ship, surge_free, sway_free, dq)
    w2 = ship.omega * ship.omega
    d = 2.0 * ship.zeta * ship.omega
    for a in range(3):
        for b in range(3):
            dv[a, b] = -d * dq[a, b]
            dq[a, b] = -w2 * dq[a, b]


@njit(cache=True, inline="always")
def ship_node_acceleration(m, extra, lo, e0, e1, e2, hi, h0, h1, h2, f0, f1, f2, act0, act1,
                           act2, ship):
    """The ship node's accelerations [m/s^2] under the force f [N] with the surge excess of
    its mass (:func:`ship_mass_entries`; driven axes get none)."""
    f0, f1, f2 = free_force(f0, f1, f2, act0, act1, act2)
    m00, m01, m02, m11, m12, m22 = ship_mass_entries(m, extra, lo, e0, e1, e2, hi, h0, h1, h2,
                                                     act0, act1, act2, ship)
    return solve_entries(m00, m01, m02, m11, m12, m22, f0, f1, f2)
