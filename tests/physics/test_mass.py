"""physics.mass: the node mass matrix against its definition, its inverse and solve."""
from __future__ import annotations

import numpy as np
import pytest

from tetherdyn.physics.mass import mass_blocks, node_acceleration, node_mass_entries, node_mass_inverse


def _unit(x):
    x = np.asarray(x, float)
    return x / np.linalg.norm(x)


E, H = _unit([0.3, -0.2, 1.0]), _unit([0.1, 0.5, 0.9])


def _definition(m, extra, lo, hi):
    eye = np.eye(3)
    return (m + extra) * eye + 0.5 * lo * (eye - np.outer(E, E)) + 0.5 * hi * (eye - np.outer(H, H))


@pytest.mark.parametrize("act", [(True, True, True), (True, True, False), (False, True, True)])
def test_entries_inverse_and_solve(act):
    m, extra, lo, hi = 3.0, 1.5, 2.0, 0.7
    full = _definition(m, extra, lo, hi)
    m00, m01, m02, m11, m12, m22 = node_mass_entries(m, extra, lo, *E, hi, *H, True, True, True)
    np.testing.assert_allclose([[m00, m01, m02], [m01, m11, m12], [m02, m12, m22]], full,
                               rtol=1e-14)
    free = np.flatnonzero(act)
    inv = np.zeros((3, 3))
    node_mass_inverse(m, extra, lo, *E, hi, *H, *act, inv)
    ref = np.zeros((3, 3))
    ref[np.ix_(free, free)] = np.linalg.inv(full[np.ix_(free, free)])
    np.testing.assert_allclose(inv, ref, rtol=1e-13, atol=1e-15)
    f = np.array([4.0, -2.0, 9.0])
    acc = node_acceleration(m, extra, lo, *E, hi, *H, *f, *act)
    np.testing.assert_allclose(acc, ref @ f, rtol=1e-13, atol=1e-15)


def test_mass_blocks_of_a_tether():
    """Ends get one element's share, the top the extra mass; every block symmetric."""
    node_mass = np.array([1.0, 2.0, 3.0])
    added = np.array([0.4, 0.6])
    unit = np.array([E, H])
    out = np.zeros((3, 3, 3))
    mass_blocks(node_mass, added, unit, 5.0, out)
    eye = np.eye(3)
    pe, ph = eye - np.outer(E, E), eye - np.outer(H, H)
    np.testing.assert_allclose(out[0], 1.0 * eye + 0.2 * pe, rtol=1e-14)
    np.testing.assert_allclose(out[1], 2.0 * eye + 0.2 * pe + 0.3 * ph, rtol=1e-14)
    np.testing.assert_allclose(out[2], 8.0 * eye + 0.3 * ph, rtol=1e-14)
