"""Integral action (station keeping): exact rejection of a constant disturbance, the rank
condition, anti-windup, and the 2 h whole-profile step on the nonlinear model."""
from __future__ import annotations

import numpy as np
import pytest
from test_lqr import toy_model

from tetherdyn.control.integral import (
    IntegralGains,
    Integrators,
    augmented_sampled,
    design_integral_lqr,
    rank_problem,
    translated_state,
)
from tetherdyn.control.lqr import design_lqr
from tetherdyn.control.performance import SampledPlant
from tetherdyn.errors import ScenarioError
from tetherdyn.scenarios.schema.control import IntegralAction

WEIGHTS = {"ship_displacement": 1.0, "ship_speed": 1.0, "thrust": 1.0}


def pushed_ship(mass=5.0, damping=2.0):
    """m x'' = -c x' + u + d: states node0.x, node0.vx; inputs thrust_x (control) and a
    disturbance force d (the column named wind_x_full); outputs ship_x, balloon_altitude = 0."""
    A = np.array([[0.0, 1.0], [0.0, -damping / mass]])
    B = np.array([[0.0, 0.0], [1.0 / mass, 1.0 / mass]])
    C = np.array([[1.0, 0.0], [0.0, 0.0]])
    return toy_model(A, B, C, np.zeros((2, 2)), ["node0.x", "node0.vx"], ["thrust_x", "wind_x_full"],
                     ["ship_x", "balloon_altitude"], 1)


def sampled_run(lm, design, d: float, steps: int, dt: float = 0.5, integrators=None):
    """Sampled loop u_k = -K x_k (- K_i xi_k) under a constant disturbance force d [N]."""
    plant = SampledPlant.from_linear_model(lm, dt)
    x = np.zeros(2)
    for _ in range(steps):
        u = -design.K @ x + (integrators.feedback() if integrators is not None else 0.0)
        if integrators is not None:
            integrators.update(x, u, u)
        x = plant.Phi @ x + plant.Gamma_u @ u + plant.Gamma_w[:, 0] * d
    return x, u


def test_integral_action_rejects_a_constant_force_exactly():
    lm = pushed_ship()
    d = 3.0
    p_only = design_lqr(lm, WEIGHTS)
    x_p, _ = sampled_run(lm, p_only, d, 4000)
    # proportional law: the static offset of the closed form, (k_x) x = d (velocity zero)
    assert x_p[0] == pytest.approx(d / p_only.K[0, 0], rel=1e-9) and abs(x_p[0]) > 0.1
    design = design_integral_lqr(lm, WEIGHTS, IntegralAction(outputs=["ship_x"], allowance=2.0))
    dt = 0.5
    plant = SampledPlant.from_linear_model(lm, dt)
    Pa, Ga = augmented_sampled(plant.Phi, plant.Gamma_u, design.integral.Ci, dt)
    Ka = np.hstack([design.K, design.integral.Ki])
    assert np.max(np.abs(np.linalg.eigvals(Pa - Ga @ Ka))) < 1.0  # the loop as implemented is stable
    ints = Integrators(design.integral, design.integral.Ci, dt)
    x, u = sampled_run(lm, design, d, 4000, dt, ints)
    assert abs(x[0]) < 1e-10 * abs(x_p[0]) and abs(x[1]) < 1e-12  # zero steady-state error
    assert u[0] == pytest.approx(-d, rel=1e-10)  # the thrust balances the force
    assert ints.feedback()[0] - design.K[0] @ x == pytest.approx(-d, rel=1e-10)


def test_rank_condition_refuses_outputs_no_steady_input_holds():
    lm = pushed_ship()
    with pytest.raises(ScenarioError) as err:  # two integrators, one input
        design_integral_lqr(lm, WEIGHTS, IntegralAction(outputs=["ship_x", "balloon_altitude"]))
    assert "2 integrators" in str(err.value) and "1 thrust inputs" in str(err.value)
    # the altitude here does not depend on where the ship is (translation invariance)
    A, B = np.asarray(lm.A), np.asarray(lm.B)[:, :1]
    why = rank_problem(A, B, np.array([[0.0, 0.0]]), ["balloon_altitude"])
    assert why is not None and "steady altitude" in why
    assert rank_problem(A, B, np.array([[1.0, 0.0]]), ["ship_x"]) is None


def _gains(anti_windup: str) -> IntegralGains:
    return IntegralGains(Ki=np.array([[2.0, 0.0], [0.0, 4.0]]), Ci=np.eye(2), outputs=["ship_x", "ship_y"],
                         station=np.zeros(2), allowance=1.0, anti_windup=anti_windup, tracking_time=10.0)


def test_anti_windup_rules():
    dx = np.array([1.0, -2.0])
    commanded, applied = np.array([5.0, -1.0]), np.array([3.0, -1.0])  # x cut by 2 N
    free = Integrators(_gains("none"), np.eye(2), 0.5)
    free.update(dx, commanded, applied)
    np.testing.assert_allclose(free.xi, 0.5 * dx, rtol=1e-15)
    frozen = Integrators(_gains("conditional"), np.eye(2), 0.5)
    frozen.update(dx, commanded, applied)
    np.testing.assert_array_equal(frozen.xi, 0.0)
    frozen.update(dx, applied, applied)  # nothing cut: integrates again
    np.testing.assert_allclose(frozen.xi, 0.5 * dx, rtol=1e-15)
    back = Integrators(_gains("back-calculation"), np.eye(2), 0.5)
    back.update(dx, commanded, applied)
    # the integrator thrust -K_i xi moves toward the applied thrust by dt/T_t of the cut
    np.testing.assert_allclose(back.feedback() - free.feedback(), -(0.5 / 10.0) * (commanded - applied),
                               atol=1e-15)


def test_station_is_a_translation_of_the_set_point():
    names = ["node0.x", "node0.y", "node1.x", "node1.z", "node0.vx", "node1.vz"]
    x0 = np.arange(6.0)
    np.testing.assert_array_equal(translated_state(x0, names, [10.0, -5.0]),
                                  [10.0, -4.0, 12.0, 3.0, 4.0, 5.0])


def _step_settles(elements: int | None) -> dict:
    """vhatb-step (+5 m/s over the whole profile from 60 s) for 2 h with the scenario's
    controller (integral action on by default): the settling figures."""
    from tetherdyn.control.run_scenario import run
    from tetherdyn.scenarios.loader import load_scenario

    over = {"simulation.duration": 7200.0}
    if elements is not None:
        over["tether.elements"] = elements
    sc = load_scenario("vhatb-step", over)
    assert sc.control.integral.enabled
    result = run(sc)
    ds = result.dataset
    t = ds["time"].values
    pos = ds["position"].values[:, 0, :2] - ds["position"].values[0, 0, :2]
    disp = np.hypot(pos[:, 0], pos[:, 1])
    vel = ds["velocity"].values[:, 0, :2]
    dz = ds["balloon_altitude"].values - ds["balloon_altitude"].values[0]
    last20, last30 = t >= t[-1] - 1200.0, t >= t[-1] - 1800.0
    out = {"peak_displacement_m": disp.max(), "final_displacement_m": disp[-1],
           "last20_max_speed_m_s": np.hypot(vel[last20, 0], vel[last20, 1]).max(),
           "last30_displacement_start_m": disp[last30][0], "last30_displacement_max_m": disp[last30].max(),
           "peak_altitude_m": np.abs(dz).max(), "final_altitude_m": dz[-1],
           "last30_altitude_range_m": np.ptp(dz[last30]),
           "thrust_fraction": result.summary["ship_thrust_fraction"]}
    print(f"\nvhatb-step N={elements or sc.tether.elements}, 7200 s: {out}")
    return out


def _assert_settled(s: dict) -> None:
    assert s["peak_displacement_m"] < 1000.0  # bounded (the proportional LQR: 6.8 km and moving)
    assert s["final_displacement_m"] < 0.02 * s["peak_displacement_m"]  # back at the station
    assert s["last20_max_speed_m_s"] < 0.01  # no drift
    assert s["last30_displacement_max_m"] <= s["last30_displacement_start_m"] + 1.0  # not growing
    assert s["last30_altitude_range_m"] < 0.5  # the altitude has settled...
    assert s["final_altitude_m"] < 0.0 and s["peak_altitude_m"] < 1.2 * abs(s["final_altitude_m"])
    assert s["thrust_fraction"] <= 1.0


def test_step_settles_small():
    _assert_settled(_step_settles(10))


@pytest.mark.slow
def test_step_settles_as_shipped():
    _assert_settled(_step_settles(None))
