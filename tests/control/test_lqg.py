"""LQG margins: Doyle's (1978) example of arbitrarily small margins, and loop-transfer
recovery bringing them back; the loop analysed is the running estimator's."""
from __future__ import annotations

import math

import numpy as np
import pytest

from tetherdyn.control.kalman import steady_kalman
from tetherdyn.control.lqg import (
    LqgDesign,
    closed_loop_radius,
    controller_matrices,
    lqg_loop,
    sampled_omega,
    state_feedback_loop,
)
from tetherdyn.control.margins import disk_margin
from tetherdyn.control.performance import SampledPlant
from tetherdyn.control.sensors import SensorSet

DT = 1e-3  # s: the sampled loop approximates Doyle's continuous one


class DoylePlant:
    """x' = [[1, 1], [0, 1]] x + [0; 1] u + [1; 1] w, y = [1, 0] x + v (Doyle 1978,
    'Guaranteed margins for LQG regulators', IEEE TAC 23(4), 756-757)."""

    A = np.array([[1.0, 1.0], [0.0, 1.0]])
    B = np.array([[0.0], [1.0]])
    n_control = 1


class Gain:  # the part of an LqrDesign the loop reads
    def __init__(self, K):
        self.K, self.integral, self.rolloff = K, None, None


def doyle_lqg(f: float, sigma: float, recovery: float = 0.0) -> LqgDesign:
    """LQR gain K = f [1, 1] (f = 2 + sqrt(4 + q) for Q = q [1 1; 1 1], R = 1) on Doyle's plant
    with a Kalman filter for process noise sigma [1 1; 1 1] (+ recovery^2 B B^T), V = 1,
    sampled at DT (W dt, V / dt) with no delay (the filtered estimate)."""
    plant = SampledPlant.from_linear_model(DoylePlant, DT)
    G = np.array([[1.0], [1.0]])
    Wc = sigma * G @ G.T + recovery**2 * DoylePlant.B @ DoylePlant.B.T
    C = np.array([[1.0, 0.0]])
    kf = steady_kalman(plant.Phi, C, Wc * DT, np.array([1.0 / math.sqrt(DT)]))
    sensors = SensorSet(["ship_position"], np.array([1.0]), np.array([1.0 / DT]), np.array([0.0]))
    return LqgDesign(design=Gain(f * np.array([[1.0, 1.0]])), sensors=sensors, Phi=plant.Phi,
                     Gamma=plant.Gamma_u,
                     C=C, H=np.eye(2), C_x=C, plant=plant, kalman=kf, delay=0, interval=DT)


def upper_gain_margin(L, hi: float = 10.0) -> float:
    """Smallest m > 1 at which m L closed by unit feedback goes unstable (bisection), or hi."""
    if closed_loop_radius(hi * L) < 1.0:
        return hi
    lo = 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if closed_loop_radius(mid * L) < 1.0 else (lo, mid)
    return 0.5 * (lo + hi)


def test_doyle_example_has_the_small_margin_of_the_closed_form():
    """Doyle's conditions for a gain m at the plant input: 1 + (1 - m) d f > 0, i.e. the loop
    goes unstable at m = 1 + 1/(d f) (d = 2 + sqrt(4 + sigma)) — arbitrarily close to 1."""
    q = sigma = 60.0
    f = d = 2.0 + math.sqrt(4.0 + q)
    lqg = doyle_lqg(f, sigma)
    assert lqg.kalman.M[0, 0] * (1.0 / DT) == pytest.approx(d, rel=0.02)  # Kalman-Bucy gain d [1; 1]
    L = lqg_loop(lqg)
    assert closed_loop_radius(L) < 1.0
    gm = upper_gain_margin(L)
    assert gm == pytest.approx(1.0 + 1.0 / (d * f), abs=2e-3)  # 1.01
    # the state-feedback loop on the same plant keeps the LQR's guarantee (upper margin infinite)
    assert upper_gain_margin(state_feedback_loop(lqg.Phi, lqg.Gamma, lqg.design, DT)) == 10.0
    assert disk_margin(L, sampled_omega(DT, 600)) < 0.05


def test_loop_transfer_recovery_brings_the_margins_back():
    f = 2.0 + math.sqrt(4.0 + 60.0)
    om = sampled_omega(DT, 600)
    target = disk_margin(state_feedback_loop(*_plant_matrices(), Gain(f * np.array([[1.0, 1.0]])), DT), om)
    margins = [disk_margin(lqg_loop(doyle_lqg(f, 60.0, q)), om) for q in (0.0, 30.0, 300.0, 3000.0)]
    assert all(b > a for a, b in zip(margins, margins[1:]))  # recovery grows with the fictitious noise
    assert margins[0] < 0.05 and margins[-1] > 0.9 * target  # and reaches the state-feedback margin
    assert upper_gain_margin(lqg_loop(doyle_lqg(f, 60.0, 3000.0))) > 2.0


def _plant_matrices():
    p = SampledPlant.from_linear_model(DoylePlant, DT)
    return p.Phi, p.Gamma_u


@pytest.mark.parametrize("a, dt", [(0.5, 1.0), (1.2, 0.1)])
def test_sampled_disk_margin_of_an_integrator_loop_matches_the_closed_form(a, dt):
    """L(z) = a / (z - 1): |(1 - L)/(1 + L)| = |z - 1 - a| / |z - 1 + a| grows with the
    frequency on the unit circle (its derivative in cos(theta) is -4 a^3 / ... < 0), so the
    balanced disk margin 2 |z - 1 + a| / |z - 1 - a| is attained at the grid's highest
    frequency, theta = 0.999 pi."""
    import control

    om = sampled_omega(dt)
    z = np.exp(1j * om[-1] * dt)
    expected = 2.0 * abs(z - 1.0 + a) / abs(z - 1.0 - a)
    assert disk_margin(control.ss(1.0, 1.0, a, 0.0, dt), om) == pytest.approx(expected, rel=1e-9)
    assert expected == pytest.approx(2.0 * (2.0 - a) / (2.0 + a), rel=1e-4)  # theta -> pi


def test_controller_matrices_reproduce_the_step_functions():
    """The state-space controller used for the margins equals the running estimator's steps
    followed by u = -K x^ (one delay interval, an oscillator)."""
    from test_kalman import oscillator_lqg

    from tetherdyn.control.lqg import advance_step, estimate_step, initial_state

    lqg = oscillator_lqg(1)
    lqg.design = Gain(np.array([[0.8, 1.5]]))
    Ac, Bc, Cc, Dc = controller_matrices(lqg)
    s, v = initial_state(lqg), np.zeros(Ac.shape[0])
    rng = np.random.default_rng(0)
    for _ in range(20):
        y = rng.standard_normal(1)
        xhat, zf = estimate_step(lqg, s, y)
        u = -lqg.design.K @ xhat
        np.testing.assert_allclose(Cc @ v + Dc @ y, u, atol=1e-12)
        s = advance_step(lqg, s, zf, y, u)
        v = Ac @ v + Bc @ y
        np.testing.assert_allclose(v, np.concatenate([s.z, s.samples.ravel(), s.inputs.ravel()]), atol=1e-12)


# ---------------------------------------------------------------- the nonlinear closed loop
@pytest.fixture(scope="module")
def small_ship():
    from tetherdyn.control.design import design_for_scenario
    from tetherdyn.control.performance import gust_scenario
    from tetherdyn.scenarios.loader import load_scenario

    sc = load_scenario("vhatb-ship", {"tether.elements": 10, "control.estimator.enabled": True})
    lm, design = design_for_scenario(sc)
    return gust_scenario(sc, "in-plane", duration=420.0), lm, design


def _run(sc, lm, design, *, seed=0, zero_gain=False, estimator=True):
    import copy

    from tetherdyn.control.closed_loop import ShipLimits, controller_from_design, set_point
    from tetherdyn.control.lqg import design_lqg
    from tetherdyn.model.build import build_model
    from tetherdyn.solvers.simulate import simulate
    from tetherdyn.solvers.steady import solve_steady

    model = build_model(sc)
    if zero_gain:
        design = copy.deepcopy(design)
        design.K[:] = 0.0
        design.integral.Ki[:] = 0.0
    lqg = None
    if estimator:
        estimator = sc.control.estimator.model_copy(update={"seed": seed})
        lqg = design_lqg(lm, design, model, estimator, sc.control.interval)
    steady = solve_steady(model)
    x0, u0 = set_point(design, model, steady)
    ctl = controller_from_design(design, model, ShipLimits.from_scenario(sc), sc.control.interval,
                                 x0=x0, u0=u0, lqg=lqg)
    return simulate(sc, model=model, y0=steady.state, controller=ctl), ctl


def test_zero_gain_reproduces_the_open_loop(small_ship):
    """K = 0 and K_i = 0 with the estimator running on noisy sensors: the steady thrust is held
    and the run is the open loop's (the study's constant-thrust controller)."""
    from tetherdyn.model.build import build_model
    from tetherdyn.solvers.simulate import simulate
    from tetherdyn.solvers.steady import solve_steady
    from tetherdyn.study.control import ConstantThrust

    sc, lm, design = small_ship
    closed, ctl = _run(sc, lm, design, zero_gain=True)
    assert len(ctl.estimator.log["measured"]) == ctl.log["time"].__len__() > 400  # it did measure
    model = build_model(sc)
    steady = solve_steady(model)
    opened = simulate(sc, model=model, y0=steady.state, controller=ConstantThrust(steady.thrust, 1.0))
    np.testing.assert_array_equal(closed.dataset["thrust"].values, opened.dataset["thrust"].values)
    np.testing.assert_allclose(closed.dataset["position"].values, opened.dataset["position"].values,
                               rtol=0, atol=1e-9)


@pytest.mark.slow
def test_motion_input_with_zero_gain_on_the_estimate_holds_the_station():
    """Motion input (DP loop), N = 6: the estimator runs on noisy sensors and reads the DP
    reference, but with K = 0 the command is zero, so the run is the open loop's (the DP
    holding the station) to the last bit, and the reference it reads stays at the station."""
    import copy

    from tetherdyn.control.closed_loop import ShipLimits, controller_from_design, set_point
    from tetherdyn.control.design import design_for_scenario
    from tetherdyn.control.lqg import EstimatedMotion, design_lqg
    from tetherdyn.control.performance import gust_scenario
    from tetherdyn.model.build import build_model
    from tetherdyn.scenarios.loader import load_scenario
    from tetherdyn.solvers.simulate import simulate
    from tetherdyn.solvers.steady import solve_steady

    sc = load_scenario("vhatb-ship", {"tether.elements": 6, "base.ship.input": "motion",
                                      "control.estimator.enabled": True})
    sc = gust_scenario(sc, "in-plane", duration=120.0)
    lm, design = design_for_scenario(sc)
    zero = copy.deepcopy(design)
    zero.K[:] = 0.0
    if zero.integral is not None:
        zero.integral.Ki[:] = 0.0
    runs = {}
    for label, lqg in (("estimated", True), ("open", False)):
        model = build_model(sc)
        steady = solve_steady(model)
        x0, u0 = set_point(zero, model, steady)
        law = design_lqg(lm, zero, model, sc.control.estimator, sc.control.interval) if lqg else None
        ctl = controller_from_design(zero, model, ShipLimits.from_scenario(sc), sc.control.interval,
                                     x0=x0, u0=u0, lqg=law, open_loop=not lqg)
        assert isinstance(ctl, EstimatedMotion) == lqg
        runs[label] = (simulate(sc, model=model, y0=steady.state, controller=ctl), ctl)
    (est, ctl), (opened, _) = runs["estimated"], runs["open"]
    np.testing.assert_array_equal(est.dataset["position"].values, opened.dataset["position"].values)
    assert len(ctl.estimator.log["measured"]) == len(ctl.log["time"]) > 100
    n_ref = ctl.estimator.lqg.n_reference
    assert n_ref == 4 and np.abs(np.array(ctl.estimator.log["measured"])[:, -n_ref:]).max() == 0.0


@pytest.mark.slow
def test_output_feedback_keeps_the_full_state_reduction(small_ship):
    """Noisy (seeded), sampled, delayed sensors: the in-plane gust's altitude reduction stays
    within 80 % of the full-state loop's; the same seed repeats the run, another does not."""
    from tetherdyn.control.performance import critical_parameters

    sc, lm, design = small_ship
    peaks = {}
    for label, kw in (("open", {"zero_gain": True, "estimator": False}), ("full", {"estimator": False}),
                      ("lqg", {}), ("lqg again", {}), ("lqg seed 1", {"seed": 1})):
        result, _ = _run(sc, lm, design, **kw)
        peaks[label] = (critical_parameters(result.dataset), result.dataset["thrust"].values)
    red = {k: 1.0 - peaks[k][0]["altitude_deviation_m"] / peaks["open"][0]["altitude_deviation_m"]
           for k in ("full", "lqg")}
    print(f"\nin-plane altitude reductions: full state {100 * red['full']:.1f} %, "
          f"LQG {100 * red['lqg']:.1f} %")
    assert red["full"] > 0.3 and red["lqg"] >= 0.8 * red["full"]
    np.testing.assert_array_equal(peaks["lqg"][1], peaks["lqg again"][1])
    assert np.abs(peaks["lqg"][1] - peaks["lqg seed 1"][1]).max() > 1e3  # N: the noise reaches the thrust


@pytest.mark.slow
def test_the_shipped_estimator_reaches_the_disk_margin_target():
    """vhatb-ship, N = 10, the default sensors (five signals) and [control.estimator]: the gain
    flown on the estimate (its own weights) and LTR give a disk margin of at least 1.3 at the
    plant input of the sampled LQG loop, below its state-feedback target; the scenario's
    full-state gain with the same filter (the estimator's weights off) stays below 1.3."""
    from tetherdyn.control.design import design_for_scenario
    from tetherdyn.control.lqg import design_lqg
    from tetherdyn.model.build import build_model
    from tetherdyn.scenarios.loader import load_scenario

    sc = load_scenario("vhatb-ship", {"tether.elements": 10, "control.estimator.enabled": True})
    lm, design = design_for_scenario(sc)
    assert design.weights["ship_speed"] == 0.5 and design.weights["altitude"] == sc.control.weights.altitude
    plant = SampledPlant.from_linear_model(lm, sc.control.interval)
    om = sampled_omega(sc.control.interval, 600)
    lqg = design_lqg(lm, design, build_model(sc), sc.control.estimator, sc.control.interval, plant=plant)
    assert len(lqg.sensors.names) <= 6 and lqg.delay == 1
    target = disk_margin(state_feedback_loop(plant.Phi, plant.Gamma_u, design, sc.control.interval), om)
    alpha = disk_margin(lqg_loop(lqg), om)
    assert 1.3 <= alpha < target
    plain = sc.model_copy(deep=True)
    plain.control.estimator.weights = type(sc.control.estimator.weights)()
    _, nominal = design_for_scenario(plain, linear_model=lm)
    assert nominal.weights["ship_speed"] == sc.control.weights.ship_speed
    lqg0 = design_lqg(lm, nominal, build_model(sc), sc.control.estimator, sc.control.interval, plant=plant)
    assert disk_margin(lqg_loop(lqg0), om) < 1.3


def test_cli_refuses_bad_variant_options(capsys):
    """Bad sensors or variant values: exit 2 before any computing, naming key, value and allowed."""
    from tetherdyn.cli import main

    assert main(["control", "vhatb-ship", "--lqg", "--sensors", "ship_position,gps"]) == 2
    err = capsys.readouterr().err
    assert "control.estimator.use[1] = 'gps'" in err and "'base_tension'" in err and "Traceback" not in err
    assert main(["control", "vhatb-ship", "--sensors", "ship_position"]) == 2
    assert "needs --lqg" in capsys.readouterr().err
    assert main(["control", "vhatb-ship", "--feedback", "output"]) == 2
    assert "--feedback output needs --compare-inputs" in capsys.readouterr().err
    assert main(["control", "vhatb-ship", "--set", "control.integral.anti_windup=clamp"]) == 2
    err = capsys.readouterr().err
    assert "control.integral.anti_windup = 'clamp'" in err and "'back-calculation'" in err
    assert main(["control", "vhatb-ship", "--set", "control.integral.outputs=[\"balloon_altitude\"]",
                 "--set", "tether.elements=4"]) == 2
    assert "steady altitude" in capsys.readouterr().err
