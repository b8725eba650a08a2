"""The continuous cable (shooting) against closed forms, and the discrete model against it."""
from __future__ import annotations

import math

import numpy as np
import pytest

from scenario_factory import tethered_balloon
from tetherdyn.analysis.cable import convergence_study
from tetherdyn.errors import ScenarioError
from tetherdyn.model.build import build_model
from tetherdyn.scenarios.schema.environment import PowerLawWind
from tetherdyn.solvers.shooting import solve_cable


def _lift(sc, model):
    b = model.balloon
    return (sc.environment.air_density * b.volume - b.mass) * model.gravity


def test_still_air_cable_is_vertical_with_linear_tension():
    """Constant density: T(s) = F - w (L - s), top at L + (F L - w L^2 / 2) / EA."""
    sc = tethered_balloon(tether={"youngs_modulus": 2.0e6})
    cable = solve_cable(sc)
    assert cable.converged, cable.message
    model = build_model(sc)
    tp = model.tether
    w = (tp.mass_per_length - sc.environment.air_density * tp.outer_area) * model.gravity
    lift = _lift(sc, model)
    s = np.linspace(0.0, tp.length, 7)
    np.testing.assert_allclose(cable.tension(s), lift - w * (tp.length - s), rtol=1e-9)
    z_top = tp.length + (lift * tp.length - 0.5 * w * tp.length**2) / tp.axial_rigidity
    assert cable.balloon_position[2] == pytest.approx(z_top, rel=1e-10)
    np.testing.assert_allclose(cable.position(s)[:, :2], 0.0, atol=1e-9)


def test_weightless_cable_leans_straight_at_the_blow_down_angle():
    sc = tethered_balloon(environment={"wind": {"profile": "uniform", "speed": 6.0}},
                          tether={"wall_density": 1e-6, "buoyancy": False},
                          balloon={"drag_coefficient": 0.5})
    cable = solve_cable(sc)
    model = build_model(sc)
    drag = 0.5 * sc.environment.air_density * 0.5 * model.balloon.frontal_area * 36.0
    top = cable.balloon_position
    assert math.atan2(top[0], top[2]) == pytest.approx(math.atan2(drag, _lift(sc, model)), rel=1e-9)
    assert cable.top_tension == pytest.approx(math.hypot(drag, _lift(sc, model)), rel=1e-9)


def test_discrete_steady_state_converges_to_the_cable_at_second_order():
    """Weight, buoyancy, normal and tangential drag: the lumped loads and midpoint
    tensions are a midpoint rule, so the errors fall as 1/N^2."""
    sc = tethered_balloon(tether={"drag_coefficient": 1.2, "tangential_drag_coefficient": 0.02,
                                  "outer_diameter": 0.02, "youngs_modulus": 1e8},
                          balloon={"drag_coefficient": 0.4})
    sc.environment.wind = PowerLawWind(profile="power", reference_speed=4.0,
                                       reference_altitude=10.0, exponent=0.2)
    study = convergence_study(sc, elements=(4, 8, 16, 32))
    errors = np.array(study.balloon_error)
    assert errors[0] > 1e-3  # the coarse model sees a real discretisation error
    assert np.all(np.diff(errors) < 0)
    assert 1.9 < study.order < 2.1
    ratios = np.array(study.tension_error[:-1]) / np.array(study.tension_error[1:])
    assert np.all((ratios > 3.5) & (ratios < 4.5))


def test_too_heavy_a_line_is_reported_slack():
    """Still air, line weight 1.8 x the net lift: a cable from the balloon would fold
    back through zero tension (hang in a U below the base); no taut equilibrium."""
    sc = tethered_balloon(tether={"wall_density": 6000.0, "outer_diameter": 0.02})
    cable = solve_cable(sc)
    assert not cable.converged
    assert "slack" in cable.message
    # allowed to hang in a U, the still-air cable still passes through zero tension
    hanging = solve_cable(sc, hanging=True)
    assert not hanging.converged and "slack" in hanging.message


def test_a_heavy_line_in_wind_hangs_in_a_taut_u_below_the_base():
    """With wind drag the same line keeps a horizontal tension: allowed to hang, the cable
    reaches the base through a U below it, taut throughout; the strict criterion (tension
    turning by more than 90 degrees) calls it slack."""
    sc = tethered_balloon(tether={"wall_density": 6000.0, "outer_diameter": 0.02},
                          environment={"wind": {"profile": "uniform", "speed": 5.0}},
                          balloon={"drag_coefficient": 0.4})
    assert not solve_cable(sc).converged
    cable = solve_cable(sc, hanging=True)
    assert cable.converged, cable.message
    assert cable.min_altitude < -10.0 and cable.min_tension > 0.0
    assert "below the sea surface" in cable.message


def test_shooting_needs_a_balloon_over_a_held_base():
    sc = tethered_balloon(balloon=None, top={"kind": "pinned", "position": [0.0, 0.0, 90.0]})
    with pytest.raises(ScenarioError, match="needs a balloon"):
        solve_cable(sc)


def test_compiled_arrival_matches_scipy_and_stops_where_the_tension_turns():
    """The bracketing shots' compiled Dormand-Prince 5(4) arrives where SciPy's DOP853 does
    (tolerance 1e-13) on a smooth problem (constant air, uniform wind), its error following
    the tolerance down from 1e-6 to 1e-11; and it stops where the tension turns against the
    top's, as SciPy's event location does."""
    from scipy import integrate

    from tetherdyn.model.environment import atmosphere_of, wind_field_of
    from tetherdyn.solvers.shooting import _arrival, _cable_derivative

    sc = tethered_balloon(environment={"wind": {"profile": "uniform", "speed": 6.0}})
    atm = atmosphere_of(sc.environment)
    wind = wind_field_of(sc.environment, sc.source_dir).without_gusts()
    args = (atm.params, wind.spec, wind.table)
    length = 100.0
    line = np.array([1.2, 0.01, 0.01, 7.9e-5, 1.0, 0.5, 9.81, 2e5])  # 50 N of line, EA 200 kN
    y0 = np.array([0.0, 0.0, length, 20.0, 0.0, 200.0])
    direction = y0[3:] / np.linalg.norm(y0[3:])
    scale = np.r_[np.full(3, length), np.full(3, 1.0 + abs(y0[5]))]

    def rhs(weights):
        return lambda s, y: _cable_derivative(y, *args, weights)

    ref = integrate.solve_ivp(rhs(line), (length, 0.0), y0, method="DOP853", rtol=1e-13,
                              atol=1e-13 * scale).y[:, -1]
    errors = []
    for rtol in (1e-6, 1e-8, 1e-11):
        slack, y, evaluations = _arrival(y0, length, *args, line, rtol, rtol * scale, direction, 0.0)
        assert not slack and evaluations > 7
        errors.append(np.max(np.abs(y - ref) / scale))
        assert errors[-1] < 10 * rtol
    assert errors[0] > errors[1] > errors[2]

    heavy = line.copy()  # a line heavier than the balloon's pull: the tension turns over
    heavy[5] = 4.0 * y0[5] / length
    slack, y, _ = _arrival(y0, length, *args, heavy, 1e-8, 1e-8 * scale, direction, 0.0)
    assert slack and y[3:] @ direction <= 0.0

    def turn(s, y):
        return y[3:] @ direction

    turn.terminal = True
    for weights, expect in ((heavy, 1), (line, 0)):
        sol = integrate.solve_ivp(rhs(weights), (length, 0.0), y0, method="DOP853", rtol=1e-10,
                                  atol=1e-10 * scale, events=turn)
        assert sol.status == expect
