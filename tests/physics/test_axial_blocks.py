"""physics.tether.axial_blocks against central differences of axial_forces."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import assert_close, central
from tetherdyn.physics.records import TetherParams
from tetherdyn.physics.tether import axial_blocks, axial_forces, element_geometry

L0 = np.array([10.0])
TETHER = TetherParams(l0=L0, k=np.array([2.0e4]), c=np.array([3.0e2]), kb=np.zeros(2),
                      slack=True, mass_per_length=0.0, outer_diameter=0.0, drag_coefficient=0.0,
                      tangential_drag_coefficient=0.0, added_mass_coefficient=0.0,
                      lift_coefficient=0.0, buoyancy=False,
                      gravity=9.81)


def _force_on_first(r, v):
    length, unit, tension, force = np.zeros(1), np.zeros((1, 3)), np.zeros(1), np.zeros((2, 3))
    element_geometry(r, length, unit)
    axial_forces(v, length, unit, TETHER, tension, force)
    return force[0].copy(), length, unit, tension


@pytest.mark.parametrize("stretch", [1.02, 1.3])
def test_axial_blocks_equal_central_differences(stretch):
    rng = np.random.default_rng(1)
    e = rng.normal(size=3)
    r = np.array([[1.0, 2.0, 3.0], [0.0, 0.0, 0.0]])
    r[1] = r[0] + stretch * L0[0] * e / np.linalg.norm(e)
    v = rng.normal(size=(2, 3))
    _, length, unit, tension = _force_on_first(r, v)
    dq, dv = np.zeros((1, 3, 3)), np.zeros((1, 3, 3))
    axial_blocks(v, length, unit, TETHER, tension, dq, dv)
    dq, dv = dq[0], dv[0]

    def by_r1(x):
        rr = r.copy()
        rr[1] = x
        return _force_on_first(rr, v)[0]

    def by_v1(x):
        vv = v.copy()
        vv[1] = x
        return _force_on_first(r, vv)[0]

    assert_close(dq, central(by_r1, r[1], 1e-6))
    assert_close(dv, central(by_v1, v[1], 1e-6))
    # node 0 against its own coordinates: the opposite blocks
    assert_close(-dq, central(lambda x: _force_on_first(np.array([x, r[1]]), v)[0], r[0], 1e-6))


def test_slack_element_has_no_blocks():
    r = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 9.0]])
    v = np.zeros((2, 3))
    _, length, unit, tension = _force_on_first(r, v)
    dq, dv = np.full((1, 3, 3), 7.0), np.full((1, 3, 3), 7.0)
    axial_blocks(v, length, unit, TETHER, tension, dq, dv)
    assert np.all(dq == 0.0) and np.all(dv == 0.0)
