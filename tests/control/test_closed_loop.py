"""The closed-loop controller: the law, the ship's limits, the practicality figures."""
from __future__ import annotations

import numpy as np
import pytest

from scenario_factory import tethered_balloon
from tetherdyn.control.closed_loop import (
    LqrController,
    ShipLimits,
    compare_open_closed,
    controller_from_design,
    limited_thrust,
    practicality,
    set_point,
)
from tetherdyn.control.design import design_for_scenario
from tetherdyn.model.build import build_model
from tetherdyn.solvers.simulate import simulate
from tetherdyn.solvers.steady import solve_steady

LIMITS = ShipLimits(max_thrust=100.0, max_speed=0.5, max_acceleration=0.1)


def test_limits_pass_a_feasible_command():
    u, cut = limited_thrust(np.array([10.0, -20.0]), np.array([5.0, 0.0]), np.zeros(2), 1000.0, LIMITS, 1.0)
    np.testing.assert_array_equal(u, [10.0, -20.0])
    assert not cut.any()


def test_thrust_limit():
    u, cut = limited_thrust(np.array([500.0, -500.0]), np.zeros(2), np.zeros(2), 1e6, LIMITS, 1.0)
    np.testing.assert_array_equal(u, [100.0, -100.0])
    assert cut.all()


def test_acceleration_limit_counts_the_external_force():
    """m = 500 kg, tether pull +30 N: a_max = 0.1 allows thrust in [-80, 20] N."""
    u, _ = limited_thrust(np.array([90.0, -90.0]), np.array([30.0, 30.0]), np.zeros(2), 500.0, LIMITS, 1.0)
    np.testing.assert_allclose(u, [20.0, -80.0])


def test_speed_limit_over_the_interval():
    """At 0.45 m/s of 0.5 allowed, dt = 1 s: a <= 0.05 m/s^2; beyond the limit: brake at a_max."""
    u, _ = limited_thrust(np.array([90.0, 0.0]), np.zeros(2), np.array([0.45, 0.0]), 500.0, LIMITS, 1.0)
    assert u[0] == pytest.approx(25.0)
    u, _ = limited_thrust(np.array([0.0, 0.0]), np.zeros(2), np.array([0.9, -0.9]), 500.0, LIMITS, 1.0)
    np.testing.assert_allclose(u, [-50.0, 50.0])  # -a_max m, +a_max m
    # the thrust limit wins over the acceleration the braking would want
    u, _ = limited_thrust(np.zeros(2), np.zeros(2), np.array([0.9, 0.0]), 5000.0, LIMITS, 1.0)
    assert u[0] == -100.0


def windy_ship(**ship):
    """The 100 m test balloon on a light ship in a 5 m/s wind, an in-plane gust at 10 s."""
    values = {"mass": 2000.0, "added_mass": 0.0, "linear_damping": 200.0, "quadratic_damping": 100.0,
              "max_thrust": 350.0, "max_speed": 0.3, "max_acceleration": 0.02, **ship}
    return tethered_balloon(
        environment={"wind": {"profile": "uniform", "speed": 5.0},
                     "gusts": [{"axis": "x", "amplitude": 2.0, "start": 10.0, "duration": 20.0}]},
        balloon={"drag_coefficient": 0.5}, tether={"drag_coefficient": 1.2},
        base={"kind": "ship", "ship": values},
        control={"interval": 1.0, "weights": {"altitude": 0.01, "ship_displacement": 1.0,
                                              "ship_speed": 0.1, "effort": 0.01}},
        simulation={"duration": 80.0, "output_interval": 0.25, "solver": "dop853", "rtol": 1e-9,
                    "atol_position": 1e-10})


@pytest.fixture(scope="module")
def windy():
    sc = windy_ship()
    lm, design = design_for_scenario(sc)
    return sc, lm, design


def test_law_is_steady_thrust_minus_gain_times_deviation(windy):
    sc, lm, design = windy
    model = build_model(sc)
    ctl = controller_from_design(design, model, ShipLimits(1e9, 1e9, 1e9), 1.0)
    rng = np.random.default_rng(1)
    y = design.x0 + 1e-3 * rng.standard_normal(design.x0.size)
    u = ctl.thrust(0.0, y)
    np.testing.assert_allclose(u[:2], design.u0 - design.K @ (y - design.x0), rtol=1e-12)
    assert u[2] == 0.0
    np.testing.assert_allclose(set_point(design, model, solve_steady(model))[1], lm.u0, rtol=1e-9)


def test_closed_loop_respects_the_ship_limits(windy):
    sc, lm, design = windy
    model = build_model(sc)
    limits = ShipLimits.from_scenario(sc)
    ctl = controller_from_design(design, model, limits, sc.control.interval)
    ds = simulate(sc, model=model, y0=design.x0, controller=ctl).dataset
    log = {k: np.array(v) for k, v in ctl.log.items()}
    assert np.any(log["limited"])  # the test must exercise the limits
    assert np.abs(ds["thrust"].values[:, :2]).max() <= limits.max_thrust
    assert np.abs(log["acceleration"]).max() <= limits.max_acceleration * (1 + 1e-12)
    assert np.abs(log["velocity"] + log["acceleration"] * sc.control.interval).max() <= limits.max_speed * (1 + 1e-12)
    summary = ctl.summary(ds)
    assert summary["ship_thrust_fraction"] <= 1.0
    assert summary["control_updates"] == len(log["time"]) == 80
    # between updates the external force F (tether pull + water) changes under the held
    # thrust, so the realised acceleration may pass the limit by at most max |F(t) - F(t_k)| / m
    t = ds["time"].values
    vel = ds["velocity"].values[:, 0, :2]
    c1, c2 = model.ship_props.linear, model.ship_props.quadratic
    force = ds["base_force"].values[:, :2] - (c1 + c2 * np.hypot(vel[:, 0], vel[:, 1]))[:, None] * vel
    # a sample at an update instant is recorded with the thrust held before it
    last_update = np.searchsorted(t, np.maximum(np.ceil(t - 1e-9) - 1.0, 0.0))
    drift = np.abs(force - force[last_update]).max() / model.node_mass[0]
    assert summary["ship_peak_acceleration_m_s2_x"] > limits.max_acceleration  # it does pass here
    assert max(summary["ship_peak_acceleration_m_s2_x"],
               summary["ship_peak_acceleration_m_s2_y"]) <= limits.max_acceleration + drift * (1 + 1e-9)


def test_practicality_acceleration_is_the_velocity_derivative(windy):
    sc, lm, design = windy
    model = build_model(sc)
    ctl = controller_from_design(design, model, ShipLimits.from_scenario(sc), 1.0)
    ds = simulate(sc, model=model, y0=design.x0, controller=ctl).dataset
    t = ds["time"].values
    v = ds["velocity"].values[:, 0, 0]
    # central differences over +-0.25 s inside a control interval (thrust constant there)
    mid = np.nonzero(np.isclose(t % 1.0, 0.5))[0]
    mid = mid[(mid > 0) & (mid < t.size - 1)]
    fd = (v[mid + 1] - v[mid - 1]) / (t[mid + 1] - t[mid - 1])
    c1, c2 = model.ship_props.linear, model.ship_props.quadratic
    vel = ds["velocity"].values[mid, 0, :2]
    water = -(c1 + c2 * np.hypot(vel[:, 0], vel[:, 1])) * vel[:, 0]
    acc = (ds["base_force"].values[mid, 0] + ds["thrust"].values[mid, 0] + water) / model.node_mass[0]
    scale = np.abs(acc).max()
    np.testing.assert_allclose(fd, acc, atol=2e-3 * scale)
    peaks = practicality(ds, model, design.x0, ShipLimits.from_scenario(sc))
    assert peaks["ship_peak_acceleration_m_s2_x"] >= np.abs(acc).max()


def test_open_loop_holds_the_steady_thrust(windy):
    sc, lm, design = windy
    model = build_model(sc)
    ctl = controller_from_design(design, model, ShipLimits.from_scenario(sc), 1.0, open_loop=True)
    assert isinstance(ctl, LqrController) and not ctl.K.any()
    ds = simulate(sc, model=model, y0=design.x0, controller=ctl, duration=20.0).dataset
    np.testing.assert_allclose(ds["thrust"].values[:, :2], np.tile(lm.u0, (ds.sizes["time"], 1)), rtol=1e-12)


def test_feedback_reduces_the_altitude_dip(windy):
    sc, lm, design = windy
    result = compare_open_closed(sc, design, interval=1.0)
    assert result["open"]["altitude_deviation_m"] > 0.0
    assert result["altitude_deviation_m_reduction_pct"] > 0.0
    assert "dataset" in result["closed"]
