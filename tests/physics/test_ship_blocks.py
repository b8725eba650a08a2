"""physics.base.ship_hydrodynamic_blocks against central differences of the resistance
(isotropic and anisotropic ships), and the anisotropic resistance per body axis."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import assert_close, central
from tetherdyn.physics.base import ship_hydrodynamic_blocks, ship_hydrodynamic_xy
from tetherdyn.physics.records import ShipParams

SHIP = ShipParams(linear=2.0e4, quadratic=3.0e3)
# an anisotropic ship: surge axis at 30 deg, surge resistance and mass differ from sway
ANISO = ShipParams(linear=2.0e4, quadratic=3.0e3, hx=np.cos(0.5236), hy=np.sin(0.5236),
                   linear_surge=-1.5e4, quadratic_surge=-2.5e3, mass_surge=-4.0e5)


def test_anisotropic_resistance_is_per_body_axis():
    """Along the surge axis the resistance is -(c1_u + c2_u |v|) v, along sway -(c1_w + c2_w |v|) v."""
    h, n = np.array([ANISO.hx, ANISO.hy]), np.array([-ANISO.hy, ANISO.hx])
    for axis, c1, c2 in ((h, ANISO.linear + ANISO.linear_surge, ANISO.quadratic + ANISO.quadratic_surge),
                         (n, ANISO.linear, ANISO.quadratic)):
        v = 1.7 * axis
        f = np.array(ship_hydrodynamic_xy(v[0], v[1], ANISO))
        np.testing.assert_allclose(f, -(c1 + c2 * 1.7) * v, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("ship", [SHIP, ANISO], ids=["isotropic", "anisotropic"])
@pytest.mark.parametrize("v", [(0.0, 0.0), (1.5, -0.4), (-0.01, 2.0)])
def test_ship_blocks_equal_central_differences(v, ship):
    dv = np.zeros((3, 3))
    ship_hydrodynamic_blocks(v[0], v[1], ship, dv)
    ref = central(lambda x: np.array(ship_hydrodynamic_xy(x[0], x[1], ship)), np.array(v), 1e-7)
    assert_close(dv[:2, :2], ref)
    assert np.all(dv[2] == 0.0) and np.all(dv[:, 2] == 0.0)
