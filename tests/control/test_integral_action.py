"""Integral action (station keeping) for both ship inputs: exact rejection of a constant
disturbance, the rank condition, anti-windup, and the 2 h whole-profile step on the nonlinear
model (thrust input; motion input through the DP loop)."""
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
    assert "2 integrators" in str(err.value) and "1 control inputs" in str(err.value)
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


def _step_settles(elements: int | None, ship_input: str = "thrust") -> dict:
    """vhatb-step (+5 m/s over the whole profile from 60 s) for 2 h with the scenario's
    controller (integral action on by default) and the given ship input: the settling figures
    and, for the motion input, the largest commanded reference acceleration and speed."""
    from tetherdyn.control.closed_loop import controller_for
    from tetherdyn.control.run_scenario import run
    from tetherdyn.model.build import build_model
    from tetherdyn.scenarios.loader import load_scenario

    over = {"simulation.duration": 7200.0, "base.ship.input": ship_input}
    if elements is not None:
        over["tether.elements"] = elements
    sc = load_scenario("vhatb-step", over)
    assert sc.control.integral.enabled
    model = build_model(sc)
    ctl = controller_for(sc, model)
    assert ctl.integrators is not None
    result = run(sc, model=model, controller=ctl)
    ds = result.dataset
    t = ds["time"].values
    pos = ds["position"].values[:, 0, :2] - ds["position"].values[0, 0, :2]
    disp = np.hypot(pos[:, 0], pos[:, 1])
    vel = ds["velocity"].values[:, 0, :2]
    dz = ds["balloon_altitude"].values - ds["balloon_altitude"].values[0]
    last20, last30 = t >= t[-1] - 1200.0, t >= t[-1] - 1800.0
    out = {"peak_displacement_m": disp.max(), "final_displacement_m": disp[-1],
           "last20_max_speed_m_s": np.hypot(vel[last20, 0], vel[last20, 1]).max(),
           "last20_drift_m_s": (disp[-1] - disp[last20][0]) / 1200.0,
           "last30_displacement_start_m": disp[last30][0], "last30_displacement_max_m": disp[last30].max(),
           "peak_altitude_m": np.abs(dz).max(), "final_altitude_m": dz[-1],
           "last30_altitude_range_m": np.ptp(dz[last30]),
           **{k: result.summary[k] for k in ("ship_thrust_fraction", "ship_speed_fraction",
                                             "ship_acceleration_fraction", "control_updates_limited")}}
    if ship_input == "motion":  # the reference at the end of each interval, as commanded
        from tetherdyn.control.motion import reference_at

        refs = np.array(ctl.log["reference"])
        ship = model.ship_props
        assert ship.mass_surge == 0.0  # isotropic: M_s = ship.mass on both axes
        pull = ds["base_force"].values[:, :2]
        out["dp_offset_m"] = reference_at(refs[-1], t[-1])[:2] - ds["position"].values[-1, 0, :2]
        out["dp_static_error_m"] = -(pull[-1] - pull[0]) / (ship.mass * ship.omega**2)
        out["reference_acceleration_fraction"] = np.abs(refs[:, 5:7]).max() / sc.base.ship.max_acceleration
        out["reference_speed_fraction"] = (np.abs(refs[:, 3:5] + sc.control.interval * refs[:, 5:7]).max()
                                           / sc.base.ship.max_speed)
    print(f"\nvhatb-step {ship_input} N={elements or sc.tether.elements}, 7200 s: {out}")
    return out


def _assert_settled(s: dict) -> None:
    assert s["peak_displacement_m"] < 1000.0  # bounded (the proportional LQR: 6.8 km and moving)
    assert s["final_displacement_m"] < 0.02 * s["peak_displacement_m"]  # back at the station
    assert s["last20_max_speed_m_s"] < 0.01  # no drift
    assert s["last30_displacement_max_m"] <= s["last30_displacement_start_m"] + 1.0  # not growing
    assert s["last30_altitude_range_m"] < 0.5  # the altitude has settled...
    assert s["final_altitude_m"] < 0.0 and s["peak_altitude_m"] < 1.2 * abs(s["final_altitude_m"])
    assert s["ship_thrust_fraction"] <= 1.0


def _assert_within_dp_limits(s: dict) -> None:
    """The motion input: the reference within its limits as commanded, the ship following it
    within the speed and acceleration limits."""
    assert s["control_updates_limited"] > 0  # the limits were reached
    for key in ("reference_acceleration_fraction", "reference_speed_fraction"):
        assert s[key] <= 1.0 + 1e-12
    assert s["ship_speed_fraction"] <= 1.0 and s["ship_acceleration_fraction"] <= 1.0
    # at rest the DP loop (no integral of its own) balances the pull's change dF with its
    # stiffness: the integrators hold the reference off the ship by -dF / (M_s omega^2)
    # (to the ship's residual motion, ~1e-4 m/s, through the loop's damping 2 zeta omega M_s)
    assert abs(s["dp_static_error_m"][0]) > 0.5
    np.testing.assert_allclose(s["dp_offset_m"], s["dp_static_error_m"], rtol=1e-3, atol=1e-6)


def test_step_settles_small():
    _assert_settled(_step_settles(10))


@pytest.mark.slow
def test_step_settles_as_shipped():
    _assert_settled(_step_settles(None))


def test_motion_step_settles_small():
    s = _step_settles(10, "motion")
    _assert_settled(s)
    _assert_within_dp_limits(s)


@pytest.mark.slow
def test_motion_step_settles_as_shipped():
    s = _step_settles(None, "motion")
    _assert_settled(s)
    _assert_within_dp_limits(s)


# -- the motion input: the DP reference's acceleration commanded (control/motion.py) ------------

DP_MASS, DP_DAMPING, DP_OMEGA, DP_ZETA = 2000.0, 200.0, 0.5, 0.8
MOTION_WEIGHTS = {"ship_displacement": 1.0, "ship_speed": 0.5}
POSITION_STATES = ["node0.x", "node0.y", "node0.vx", "node0.vy"]


def dp_ship():
    """A ship of mass m on water (c x') in a DP loop, m x'' = -c x' + m (a + omega^2 (r - x)
    + 2 zeta omega (v - x')) + d, r' = v, v' = a, per horizontal axis (physics/ship.py with
    M_s = m): states node0.(x, y, vx, vy), ship_ref.(x, y, vx, vy); inputs accel_x, accel_y
    [m/s^2] and the disturbance forces d_x, d_y [N]; outputs ship_x, ship_y."""
    w2, c2 = DP_OMEGA**2, 2.0 * DP_ZETA * DP_OMEGA
    A = np.zeros((8, 8))
    A[0:2, 2:4] = A[4:6, 6:8] = np.eye(2)
    A[2:4, 0:2], A[2:4, 4:6] = -w2 * np.eye(2), w2 * np.eye(2)
    A[2:4, 2:4], A[2:4, 6:8] = -(DP_DAMPING / DP_MASS + c2) * np.eye(2), c2 * np.eye(2)
    B = np.zeros((8, 4))
    B[2:4, 0:2] = B[6:8, 0:2] = np.eye(2)
    B[2:4, 2:4] = np.eye(2) / DP_MASS
    C = np.zeros((2, 8))
    C[:, 0:2] = np.eye(2)
    lm = toy_model(A, B, C, np.zeros((2, 4)), POSITION_STATES + ["ship_ref.x", "ship_ref.y", "ship_ref.vx",
                                                                "ship_ref.vy"],
                   ["accel_x", "accel_y", "wind_x_full", "wind_y_full"], ["ship_x", "ship_y"], 2)
    lm.input_units = ["m/s^2", "m/s^2", "N", "N"]
    return lm


class _DpShip:
    """What a MotionController needs of a model: the DP reference it sets, the bias thrust."""

    reference = np.zeros(7)
    thrust = np.zeros(3)

    def __init__(self):
        self.reference, self.thrust = np.zeros(7), np.zeros(3)

    @staticmethod
    def state_names():
        return list(POSITION_STATES)


def motion_run(design, d, steps, dt=0.2, limits=None):
    """The MotionController of ``design`` on :func:`dp_ship` under the constant force d [N]
    (2,), the plant advanced exactly over each interval (the reference acceleration held):
    the final plant state [x, y, vx, vy, r_ref, v_ref] and the controller."""
    from tetherdyn.control.closed_loop import ShipLimits
    from tetherdyn.control.motion import motion_controller, reference_at

    lm = dp_ship()
    plant = SampledPlant.from_linear_model(lm, dt)
    limits = limits or ShipLimits(max_thrust=1e12, max_speed=1e3, max_acceleration=1e3)
    model = _DpShip()
    ctl = motion_controller(design, model, limits, dt, np.arange(4), np.zeros(8), np.zeros(3), False)
    z, mismatch = np.zeros(8), 0.0
    for k in range(steps):
        ctl.thrust(k * dt, z[:4])
        a = model.reference[5:7]
        z = plant.Phi @ z + plant.Gamma_u @ a + plant.Gamma_w[:, :2] @ d
        mismatch = max(mismatch, np.abs(z[4:] - reference_at(model.reference, (k + 1) * dt)).max())
    assert mismatch < 1e-9  # the plant's reference is the one the controller set, advanced
    return z, ctl


def test_motion_integral_action_rejects_a_constant_force_exactly():
    """Proportional: the closed-form offset X = (K_x + K_r)^-1 K_r D / (m omega^2) (steady: a = 0,
    v_ref = 0, omega^2 (r - x) m = -D); with the integrators X = 0 and the reference upwind by
    the DP loop's static error, r = -D / (m omega^2), whatever the gains."""
    lm = dp_ship()
    d = np.array([300.0, -120.0])
    static = d / (DP_MASS * DP_OMEGA**2)  # m, the DP loop's own offset under d
    p_only = design_lqr(lm, MOTION_WEIGHTS, max_thrust=0.05)
    z_p, _ = motion_run(p_only, d, 2000)
    Kx, Kr = p_only.K[:, 0:2], p_only.K[:, 4:6]
    np.testing.assert_allclose(z_p[:2], np.linalg.solve(Kx + Kr, Kr @ static), rtol=1e-9)
    assert np.all(np.abs(z_p[:2]) > 0.1 * np.abs(static))  # a real offset to remove
    design = design_integral_lqr(lm, MOTION_WEIGHTS, IntegralAction(outputs=["ship_x", "ship_y"],
                                                                    allowance=5.0), max_thrust=0.05)
    z, ctl = motion_run(design, d, 2000)
    assert ctl.integrators is not None and not np.array(ctl.log["limited"]).any()
    assert np.max(np.abs(z[:2])) < 1e-10 * np.max(np.abs(z_p[:2]))  # back at the station
    np.testing.assert_allclose(z[4:6], -static, rtol=1e-10)  # the reference holds the ship there
    assert np.max(np.abs(np.concatenate([z[2:4], z[6:8], ctl.log["applied"][-1]]))) < 1e-12
    station = np.array([3.0, -2.0])  # a commanded station: the ship goes there, the reference too
    moved = design_integral_lqr(lm, MOTION_WEIGHTS, IntegralAction(
        outputs=["ship_x", "ship_y"], allowance=5.0, station=list(station)), max_thrust=0.05)
    z, _ = motion_run(moved, d, 2000)
    np.testing.assert_allclose(z[:2], station, rtol=0.0, atol=1e-10)
    np.testing.assert_allclose(z[4:6], station - static, rtol=1e-10)


def test_motion_anti_windup_under_the_reference_limits():
    """Acceleration and speed limits that bind for most of the transient: without anti-windup
    the integrators keep the loop on its limits (a limit cycle, no rest); back-calculation
    (tracking time below the loop's time scale) and conditional integration settle exactly,
    with every command inside the limits."""
    from tetherdyn.control.closed_loop import ShipLimits

    lm = dp_ship()
    d = np.array([300.0, -120.0])
    limits = ShipLimits(max_thrust=1e12, max_speed=0.01, max_acceleration=0.0005)
    runs = {}
    for rule, tracking in (("none", 30.0), ("back-calculation", 3.0), ("conditional", 30.0)):
        design = design_integral_lqr(lm, MOTION_WEIGHTS, IntegralAction(
            outputs=["ship_x", "ship_y"], allowance=5.0, anti_windup=rule, tracking_time=tracking),
            max_thrust=0.05)
        z, ctl = motion_run(design, d, 3000, limits=limits)
        limited = np.array(ctl.log["limited"]).any(axis=1)
        refs = np.array(ctl.log["reference"])
        assert np.abs(refs[:, 5:7]).max() <= limits.max_acceleration * (1 + 1e-12)
        assert np.abs(refs[:, 3:5] + 0.2 * refs[:, 5:7]).max() <= limits.max_speed * (1 + 1e-12)
        runs[rule] = (z, limited)
    z, limited = runs["none"]
    assert limited[-100:].all() and np.max(np.abs(z[:2])) > 1e-3  # wound up: still on its limits
    for rule in ("back-calculation", "conditional"):
        z, limited = runs[rule]
        assert limited.sum() > 100 and not limited[-1500:].any()  # the limits bound, then let go
        assert np.max(np.abs(z[:2])) < 1e-12
        np.testing.assert_allclose(z[4:6], -d / (DP_MASS * DP_OMEGA**2), rtol=1e-10)
