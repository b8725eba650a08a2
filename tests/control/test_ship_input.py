"""The ship's input models (base.ship.input): anisotropic thrust and motion through a DP loop.

- equal surge and sway values reproduce the isotropic ship bit for bit;
- the closed-form linear model equals the numerical one on the ship's rows and inputs;
- a zero gain reproduces each input's open loop;
- the DP loop's bandwidth -> infinity converges to the prescribed-motion (kinematic) base.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from scenario_factory import tethered_balloon
from tetherdyn.control.closed_loop import ShipLimits, controller_from_design, set_point
from tetherdyn.control.design import design_for_scenario
from tetherdyn.control.motion import MotionController
from tetherdyn.errors import ScenarioError
from tetherdyn.model.build import build_model
from tetherdyn.numerics.jacobian import analytic_jacobian_work, force_blocks
from tetherdyn.scenarios.schema.scenario import Scenario
from tetherdyn.solvers.linearize import linearize
from tetherdyn.solvers.simulate import simulate
from tetherdyn.solvers.steady import solve_steady

SHIP = {"mass": 2000.0, "added_mass": 500.0, "linear_damping": 200.0, "quadratic_damping": 100.0,
        "max_thrust": 350.0, "max_speed": 0.3, "max_acceleration": 0.02}
ANISO = {"surge_added_mass": 100.0, "surge_linear_damping": 60.0, "surge_quadratic_damping": 20.0,
         "surge_max_thrust": 500.0, "heading_deg": 25.0}


def ship_case(duration=40.0, gust=True, **ship):
    """The 100 m test balloon on a light ship in a 5 m/s wind, an in-plane gust at 10 s."""
    env = {"wind": {"profile": "uniform", "speed": 5.0}}
    if gust:
        env["gusts"] = [{"axis": "x", "amplitude": 2.0, "start": 10.0, "duration": 20.0}]
    return tethered_balloon(
        environment=env, balloon={"drag_coefficient": 0.5}, tether={"drag_coefficient": 1.2},
        base={"kind": "ship", "ship": {**SHIP, **ship}},
        control={"interval": 1.0, "weights": {"altitude": 0.01, "ship_displacement": 1.0,
                                              "ship_speed": 0.1, "effort": 0.01}},
        simulation={"duration": duration, "output_interval": 0.25, "solver": "dop853",
                    "rtol": 1e-9, "atol_position": 1e-10})


def equal_axes(heading):
    return {"surge_added_mass": SHIP["added_mass"], "surge_linear_damping": SHIP["linear_damping"],
            "surge_quadratic_damping": SHIP["quadratic_damping"],
            "surge_max_thrust": SHIP["max_thrust"], "heading_deg": heading}


@pytest.mark.parametrize("heading", [0.0, 37.0])
def test_equal_axes_are_the_isotropic_ship_bit_for_bit(heading):
    iso, eq = build_model(ship_case()), build_model(ship_case(**equal_axes(heading)))
    st = solve_steady(iso)
    rng = np.random.default_rng(3)
    for model in (iso, eq):
        model.thrust[:] = st.thrust
    for _ in range(3):
        y = st.state + 1e-2 * rng.standard_normal(st.state.size)
        np.testing.assert_array_equal(iso.rhs(5.0, y), eq.rhs(5.0, y))
        blocks = []
        for model in (iso, eq):
            work = analytic_jacobian_work(model.n_nodes, model.n_dof, 1, 0)
            force_blocks(5.0, y, model.kernel_args(), 1, work)
            blocks.append(work.blk_v.copy())
        np.testing.assert_array_equal(*blocks)


def test_equal_axes_reproduce_the_isotropic_closed_loop_bit_for_bit():
    """Heading 0: the body axes are the world axes, limits and all."""
    runs = []
    for sc in (ship_case(), ship_case(**equal_axes(0.0))):
        lm, design = design_for_scenario(sc)
        model = build_model(sc)
        ctl = controller_from_design(design, model, ShipLimits.from_scenario(sc), 1.0)
        runs.append(simulate(sc, model=model, y0=design.x0, controller=ctl).dataset)
        assert np.array(ctl.log["limited"]).any()  # the thrust limits are exercised
    for var in ("position", "tension", "thrust"):
        np.testing.assert_array_equal(runs[0][var].values, runs[1][var].values)


@pytest.mark.parametrize("ship", [ANISO, {"input": "motion"}, {"input": "motion", **ANISO}],
                         ids=["anisotropic", "motion", "motion-anisotropic"])
def test_closed_form_linear_model_equals_the_numerical_one(ship):
    sc = ship_case(**ship)
    a, b = (linearize(build_model(sc), m) for m in ("numerical", "closed-form"))
    assert a.state_names == b.state_names and a.input_names == b.input_names
    n = a.n_dof
    ship_rows = [a.state_names.index(s) for s in ("node0.vx", "node0.vy")]
    for M in ("A", "B"):
        x, y = getattr(a, M), getattr(b, M)
        scale = np.abs(y[ship_rows]).max()
        np.testing.assert_allclose(x[ship_rows], y[ship_rows], atol=1e-6 * scale)
        np.testing.assert_allclose(x, y, atol=1e-6 * np.abs(y).max())
    if ship.get("input") == "motion":  # the reference states and the acceleration input
        assert a.state_names[2 * n:] == ["ship_ref.x", "ship_ref.y", "ship_ref.vx", "ship_ref.vy"]
        assert a.input_names[:2] == ["accel_x", "accel_y"] and a.input_units[0] == "m/s^2"
        np.testing.assert_array_equal(b.B[2 * n + 2:, :2], np.eye(2))
        np.testing.assert_array_equal(b.A[2 * n:2 * n + 2, 2 * n + 2:], np.eye(2))
        # the DP stiffness omega^2 M_s on the ship's own row
        m = build_model(sc)
        hx = math.cos(math.radians(ship.get("heading_deg", 0.0)))
        ms = m.ship_props.mass + m.ship_props.mass_surge * hx**2
        assert b.K[0, 0] > m.ship_props.omega ** 2 * ms * 0.999


def test_anisotropic_mass_in_the_linear_model():
    lm = linearize(build_model(ship_case(**ANISO)), "closed-form")
    h = np.array([math.cos(math.radians(25.0)), math.sin(math.radians(25.0))])
    iso = linearize(build_model(ship_case()), "closed-form")
    np.testing.assert_allclose(lm.M[:2, :2] - iso.M[:2, :2], (100.0 - 500.0) * np.outer(h, h),
                               atol=1e-9)


class Hold:
    """No feedback: the steady thrust held (the motion input's DP reference stays at the
    station), updated on the same 1 s grid as a controller (same integration segments)."""

    interval = 1.0

    def __init__(self, thrust):
        self._thrust = thrust.copy()

    def thrust(self, t, y):
        return self._thrust.copy()


@pytest.mark.parametrize("ship", [{}, {"input": "motion"}], ids=["thrust", "motion"])
def test_zero_gain_reproduces_the_open_loop(ship):
    """K = 0 (and no integrators) through the controller: bit for bit the run without one
    (thrust: the steady thrust held; motion: the DP loop holding the ship at its station)."""
    sc = ship_case(duration=20.0, **ship)
    lm, design = design_for_scenario(sc)
    model = build_model(sc)
    st = solve_steady(model)
    x0, u0 = set_point(design, model, st)
    ctl = controller_from_design(design, model, ShipLimits.from_scenario(sc), 1.0, x0=x0, u0=u0,
                                 open_loop=True)
    assert not ctl.K.any()
    assert design.integral is not None and ctl.integrators is None  # integral action off too
    assert isinstance(ctl, MotionController) == (ship.get("input") == "motion")
    closed = simulate(sc, model=model, y0=st.state, controller=ctl).dataset
    free = simulate(sc, y0=st.state, controller=Hold(st.thrust)).dataset
    for var in ("position", "tension"):
        np.testing.assert_array_equal(closed[var].values, free[var].values)
    moved = np.abs(free["position"].values[:, 0, 0] - free["position"].values[0, 0, 0]).max()
    assert moved > 1e-3  # the gust moves the ship: the comparison is not trivially at rest


class FollowHarmonic:
    """Sets the DP reference to a harmonic motion every ``interval`` s (its position,
    velocity and acceleration at t_k; piecewise-quadratic reference)."""

    def __init__(self, model, bias, x0, amp, period, interval=0.05):
        self.model, self.bias, self.x0 = model, bias, x0
        self.amp, self.om, self.interval = amp, 2 * math.pi / period, interval

    def thrust(self, t, y):
        c, s = math.cos(self.om * t), math.sin(self.om * t)
        self.model.reference[:] = [t, self.x0 + self.amp * (1 - c), 0.0, self.amp * self.om * s, 0.0,
                                   self.amp * self.om**2 * c, 0.0]
        return self.bias


def test_dp_bandwidth_converges_to_the_prescribed_base():
    """x_ship = x0 + A (1 - cos(2 pi t / T)) prescribed, and the same motion as the DP
    reference: the tether's response converges as the DP bandwidth grows (error ~ 1/omega^2,
    the loop's stiffness M omega^2 against the tether's pull)."""
    amp, period = 2.0, 20.0
    sc = ship_case(duration=30.0, gust=False)
    st = solve_steady(build_model(sc))
    x0 = float(st.state[0])
    pres = Scenario.model_validate({**sc.model_dump(exclude_none=True, exclude={"control"}),
                                    "base": {"kind": "prescribed", "position": [x0, 0.0, 0.0],
                                             "motion": {"kind": "harmonic", "amplitude": [amp, 0, 0],
                                                        "period": period, "phase_deg": -90.0}}})
    ref = simulate(pres).dataset
    errors = []
    for omega in (1.0, 4.0, 16.0):
        s = ship_case(duration=30.0, gust=False, input="motion", max_thrust=1e9,
                      dp={"natural_frequency": omega, "damping_ratio": 1.0})
        model = build_model(s)
        ctl = FollowHarmonic(model, st.thrust.copy(), x0, amp, period)
        ds = simulate(s, model=model, y0=st.state, controller=ctl).dataset
        errors.append(np.abs(ds["tension"].values - ref["tension"].values).max()
                      / np.abs(ref["tension"].values[:, 0] - ref["tension"].values[0, 0]).max())
    assert errors[0] > errors[1] > errors[2]
    assert errors[1] / errors[2] > 8.0  # ~16 for 1/omega^2
    assert errors[2] < 0.01


def test_bad_ship_input_names_key_value_and_allowed():
    with pytest.raises(Exception) as exc:
        ship_case(input="velocity")
    text = str(exc.value)
    assert "input" in text and "velocity" in text and "thrust" in text and "motion" in text


@pytest.mark.slow
@pytest.mark.parametrize("ship", [ANISO, {"input": "motion"}], ids=["anisotropic", "motion"])
def test_lqr_robustness_and_tradeoff_run_for_both_inputs(ship):
    from tetherdyn.control.lqr import input_allowance
    from tetherdyn.control.robustness import robustness_table
    from tetherdyn.control.tradeoff import tradeoff_table

    sc = ship_case(**ship)
    lm, design = design_for_scenario(sc)
    assert design.max_real_pole < 0.0
    motion = ship.get("input") == "motion"
    assert design.control_names == (["accel_x", "accel_y"] if motion else ["thrust_x", "thrust_y"])
    allowance = input_allowance(sc.base.ship)
    assert allowance == (SHIP["max_acceleration"] if motion else SHIP["max_thrust"])
    # continuous-time figures only: the 100 m test tether's fastest modes (~200 rad/s) make
    # its sampled loop at 1 s meaningless (the vhatb plant's is checked in docs/control.md)
    rows = robustness_table(sc, design, cases=[("balloon Cd", "balloon.drag_coefficient", "set", [0.4])])
    assert len(rows) == 2 and all(r["max_real_pole"] < 0.0 and r["disk_margin"] > 1.0 for r in rows)
    trade = tradeoff_table(lm, sc.control.weights, max_thrust=allowance, sweeps={"effort": [1.0, 10.0]})
    assert trade[0]["gain_norm"] > trade[1]["gain_norm"]
    assert all(r["max_real_pole"] < 0.0 and r["simultaneous_disk_margin"] > 1.0 for r in trade)


def test_a_motion_gain_file_fits_only_a_motion_ship(tmp_path):
    from tetherdyn.control.design_io import check_fits, load_design, save_design
    from tetherdyn.scenarios.loader import scenario_to_toml

    sc = ship_case(input="motion")
    _, design = design_for_scenario(sc)
    path = tmp_path / "K.nc"
    save_design(design, path, scenario_to_toml(sc))
    loaded, toml = load_design(path)
    check_fits(loaded, toml, sc, build_model(sc), path)
    assert loaded.control_names == ["accel_x", "accel_y"]
    # the integrators come back with the gain and drive the DP reference
    np.testing.assert_array_equal(loaded.integral.Ki, design.integral.Ki)
    ctl = controller_from_design(loaded, build_model(sc), ShipLimits.from_scenario(sc), 1.0)
    assert isinstance(ctl, MotionController) and ctl.integrators is not None
    with pytest.raises(ScenarioError, match="does not fit"):
        check_fits(loaded, toml, ship_case(), build_model(ship_case()), path)
