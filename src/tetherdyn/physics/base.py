"""The base end: prescribed motion (fixed, harmonic, tabulated) and ship hydrodynamics.

``motion`` = [kind, x0, y0, z0, ax, ay, az, period (s), phase (rad), start (s)],
kind MOTION_STATIC = 0 (at rest at x0), MOTION_HARMONIC = 1
(r = r0 + a sin(2 pi (t - start)/period + phase) - a sin(phase) for t >= start,
so the motion starts from r0 without a jump), MOTION_TABLE = 2 (``table`` rows
(t, x, y, z), linear, held at its ends).
"""
from __future__ import annotations

import math

from numba import njit

from tetherdyn.interpolation import segment, segment_slope, segment_value

MOTION_STATIC, MOTION_HARMONIC, MOTION_TABLE = 0, 1, 2
N_MOTION = 10



@njit(cache=True, inline="always")
def base_motion_xyz(t, motion, table):
    """Position [m] and velocity [m/s] of a driven base at time t [s] as six scalars
    ``(x, y, z, vx, vy, vz)``."""
    kind = int(motion[0])
    x, y, z = motion[1], motion[2], motion[3]
    vx, vy, vz = 0.0, 0.0, 0.0
    if kind == MOTION_HARMONIC:
        tau = t - motion[9]
        if tau >= 0.0:
            omega = 2.0 * math.pi / motion[7]
            ph = motion[8]
            s = math.sin(omega * tau + ph) - math.sin(ph)
            c = omega * math.cos(omega * tau + ph)
            x += motion[4] * s
            y += motion[5] * s
            z += motion[6] * s
            vx = motion[4] * c
            vy = motion[5] * c
            vz = motion[6] * c
    elif kind == MOTION_TABLE:
        row, frac, inside = segment(table, t)
        x = segment_value(table, row, frac, inside, 1)
        y = segment_value(table, row, frac, inside, 2)
        z = segment_value(table, row, frac, inside, 3)
        vx = segment_slope(table, row, inside, 1)
        vy = segment_slope(table, row, inside, 2)
        vz = segment_slope(table, row, inside, 3)
    return x, y, z, vx, vy, vz


@njit(cache=True, inline="always")
def ship_hydrodynamic_xy(vx, vy, ship):
    """The water's resistance ``(f_x, f_y)`` [N] on a surface vessel moving at (vx, vy) [m/s]:
    -(c1 + c2 |v_h|) v_h - (dc1 + dc2 |v_h|) (h . v_h) h, with the sway coefficients c1, c2,
    the surge excess dc1, dc2 along the surge axis h (each body axis resists with its own
    c1 + c2 |v_h|); ``ship`` a :class:`~tetherdyn.physics.records.ShipParams` (the vertical
    is carried by the hull and not modelled)."""
    speed = math.sqrt(vx * vx + vy * vy)
    k = ship.linear + ship.quadratic * speed
    fx, fy = -k * vx, -k * vy
    dk = ship.linear_surge + ship.quadratic_surge * speed
    if dk != 0.0:
        p = dk * (ship.hx * vx + ship.hy * vy)
        fx -= p * ship.hx
        fy -= p * ship.hy
    return fx, fy


@njit(cache=True, inline="always")
def ship_hydrodynamic_blocks(vx, vy, ship, dv):
    """d f / d v_h of :func:`ship_hydrodynamic_xy` [N s/m] into ``dv`` (3x3, z row and
    column zero): -(c1 + c2 |v|) I - c2 v v^T / |v| - (dc1 + dc2 |v|) h h^T
    - dc2 (h . v) h v^T / |v| (the |v| terms 0 at rest)."""
    speed = math.sqrt(vx * vx + vy * vy)
    kw = ship.linear + ship.quadratic * speed
    c2 = ship.quadratic / speed if speed > 0.0 else 0.0
    for a in range(3):
        for b in range(3):
            dv[a, b] = 0.0
    dv[0, 0] = -(kw + c2 * vx * vx)
    dv[1, 1] = -(kw + c2 * vy * vy)
    dv[0, 1] = -(c2 * vx * vy)
    dv[1, 0] = -(c2 * vx * vy)
    dk = ship.linear_surge + ship.quadratic_surge * speed
    if dk != 0.0 or ship.quadratic_surge != 0.0:
        hx, hy = ship.hx, ship.hy
        d2 = ship.quadratic_surge * (hx * vx + hy * vy) / speed if speed > 0.0 else 0.0
        h = (hx, hy)
        v = (vx, vy)
        for a in range(2):
            for b in range(2):
                dv[a, b] -= dk * h[a] * h[b] + d2 * h[a] * v[b]
