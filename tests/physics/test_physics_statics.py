"""Static checks of the extensible model against closed-form results."""
from __future__ import annotations

import math

import numpy as np
import pytest

from scenario_factory import tethered_balloon
from tetherdyn.model.build import build_model
from tetherdyn.solvers.steady import solve_steady


def _balloon_net_lift(model, z):
    b = model.balloon
    rho = float(model.atmosphere.density(z))
    return (rho * b.volume - b.mass) * model.gravity


def test_vertical_tether_tension_and_stretch():
    """Still air: T(s) = net lift - net weight above s; stretch = integral of T/EA."""
    sc = tethered_balloon(tether={"youngs_modulus": 2.0e6, "elements": 16})
    model = build_model(sc)
    st = solve_steady(model)
    assert st.converged, st.message
    tp = model.tether
    rho = sc.environment.air_density
    w_net = (tp.mass_per_length - rho * tp.outer_area) * model.gravity  # N/m
    z_top = st.positions[-1, 2]
    lift = _balloon_net_lift(model, z_top)
    # element j's tension is the continuous tension at its midpoint (uniform loads)
    s_mid = (np.arange(tp.elements) + 0.5) * tp.element_length
    expected = lift - w_net * (tp.length - s_mid)
    np.testing.assert_allclose(st.tension, expected, rtol=1e-9)
    stretch_expected = (lift * tp.length - 0.5 * w_net * tp.length**2) / tp.axial_rigidity
    stretch = z_top - tp.length
    assert stretch > 0.01  # the test must see a real stretch
    assert abs(stretch / stretch_expected - 1.0) < 1e-6
    np.testing.assert_allclose(st.positions[:, :2], 0.0, atol=1e-9)


def test_blow_down_angle_of_weightless_drag_free_tether():
    """Uniform wind on the balloon only: the straight tether leans at atan(D / (B - W))."""
    speed = 6.0
    sc = tethered_balloon(
        environment={"wind": {"profile": "uniform", "speed": speed}},
        tether={"wall_density": 1e-6, "buoyancy": False},
        balloon={"drag_coefficient": 0.5})
    model = build_model(sc)
    st = solve_steady(model)
    assert st.converged, st.message
    top = st.positions[-1]
    rho = sc.environment.air_density
    drag = 0.5 * rho * 0.5 * model.balloon.frontal_area * speed**2
    expected = math.atan(drag / _balloon_net_lift(model, top[2]))
    assert expected > 0.1
    assert abs(math.atan2(top[0], top[2]) - expected) < 1e-4
    # straight: every node on the line from the base to the top
    lean = np.arctan2(st.positions[1:, 0], st.positions[1:, 2])
    assert np.ptp(lean) < 1e-8


@pytest.mark.parametrize("direction", [90.0, -90.0, 180.0])
def test_wind_direction_rotates_the_steady_state(direction):
    """A wind turned by an angle gives the same steady state turned by that angle."""
    wind = {"profile": "uniform", "speed": 4.0}
    common = dict(tether={"drag_coefficient": 1.2}, balloon={"drag_coefficient": 0.4})
    ref = solve_steady(build_model(tethered_balloon(environment={"wind": wind}, **common)))
    turned = solve_steady(build_model(tethered_balloon(
        environment={"wind": {**wind, "direction_deg": direction}}, **common)))
    assert ref.converged and turned.converged
    c, s = math.cos(math.radians(direction)), math.sin(math.radians(direction))
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(turned.positions, ref.positions @ rot.T, atol=1e-7)
    assert ref.positions[-1, 0] > 1.0
