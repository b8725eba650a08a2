"""physics.tether.distributed_load_blocks (drag, lift, buoyancy gradient, wind shear) against
central differences of distributed_loads, for table and power-law winds, with and without
a gust, in both atmospheres."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import air_record, assert_close, central
from tetherdyn.physics.records import TetherParams
from tetherdyn.physics.tether import distributed_load_blocks, distributed_loads, element_geometry

L0 = np.array([30.0])
DRAG = TetherParams(l0=L0, k=np.ones(1), c=np.zeros(1), kb=np.zeros(2), slack=False,
                    mass_per_length=0.8, outer_diameter=0.05, drag_coefficient=1.2,
                    tangential_drag_coefficient=0.03, added_mass_coefficient=1.0,
                    lift_coefficient=0.0, buoyancy=True, gravity=9.81)
NO_DRAG = DRAG._replace(drag_coefficient=0.0, tangential_drag_coefficient=0.0)
DRAG_LIFT = DRAG._replace(lift_coefficient=0.7)
LIFT_ONLY = NO_DRAG._replace(lift_coefficient=-0.9)
CASES = {"drag": DRAG, "buoyancy-only": NO_DRAG, "drag+lift": DRAG_LIFT, "lift-only": LIFT_ONLY}


def _aerodynamic(props) -> bool:
    return props.drag_coefficient > 0 or props.lift_coefficient != 0
T = 7.0


def _load(r, v, props, atm, wind):
    """Force on node 0 (half of the element's load), and the geometry and wind it used."""
    length, unit = np.zeros(1), np.zeros((1, 3))
    element_geometry(r, length, unit)
    w, added, force = np.zeros((1, 3)), np.zeros(1), np.zeros((2, 3))
    distributed_loads(T, r, v, unit, props, air_record(atm, wind), w, added, force)
    return force[0].copy(), length, unit, w


@pytest.mark.parametrize("props", list(CASES.values()), ids=list(CASES))
def test_blocks_equal_central_differences(wind, atmosphere, props):
    rng = np.random.default_rng(5)
    r = np.array([[3.0, -2.0, 70.0], [11.0, 2.0, 98.0]])  # inside the gust band's taper
    v = rng.normal(0.0, 1.0, (2, 3))
    _, length, unit, w = _load(r, v, props, atmosphere, wind)
    du, dr, dz = np.zeros((1, 3, 3)), np.zeros((1, 3, 3)), np.zeros((1, 3))
    distributed_load_blocks(T, r, v, unit, length, props, air_record(atmosphere, wind), w, du,
                            dr, dz)
    du, dr, dz = du[0], dr[0], dz[0]

    def by_r1(x):
        return _load(np.array([r[0], x]), v, props, atmosphere, wind)[0]

    def by_v1(x):
        return _load(r, np.array([v[0], x]), props, atmosphere, wind)[0]

    ref_v = central(by_v1, v[1], 1e-6)  # u = w - (v0 + v1)/2, half of F on node 0
    ref_r = central(by_r1, r[1], 1e-3)  # a larger step: the weight is 1e7 times the gradient
    mine_r = 0.5 * dr
    mine_r[:, 2] += 0.25 * dz  # the midpoint rises by half of node 1's rise
    if _aerodynamic(props):
        assert_close(-0.25 * du, ref_v)
    else:
        assert np.all(du == 0.0) and np.max(np.abs(ref_v)) == 0.0
    if atmosphere.kind == "constant" and not _aerodynamic(props):
        assert np.max(np.abs(ref_r)) == 0.0 and np.all(mine_r == 0.0)
    else:
        assert_close(mine_r, ref_r, 1e-5)
