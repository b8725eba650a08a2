"""Steady state: solver paths, ship base, report quantities, physical checks, target length."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from scenario_factory import tethered_balloon
from tetherdyn.analysis.steady_report import SteadyStateReport, length_for_altitude, steady_state
from tetherdyn.cli import main
from tetherdyn.errors import ScenarioError
from tetherdyn.model.build import build_model
from tetherdyn.numerics.equilibrium import newton
from tetherdyn.scenarios.loader import load_scenario
from tetherdyn.solvers import steady
from tetherdyn.solvers.shooting import solve_cable
from tetherdyn.solvers.steady import solve_steady, straight_configuration, with_length

WIND = {"profile": "uniform", "speed": 5.0}
DRAG = {"tether": {"drag_coefficient": 1.2, "elements": 8}, "balloon": {"drag_coefficient": 0.4}}


def windy(**changes):
    data = {"environment": {"wind": WIND}, **DRAG}
    for key, value in changes.items():
        data[key] = {**data.get(key, {}), **value}
    return tethered_balloon(**data)


def _net_lift(model, z):
    b = model.balloon
    return (float(model.atmosphere.density(z)) * b.volume - b.mass) * model.gravity


def test_cable_start_and_wind_continuation_reach_the_same_equilibrium():
    model = build_model(windy(tether={"bending": True, "youngs_modulus": 1e8}))
    cable = solve_steady(model)
    straight = solve_steady(model, cable_guess=False)
    assert cable.converged and straight.converged
    assert cable.start == "cable" and straight.start == "straight"
    assert straight.iterations > cable.iterations
    np.testing.assert_allclose(cable.positions, straight.positions, rtol=0, atol=1e-8 * 100.0)


def test_ship_is_held_by_a_thrust_that_balances_the_tether_pull():
    fixed = solve_steady(build_model(windy()))
    ship_model = build_model(windy(base={"kind": "ship"}))
    st = solve_steady(ship_model)
    assert st.converged, st.message
    np.testing.assert_allclose(st.positions, fixed.positions, atol=1e-9)
    assert st.thrust[0] < -1.0 and st.thrust[2] == 0.0  # pushes upwind against the pull
    # with the thrust applied every free coordinate, the ship's included, is at rest
    ship_model.thrust[:] = st.thrust
    residual = ship_model.static_forces(st.q, ship_model.wind_field.without_gusts())
    assert np.max(np.abs(residual)) < 1e-9 * abs(st.thrust[0])
    # the thrust is the horizontal force the tether exerts on the ship, reversed
    report = steady_state(None, model=ship_model)
    np.testing.assert_allclose(report.thrust[:2], -report.base_force[:2], rtol=1e-12)


def test_report_quantities_against_global_equilibrium():
    """Drag only on the balloon, uniform air: the base carries the balloon's drag and net
    lift less the tether's wet weight; the chord angle and offsets follow the positions."""
    sc = windy(tether={"drag_coefficient": 0.0})
    rep = steady_state(sc)
    assert rep.converged and not rep.warnings
    model = build_model(sc)
    top = rep.balloon_position
    rho = sc.environment.air_density
    drag = 0.5 * rho * 0.4 * model.balloon.frontal_area * 5.0**2
    tp = model.tether
    wet = (tp.mass_per_length - rho * tp.outer_area) * model.gravity * tp.length
    np.testing.assert_allclose(rep.base_force, [drag, 0.0, _net_lift(model, top[2]) - wet],
                               rtol=1e-9, atol=1e-9)
    assert rep.blow_down_angle == pytest.approx(math.atan2(top[0], top[2]), rel=1e-12)
    assert rep.downwind_offset == pytest.approx(top[0]) and rep.crosswind_offset == 0.0
    assert rep.altitude_loss == pytest.approx(rep.still_air_positions[-1, 2] - top[2])
    assert rep.altitude_loss > 1.0
    np.testing.assert_allclose(rep.axial_stress, rep.tension / tp.wall_area)
    np.testing.assert_allclose(rep.longitudinal_stress, rep.axial_stress)  # no bending


def test_report_round_trips_through_its_file(tmp_path):
    rep = steady_state(windy(tether={"bending": True}))
    back = SteadyStateReport.load(rep.save(tmp_path / "steady.nc"))
    for name in ("positions", "tension", "bending_stress", "still_air_positions", "state"):
        np.testing.assert_array_equal(getattr(back, name), getattr(rep, name))
    assert back.summary() == rep.summary()


HEAVY = {"wall_density": 6000.0, "outer_diameter": 0.02}


def test_tether_too_heavy_for_the_balloon_hangs_below_its_base():
    """Line weight 1.8 x the balloon's net lift, no drag on the line: the model's only
    equilibrium (it has no sea contact) hangs in a U below the base, the balloon holding
    part of the line; the continuous cable allowed to hang starts it. The checks say what
    is wrong, and the end forces balance the line's wet weight: F_A + F_B = -w L e_z."""
    sc = windy(tether={**HEAVY, "drag_coefficient": 0.0}, base={"at_sea": True})
    rep = steady_state(sc)
    assert rep.converged, rep.message
    assert "from the cable start" in rep.message
    assert rep.positions[:, 2].min() < -10.0
    assert any(w.startswith("the tether hangs below its base") and "does not hold the whole "
               "tether" in w for w in rep.warnings)
    assert any(w.startswith("still air: the tether hangs below its base") for w in rep.warnings)
    assert any("below the sea surface" in w for w in rep.warnings)
    model = build_model(sc)
    tp = model.tether
    wet = (tp.mass_per_length - sc.environment.air_density * tp.outer_area) * model.gravity * tp.length
    np.testing.assert_allclose(rep.base_force + rep.top_force, [0.0, 0.0, -wet], atol=1e-9 * wet)


def test_nodes_below_the_sea_surface_are_named_only_for_a_base_at_sea():
    """A line between a base and a pinned top at sea level sags below z = 0: below the sea
    surface for a base at sea, an ordinary U-shaped line on land (no balloon: no
    "hangs below its base" either, and no still-air check without wind)."""
    land = tethered_balloon(balloon=None, top={"kind": "pinned", "position": [80.0, 0.0, 0.0]},
                            tether={"elements": 10})
    rep = steady_state(land)
    assert rep.converged, rep.message
    below = [i for i in range(1, 10) if rep.positions[i, 2] < 0.0]
    assert len(below) == 9
    assert rep.warnings == []
    sea = land.model_copy(deep=True)
    sea.base.at_sea = True
    (warning,) = steady_state(sea).warnings
    assert "below the sea surface" in warning
    assert "node(s) 1, 2, 3, 4, 5, 6, 7, 8, 9" in warning and "lowest: node 5" in warning


def test_thrust_above_the_ship_limit_is_reported():
    rep = steady_state(windy(base={"kind": "ship", "ship": {"max_thrust": 1.0}}))
    assert any("exceeds base.ship.max_thrust" in w for w in rep.warnings)


def test_target_altitude_length_of_a_straight_blown_line():
    """Weightless drag-free line, uniform air: straight at atan(D / B) and stretched by
    T / EA, so L = z / (cos(angle) (1 + T / EA))."""
    sc = windy(tether={"drag_coefficient": 0.0, "wall_density": 1e-6, "buoyancy": False,
                       "youngs_modulus": 1e7})
    target = 80.0
    found = length_for_altitude(sc, target, tol=1e-6)
    model = build_model(sc)
    drag = 0.5 * sc.environment.air_density * 0.4 * model.balloon.frontal_area * 25.0
    lift = _net_lift(model, target)
    tension = math.hypot(drag, lift)
    expected = target / (math.cos(math.atan2(drag, lift)) * (1 + tension / model.tether.axial_rigidity))
    assert found.converged and found.report.balloon_altitude == pytest.approx(target, abs=1e-6)
    assert found.length == pytest.approx(expected, rel=1e-8)
    assert found.report.length == found.length
    assert len(found.history) <= 6


def test_unreachable_target_altitude_raises():
    with pytest.raises(ScenarioError, match="target altitude"):
        length_for_altitude(windy(), -5.0)


def test_steady_command(capsys, tmp_path):
    out = tmp_path / "steady.nc"
    code = main(["steady", "lab-balloon", "--set", "tether.elements=6", "--json", "--out", str(out),
                 "--plot", str(tmp_path)])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["converged"] and doc["elements"] == 6 and out.is_file()
    assert SteadyStateReport.load(out).balloon_altitude == pytest.approx(doc["balloon_altitude_m"])
    assert len(doc["plots"]) == 2
    code = main(["steady", "lab-balloon", "--set", "tether.elements=6", "--target-altitude", "1.9",
                 "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["balloon_altitude_m"] == pytest.approx(1.9, abs=0.01)
    assert doc["length_for_target_m"] == doc["tether_length_m"]
    assert main(["steady", "lab-balloon", "--target-altitude", "-3"]) == 2
    assert "--target-altitude = -3" in capsys.readouterr().err


def test_buoyant_line_starts_bulging_upwards_and_heavy_one_sagging():
    """The start lies on the side of the chord its net load pushes it to."""
    for density, side in ((2000.0, -1.0), (0.5, 1.0)):  # kg/m^3 against 1.2 of the air
        sc = tethered_balloon(balloon=None, top={"kind": "pinned", "position": [60.0, 0.0, 0.0]},
                              tether={"wall_density": density, "youngs_modulus": 1e12})
        model = build_model(sc)
        r = straight_configuration(model)
        assert side * r[5, 2] > 10.0
        st = solve_steady(model)
        assert st.converged and side * st.positions[5, 2] > 10.0


def test_a_state_with_every_element_slack_never_passes():
    """A very stiff line squeezed to a straight chord shorter than it is (every element
    slack): the round-off floor counts loaded elements only, so the imbalance (the nodes'
    weights) fails the test, however stiff the line."""
    sc = tethered_balloon(balloon=None, top={"kind": "pinned", "position": [60.0, 0.0, 0.0]},
                          tether={"youngs_modulus": 1e15, "elements": 40})
    model = build_model(sc)
    squeezed = model.pack(straight_configuration(model, stretch=-0.4))[: model.n_dof]
    problem = steady._Problem(model, model.wind_field, 1e-10, 100)
    eq = problem.equations(model, 1.0)
    out = newton(eq, problem.x_of(squeezed), tol=1e-10, max_iterations=0)
    assert np.all(model.work.tension == 0.0)
    assert not out.converged and out.error > 0.01
    assert eq.limits(1e-10)[1] == 0.0
    st = solve_steady(model, squeezed)  # from there the solver recovers
    assert st.converged and np.all(st.tension > 0.0)
    assert st.residual < 2e-4  # the round-off floor 16 eps k |r| / F of this stiff line


def test_a_failed_solve_is_reported_with_a_python_bool_and_strict_json():
    """One Newton iteration per start is not enough for a U-shaped line: no steady state;
    the report says why without blaming a balloon there is none of, ``converged`` is a
    Python bool and the summary is strict JSON."""
    rep = steady_state(tethered_balloon(balloon=None, top={"kind": "pinned", "position": [80.0, 0.0, 0.0]},
                                        tether={"elements": 10}), max_iterations=1)
    assert rep.converged is False
    assert any("not converged" in w and "too long or too heavy for its supports" in w
               for w in rep.warnings)
    assert not any("balloon" in w for w in rep.warnings)
    doc = json.loads(json.dumps(rep.summary(), allow_nan=False))
    assert doc["converged"] is False


def test_a_converged_state_without_wind_has_no_still_air_warning():
    """Without wind the still-air state is the steady state: no second solve, no warning."""
    sc = tethered_balloon(balloon=None, top={"kind": "pinned", "position": [80.0, 0.0, 0.0]},
                          tether={"elements": 10})
    rep = steady_state(sc)
    assert rep.converged and rep.warnings == []
    np.testing.assert_array_equal(rep.still_air_positions, rep.positions)


def _sea_skimming(elements: int = 50):
    sc = with_length(load_scenario("vhatb"), 23000.0)
    sc.tether.elements = elements
    return sc


def test_23_km_tether_skimming_the_sea_under_the_design_wind():
    """vhatb's balloon on 23 km of tether in the design wind (issue 11 item 11): no
    still-air equilibrium, and a continuous cable that reaches the base only hanging in a
    shallow U (its lowest point 1.4 m below the sea). From that cable Newton converges;
    without it the length continuation carries the 20.7 km solution out to 23 km and lands
    on the same state. The lowest element leaves the base almost horizontally, just above
    the sea; started from its answer the solver takes no step. The balloon lies within the
    discretisation error of the continuous cable's (2.5 m at N = 50, order 2: slow test)."""
    sc = _sea_skimming()
    model = build_model(sc)
    st = solve_steady(model)
    assert st.converged, st.message
    assert st.start == "cable"
    net = model.static_forces(st.q, model.wind_field.without_gusts())
    assert np.max(np.abs(net)) < 1e-10 * st.force_scale
    assert np.all(st.tension > 0.0)
    assert st.positions[1:, 2].min() > 0.0  # no node below the sea ...
    base_angle = math.degrees(math.atan2(st.positions[1, 2], st.positions[1, 0]))
    assert 0.0 < base_angle < 10.0  # ... but the first element nearly on it
    cable = solve_cable(sc, hanging=True)
    assert cable.converged and -5.0 < cable.min_altitude < 0.0
    assert np.linalg.norm(st.positions[-1] - cable.balloon_position) < 5.0
    continued = solve_steady(model, cable_guess=False)
    assert continued.converged and continued.start == "shorter"
    np.testing.assert_allclose(continued.positions, st.positions, rtol=0, atol=1e-6)
    again = solve_steady(model, st.q)
    assert again.converged and again.iterations == 0 and again.start == "given"


@pytest.mark.slow
def test_23_km_tether_converges_to_the_continuous_cable_at_second_order():
    """N = 50, 100, 200 from the default start: the balloon's distance to the continuous
    cable's falls as 1/N^2 (measured 2.51, 0.79, 0.16 m: order 1.98 over the range)."""
    cable = solve_cable(_sea_skimming(), hanging=True)
    errors = []
    for n in (50, 100, 200):
        st = solve_steady(build_model(_sea_skimming(n)))
        assert st.converged, st.message
        errors.append(float(np.linalg.norm(st.positions[-1] - cable.balloon_position)))
    assert errors[0] > errors[1] > errors[2]
    assert math.log(errors[0] / errors[2]) / math.log(4.0) == pytest.approx(2.0, abs=0.15)


def test_steady_command_starts_from_a_file_and_takes_an_iteration_budget(capsys, tmp_path):
    coarse = tmp_path / "coarse.nc"
    assert main(["steady", "lab-balloon", "--set", "tether.elements=6", "--out", str(coarse)]) == 0
    capsys.readouterr()
    code = main(["steady", "lab-balloon", "--set", "tether.elements=12", "--initial", str(coarse),
                 "--max-iterations", "20", "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["converged"] is True and "from the given start" in doc["message"]
    assert len(doc["top_force_N"]) == 3 and len(doc["base_force_N"]) == 3
    assert main(["steady", "lab-balloon", "--max-iterations", "0"]) == 2
    assert "--max-iterations = 0" in capsys.readouterr().err
    assert main(["steady", "lab-balloon", "--initial", str(tmp_path / "missing.nc")]) == 2
    err = capsys.readouterr().err
    assert "--initial" in err and "no such file" in err and "Traceback" not in err
    garbage = tmp_path / "garbage.nc"
    garbage.write_text("secret text, not netCDF")
    assert main(["steady", "lab-balloon", "--initial", str(garbage)]) == 2
    err = capsys.readouterr().err
    assert "not a readable netCDF file" in err and "secret" not in err
