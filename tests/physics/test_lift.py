"""Cross-flow lift on the tether elements (physics.tether.distributed_loads): its value
against a second derivation, and the steady arc of a taut tether under lift against the
hand calculation."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import optimize

from conftest import air_record
from scenario_factory import STILL_AIR, TETHER
from tetherdyn.environment.atmosphere import Atmosphere
from tetherdyn.environment.wind import WindField
from tetherdyn.model.build import build_model
from tetherdyn.physics.records import TetherParams
from tetherdyn.physics.tether import distributed_loads, element_geometry
from tetherdyn.scenarios.schema.scenario import Scenario
from tetherdyn.solvers.steady import solve_steady

RHO, D, U = 1.2, 0.01, 10.0  # kg/m^3, m, m/s


def test_lift_is_half_rho_cl_d_l_un_squared_normal_to_flow_and_element():
    """1/2 rho C_L d l |u_n|^2 along e x u_n, from numpy's cross product: the drag-free
    element's whole load (weightless) is the lift."""
    l0, cl = 30.0, 0.8
    props = TetherParams(l0=np.array([l0]), k=np.ones(1), c=np.zeros(1), kb=np.zeros(2),
                         slack=False, mass_per_length=0.0, outer_diameter=D, drag_coefficient=0.0,
                         tangential_drag_coefficient=0.0, added_mass_coefficient=0.0,
                         lift_coefficient=cl, buoyancy=False, gravity=9.81)
    wind = WindField(np.array([0.0, 1.3, 0, 0, 0, 0]), np.array([[0.0, 7.0, -2.0]]), np.zeros((0, 8)))
    r = np.array([[0.0, 0.0, 10.0], [9.0, 4.0, 35.0]])
    v = np.array([[0.5, -1.0, 0.2], [1.5, 0.3, -0.4]])
    length, unit = np.zeros(1), np.zeros((1, 3))
    element_geometry(r, length, unit)
    force, w = np.zeros((2, 3)), np.zeros((1, 3))
    distributed_loads(0.0, r, v, unit, props, air_record(Atmosphere("constant", RHO), wind),
                      w, np.zeros(1), force)
    e = unit[0]
    u = w[0] - v.mean(axis=0)
    assert np.linalg.norm(u - (u @ e) * e) > 1.0
    un = u - (u @ e) * e
    expected = 0.5 * RHO * cl * D * l0 * (un @ un) * np.cross(e, un) / np.linalg.norm(un)
    np.testing.assert_allclose(force.sum(axis=0), expected, rtol=1e-12)
    np.testing.assert_allclose(force[0], force[1], rtol=0)


def _arc_sagitta(span: float, l0: float, ea: float, q0: float) -> tuple[float, float]:
    """(sagitta [m], tension [N]) of a weightless elastic line of unstretched length l0
    pinned at two points ``span`` apart under a normal load q0 per unstretched length:
    no tangential load, so T is uniform and T kappa = q0 / (1 + eps), a circular arc of
    radius R with arc length S = 2 R asin(span / 2R) = l0 (1 + eps), T = EA eps."""
    def strain(radius):
        return 2.0 * radius * math.asin(span / (2.0 * radius)) / l0 - 1.0

    def balance(radius):
        eps = strain(radius)
        return radius - ea * eps * (1.0 + eps) / q0

    radius = optimize.brentq(balance, 0.5 * span * (1 + 1e-9), 1e9, xtol=1e-12, rtol=1e-15)
    return radius - math.sqrt(radius**2 - 0.25 * span**2), ea * strain(radius)


@pytest.mark.parametrize("cl", [1.0, -0.5])
def test_steady_arc_of_a_taut_tether_under_lift(cl):
    """A vertical line pinned at both ends in a uniform wind along x bows sideways, along
    e x u = +y for C_L > 0, into the circular arc of :func:`_arc_sagitta` (the lumped
    line's nodes lie on such an arc up to O((q l / T)^2) = 1e-5)."""
    span, length = 101.0, 100.0
    sc = Scenario.model_validate({
        "name": "lift-arc",
        "environment": {**STILL_AIR, "gravity": 1e-3, "wind": {"profile": "uniform", "speed": U}},
        "tether": {**TETHER, "length": length, "elements": 20, "wall_density": 1.0,
                   "buoyancy": False, "slack": False, "lift_coefficient": cl},
        "base": {"kind": "fixed"}, "top": {"kind": "pinned", "position": [0.0, 0.0, span]}})
    model = build_model(sc)
    st = solve_steady(model)
    assert st.converged, st.message
    q0 = 0.5 * RHO * cl * D * U**2
    sagitta, tension = _arc_sagitta(span, length, model.tether.axial_rigidity, abs(q0))
    assert sagitta > 0.3  # a real deflection (about 1 m for C_L = 1)
    mid = st.positions[10]
    assert math.copysign(1.0, mid[1]) == math.copysign(1.0, cl)
    assert abs(abs(mid[1]) / sagitta - 1.0) < 1e-4
    np.testing.assert_allclose(st.tension, tension, rtol=1e-4)
    assert np.max(np.abs(st.positions[:, 0])) < 1e-9  # no force along the wind
