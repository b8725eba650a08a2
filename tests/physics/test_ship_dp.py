"""physics.ship: the DP loop's thrust, its derivative blocks and the ship node's mass."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import assert_close, central
from tetherdyn.physics.mass import node_mass_entries
from tetherdyn.physics.records import ShipParams
from tetherdyn.physics.ship import (
    dp_blocks,
    dp_gain_matrix,
    dp_thrust_xy,
    ship_mass_entries,
    ship_node_acceleration,
)

H = np.array([np.cos(0.4), np.sin(0.4)])
SHIP = ShipParams(linear=0.0, quadratic=0.0, hx=H[0], hy=H[1], mass_surge=-3.0e5, dp=True,
                  mass=1.0e6, omega=0.2, zeta=0.7, max_surge=np.inf, max_sway=np.inf)
REF = np.array([2.0, 10.0, -5.0, 0.3, 0.1, 0.02, -0.01])  # t_k, r_k, v_k, a
BIAS = np.array([1.0e4, -2.0e3, 0.0])


def ms_matrix(ship):
    return ship.mass * np.eye(2) + ship.mass_surge * np.outer(H, H)


def test_dp_thrust_is_the_second_order_loop():
    """u = u_b + M_s (a + omega^2 (r_ref - r) + 2 zeta omega (v_ref - v)), the reference
    integrated from t_k."""
    t, r, v = 7.0, np.array([12.0, -4.0]), np.array([0.2, 0.3])
    tau = t - REF[0]
    r_ref = REF[1:3] + REF[3:5] * tau + 0.5 * REF[5:7] * tau**2
    v_ref = REF[3:5] + REF[5:7] * tau
    g = REF[5:7] + SHIP.omega**2 * (r_ref - r) + 2 * SHIP.zeta * SHIP.omega * (v_ref - v)
    u = dp_thrust_xy(t, r[0], r[1], v[0], v[1], SHIP, REF, BIAS)
    np.testing.assert_allclose(u[:2], BIAS[:2] + ms_matrix(SHIP) @ g, rtol=1e-12)
    assert u[2] and u[3]


@pytest.mark.parametrize("limits", [(np.inf, np.inf), (2.0e4, np.inf), (np.inf, 1.0e3)])
def test_dp_blocks_equal_central_differences(limits):
    ship = SHIP._replace(max_surge=limits[0], max_sway=limits[1])
    t, x = 7.0, np.array([12.0, -4.0, 0.2, 0.3])
    dq, dv = np.zeros((3, 3)), np.zeros((3, 3))
    dp_blocks(t, *x, ship, REF, BIAS, dq, dv)

    def u(z):
        return np.array(dp_thrust_xy(t, *z, ship, REF, BIAS)[:2])

    ref = central(u, x, 1e-6)
    assert_close(dq[:2, :2], ref[:, :2])
    assert_close(dv[:2, :2], ref[:, 2:])
    sat = dp_thrust_xy(t, *x, ship, REF, BIAS)
    if np.isfinite(limits).any():  # the case must exercise a limit, and the limit must hold
        assert not (sat[2] and sat[3])
        body = np.array([[H[0], H[1]], [-H[1], H[0]]]) @ np.array(sat[:2])
        assert np.all(np.abs(body) <= np.array(limits) * (1 + 1e-12))


def test_dp_gain_is_the_reference_acceleration_derivative():
    pm = np.zeros((3, 3))
    dp_gain_matrix(SHIP, True, True, pm)
    t, x = 7.0, (12.0, -4.0, 0.2, 0.3)

    def u(a):
        ref = REF.copy()
        ref[5:7] = a
        ref[0] = t  # at the update instant
        return np.array(dp_thrust_xy(t, *x, SHIP, ref, BIAS)[:2])

    assert_close(pm[:2, :2], central(u, REF[5:7], 1e-6))


def test_ship_mass_is_isotropic_plus_the_surge_excess():
    args = (5.0e3, 0.0, 0.0, 0.0, 0.0, 1.0, 800.0, 0.6, 0.0, 0.8)
    base = np.array(node_mass_entries(*args, True, True, False))
    ship = np.array(ship_mass_entries(*args, True, True, False, SHIP))
    d = SHIP.mass_surge * np.outer(H, H)
    np.testing.assert_allclose(ship - base, [d[0, 0], d[0, 1], 0, d[1, 1], 0, 0], atol=1e-9)
    m = np.array([[ship[0], ship[1]], [ship[1], ship[3]]])
    a = ship_node_acceleration(*args, 3.0, -2.0, 5.0, True, True, False, SHIP)
    np.testing.assert_allclose(a[:2], np.linalg.solve(m, [3.0, -2.0]), rtol=1e-12)
    assert a[2] == 0.0
