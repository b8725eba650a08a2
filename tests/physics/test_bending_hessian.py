"""physics.tether.bending_blocks (the analytic Hessian of 1/2 k_b beta^2) against central
differences of the bending forces, from a nearly straight to a sharply bent pair of links."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import assert_close, central
from tetherdyn.physics.tether import bending_blocks, bending_forces, element_geometry

KB = np.array([0.0, 40.0, 0.0])


def _forces(r):
    length, unit, moment, force = np.zeros(2), np.zeros((2, 3)), np.zeros(3), np.zeros((3, 3))
    element_geometry(r, length, unit)
    bending_forces(length, unit, KB, moment, force)
    return force, length, unit


@pytest.mark.parametrize("angle_deg", [1e-3, 0.3, 20.0, 120.0])
def test_hessian_equals_central_differences(angle_deg):
    a = np.radians(angle_deg)
    r = np.array([[0.0, 0.0, 0.0], [0.1, 0.2, 2.0], [0.0, 0.0, 0.0]])
    d_b = 3.0 * np.array([np.sin(a) * np.cos(0.7), np.sin(a) * np.sin(0.7), np.cos(a)])
    rot = np.linalg.qr(np.random.default_rng(2).normal(size=(3, 3)))[0]
    r[1] = rot @ r[1]
    d_a = r[1] - r[0]
    # d_b at angle a from d_a
    z = d_a / np.linalg.norm(d_a)
    x = np.cross(z, [1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    r[2] = r[1] + d_b[0] * x + d_b[1] * y + d_b[2] * z
    _, length, unit = _forces(r)
    hess = np.zeros((3, 3, 3, 3))
    bending_blocks(length, unit, KB, hess)
    hess = hess[1]
    step = 1e-6

    def f_of(node_out, node_in):
        def fun(xv):
            rr = r.copy()
            rr[node_in] = xv
            return _forces(rr)[0][node_out]
        return fun

    # force on node 0 is dU/dd_a; on node 2 it is -dU/dd_b
    assert_close(-hess[0], central(f_of(0, 0), r[0], step), 1e-5)
    assert_close(hess[1], central(f_of(0, 2), r[2], step), 1e-5)
    assert_close(-hess[2], central(f_of(2, 2), r[2], step), 1e-5)


def test_no_spring_no_blocks():
    r = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 2.0]])
    _, length, unit = _forces(r)
    hess = np.full((3, 3, 3, 3), 7.0)
    bending_blocks(length, unit, np.zeros(3), hess)
    assert np.all(hess[1] == 0.0)
