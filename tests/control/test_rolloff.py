"""A roll-off designed into the gain (control/rolloff.py): the infinitely fast filter gives back
the plain design, the margin is taken at the physical thrust (the filter's output), the filter
state is the controller's own (known exactly) and the estimate still converges."""
from __future__ import annotations

import math

import numpy as np
import pytest
from test_kalman import oscillator_lqg

from tetherdyn.control.lqg import (
    advance_step,
    controller_matrices,
    estimate_step,
    initial_state,
    sampled_omega,
    state_feedback_loop,
)
from tetherdyn.control.lqr import design_lqr
from tetherdyn.control.margins import disk_margin
from tetherdyn.control.performance import SampledPlant
from tetherdyn.control.rolloff import Rolloff, RolloffGains
from tetherdyn.errors import ScenarioError

DT = 0.5  # s
WEIGHTS = {"stress": 1.0, "ship_displacement": 1.0, "ship_speed": 1.0, "thrust": 1.0}


class ShipAndMass:
    """A ship (node0, 1 kg) tied by a spring (1 N/m) to a lightly damped mass (node1, 0.5 kg):
    the part of the linear-model contract design_lqr reads; output max_stress = spring force."""

    state_names = ["node0.x", "node1.x", "node0.vx", "node1.vx"]
    A = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0],
                  [-1.0, 1.0, -0.01, 0.0], [2.0, -2.0, 0.0, -0.02]])
    B = np.array([[0.0], [0.0], [1.0], [0.0]])
    C = np.array([[-1.0, 1.0, 0.0, 0.0]])
    D = np.zeros((1, 1))
    input_names = ["thrust_x"]
    output_names = ["max_stress"]
    n_control = 1
    x0 = np.zeros(4)


class Design:  # the part of an LqrDesign the loops read
    def __init__(self, K, rolloff=None):
        self.K, self.integral, self.rolloff = np.atleast_2d(K), None, rolloff


def test_an_infinitely_fast_filter_gives_back_the_plain_design():
    """Corner 1e5 rad/s (tau = 1e-5 s): the gain K_eff the filter tracks and the sampled loop's
    disk margin equal the plain LQR's (the singular perturbation's reduced problem)."""
    plain = design_lqr(ShipAndMass, WEIGHTS)
    fast = design_lqr(ShipAndMass, WEIGHTS, rolloff=1.0e5)
    assert plain.rolloff is None and fast.rolloff.corner == 1.0e5
    np.testing.assert_allclose(fast.K, plain.K, rtol=1e-4)
    assert np.max(np.abs(fast.rolloff.sampled(DT))) < 1e-12  # the sampled filter passes straight through
    p = SampledPlant.from_linear_model(ShipAndMass, DT)
    om = sampled_omega(DT)
    margins = [disk_margin(state_feedback_loop(p.Phi, p.Gamma_u, d, DT), om) for d in (plain, fast)]
    assert margins[1] == pytest.approx(margins[0], rel=1e-4)  # both O(tau |A|) off
    slow = design_lqr(ShipAndMass, WEIGHTS, rolloff=0.3)
    assert np.max(np.abs(slow.K - plain.K)) > 1e-2 * np.max(np.abs(plain.K))  # a real change


def test_the_margin_is_taken_at_the_physical_thrust():
    """The sampled state-feedback loop with the roll-off is the filter's output against the
    plant: L(z) = (1 - a) z / (z - a) K (zI - Phi)^-1 Gamma, a = exp(-(1 + K_f) omega_c dt),
    and its disk margin is min over omega of 2 |1 + L| / |1 - L| (SISO)."""
    d = design_lqr(ShipAndMass, WEIGHTS, rolloff=0.3)
    a = math.exp(-(1.0 + d.rolloff.Kf[0, 0]) * 0.3 * DT)
    assert d.rolloff.sampled(DT)[0, 0] == pytest.approx(a, rel=1e-12)
    p = SampledPlant.from_linear_model(ShipAndMass, DT)
    om = sampled_omega(DT, 400)
    z = np.exp(1j * om * DT)
    L = np.array([(1.0 - a) * zk / (zk - a) * (d.K @ np.linalg.solve(zk * np.eye(4) - p.Phi, p.Gamma_u))[0, 0]
                  for zk in z])
    expected = float(np.min(2.0 * np.abs(1.0 + L) / np.abs(1.0 - L)))
    assert disk_margin(state_feedback_loop(p.Phi, p.Gamma_u, d, DT), om) == pytest.approx(expected, rel=1e-9)


def rolled_off_lqg(delay: int):
    lqg = oscillator_lqg(delay)
    lqg.design = Design([[1.0, 2.0]], RolloffGains(corner=2.0, Kf=np.array([[0.3]])))  # a stable loop
    return lqg


def test_controller_matrices_reproduce_the_running_filter():
    """The state-space controller of the margins equals the running estimator's steps followed
    by the running controller's filter (Rolloff), its last state the thrust last applied."""
    lqg = rolled_off_lqg(1)
    Ac, Bc, Cc, Dc = controller_matrices(lqg)
    filt = Rolloff(lqg.design.rolloff, lqg.interval)
    s, v = initial_state(lqg), np.zeros(Ac.shape[0])
    rng = np.random.default_rng(0)
    for _ in range(20):
        y = rng.standard_normal(1)
        xhat, zf = estimate_step(lqg, s, y)
        u = filt.filtered(-lqg.design.K @ xhat)
        filt.applied(u)
        np.testing.assert_allclose(Cc @ v + Dc @ y, u, atol=1e-12)
        s = advance_step(lqg, s, zf, y, u)
        v = Ac @ v + Bc @ y
        np.testing.assert_allclose(v, np.concatenate([s.z, s.samples.ravel(), s.inputs.ravel(), filt.u]),
                                   atol=1e-12)


@pytest.mark.parametrize("delay", [0, 1])
def test_the_filter_state_needs_no_estimate_and_the_error_converges(delay):
    """The noise-free sampled loop closed through the roll-off from a plant state the filter does
    not know: the filter's input is the thrust applied (the roll-off's state, known exactly),
    so the a priori error obeys e_{j+1} = Phi (I - M C) e_j exactly, as without the roll-off,
    and the estimate and the loop converge."""
    lqg = rolled_off_lqg(delay)
    filt = Rolloff(lqg.design.rolloff, lqg.interval)
    E = lqg.Phi @ (np.eye(2) - lqg.kalman.M @ lqg.C)
    x, s = np.array([1.0, -0.5]), initial_state(lqg)
    history, errors, e0 = [x.copy()], [], None
    for k in range(600):
        y = lqg.C @ x
        xhat, zf = estimate_step(lqg, s, y)
        errors.append(np.linalg.norm(xhat - x))
        if k == delay:
            e0 = history[0] - s.z
        u = filt.filtered(-lqg.design.K @ xhat)
        filt.applied(u)
        s = advance_step(lqg, s, zf, y, u)
        x = lqg.Phi @ x + lqg.Gamma @ u
        history.append(x.copy())
        if k == delay + 40:
            j = k - delay + 1
            np.testing.assert_allclose(history[j] - s.z, np.linalg.matrix_power(E, j) @ e0, atol=1e-12)
    assert errors[-1] < 1e-8 * max(errors[: delay + 1])
    assert np.linalg.norm(x) < 1e-6  # the rolled-off loop is stable and settles


@pytest.mark.parametrize("value, part", [(0.0, "= 0.0: must be > 0 and <= 1e+06"), (-0.3, "must be > 0"),
                                         ("fast", "= 'fast': must be a number"), (2.0e6, "<= 1e+06")])
def test_bad_rolloff_values_are_refused(value, part):
    from tetherdyn.scenarios.loader import load_scenario

    with pytest.raises(ScenarioError) as err:
        load_scenario("vhatb-ship", {"control.estimator.rolloff": value})
    assert "control.estimator.rolloff" in str(err.value) and part in str(err.value)


@pytest.mark.parametrize("changes, part", [({"base.ship.input": "motion"}, "base.ship.input = 'thrust'"),
                                           ({"control.mpc.enabled": True}, "control.mpc.enabled")])
def test_rolloff_is_refused_where_it_has_no_thrust_command(changes, part):
    from tetherdyn.control.design import checked_rolloff
    from tetherdyn.scenarios.loader import load_scenario

    sc = load_scenario("vhatb-ship", {"control.estimator.enabled": True, "control.estimator.rolloff": 0.3,
                                      **changes})
    with pytest.raises(ScenarioError) as err:
        checked_rolloff(sc)
    assert "control.estimator.rolloff = 0.3 rad/s" in str(err.value) and part in str(err.value)


def test_design_file_keeps_the_rolloff(tmp_path):
    """A gain file written from a rolled-off design loads with its filter (else it would fly
    K_eff unfiltered); one without stays without."""
    from tetherdyn.control.design_io import load_design, save_design

    for corner in (0.3, None):
        d = design_lqr(ShipAndMass, WEIGHTS, rolloff=corner)
        back, _ = load_design(save_design(d, tmp_path / f"K{corner}.nc"))
        np.testing.assert_array_equal(back.K, d.K)
        if corner is None:
            assert back.rolloff is None
        else:
            assert back.rolloff.corner == corner
            np.testing.assert_array_equal(back.rolloff.Kf, d.rolloff.Kf)


def test_the_nonlinear_controller_flies_the_filter():
    """vhatb-ship, N = 4, corner 0.3 rad/s, the true state: each thrust deviation is
    A_d u_(k-1) + (I - A_d) u_s of the static law u_s = -K dx - K_i xi, and when the ship's
    limits cut the command the filter's state is the thrust actually applied."""
    from tetherdyn.control.closed_loop import ShipLimits, controller_from_design, set_point
    from tetherdyn.control.design import design_for_scenario
    from tetherdyn.model.build import build_model
    from tetherdyn.scenarios.loader import load_scenario
    from tetherdyn.solvers.steady import solve_steady

    sc = load_scenario("vhatb-ship", {"tether.elements": 4, "control.estimator.enabled": True,
                                      "control.estimator.rolloff": 0.3})
    _, design = design_for_scenario(sc)
    model = build_model(sc)
    steady = solve_steady(model)
    x0, u0 = set_point(design, model, steady)
    ctl = controller_from_design(design, model, ShipLimits.from_scenario(sc), 1.0, x0=x0, u0=u0)
    Ad = design.rolloff.sampled(1.0)
    i = model.state_names().index("node0.vx")
    prev = np.zeros(2)
    for k, kick in enumerate((0.01, 0.02, -0.01, 50.0)):  # m/s; the last one saturates
        y = steady.state.copy()
        y[i] += kick
        static = -ctl.K @ (y - ctl.x0) + ctl.integrators.feedback()
        applied = ctl.thrust(float(k), y)[ctl.axes] - ctl.u0[ctl.axes]
        command = ctl.log["command"][-1][ctl.axes] - ctl.u0[ctl.axes]
        np.testing.assert_allclose(command, Ad @ prev + static - Ad @ static, rtol=1e-12, atol=1e-6)
        np.testing.assert_array_equal(ctl.rolloff.u, applied)
        prev = applied
    assert ctl.log["limited"][-1].any() and np.abs(command - applied).max() > 1e5  # N: cut by the limits


@pytest.mark.slow
def test_an_infinitely_fast_filter_gives_back_the_shipped_lqg_loop():
    """vhatb-ship, N = 10, the shipped estimator: with a corner of 1e4 rad/s the gain (with its
    integrators) and the LQG loop's disk margin at the plant input are the plain design's."""
    from tetherdyn.control.design import design_for_scenario
    from tetherdyn.control.lqg import design_lqg, lqg_loop
    from tetherdyn.model.build import build_model
    from tetherdyn.scenarios.loader import load_scenario

    sc = load_scenario("vhatb-ship", {"tether.elements": 10, "control.estimator.enabled": True})
    lm, plain = design_for_scenario(sc)
    fast_sc = sc.model_copy(deep=True)
    fast_sc.control.estimator.rolloff = 1.0e4
    _, fast = design_for_scenario(fast_sc, linear_model=lm)
    np.testing.assert_allclose(fast.K, plain.K, rtol=1e-4, atol=1e-4 * np.abs(plain.K).max())
    np.testing.assert_allclose(fast.integral.Ki, plain.integral.Ki, rtol=1e-4,
                               atol=1e-4 * np.abs(plain.integral.Ki).max())
    model = build_model(sc)
    om = sampled_omega(sc.control.interval, 600)
    margins = [disk_margin(lqg_loop(design_lqg(lm, d, model, sc.control.estimator, sc.control.interval)), om)
               for d in (plain, fast)]
    assert margins[1] == pytest.approx(margins[0], rel=1e-4)


def test_continuous_margins_are_taken_at_the_physical_thrust():
    """design_margins with the roll-off: the loop F (sI + F)^-1 K (sI - A)^-1 B (SISO), its
    disk margin min over omega of 2 |1 + L| / |1 - L|; a filter of 1e5 rad/s gives the plain
    design's margins."""
    from tetherdyn.control.margins import DEFAULT_OMEGA, design_margins

    plain = design_margins(ShipAndMass, design_lqr(ShipAndMass, WEIGHTS))
    fast = design_margins(ShipAndMass, design_lqr(ShipAndMass, WEIGHTS, rolloff=1.0e5))
    for key in ("disk_margin", "phase_margin_deg", "gain_margin_upper"):
        assert fast["thrust_x"][key] == pytest.approx(plain["thrust_x"][key], rel=1e-4)
    d = design_lqr(ShipAndMass, WEIGHTS, rolloff=0.3)
    F = d.rolloff.closed_corner[0, 0]
    s = 1j * DEFAULT_OMEGA
    L = np.array([F / (sk + F) * (d.K @ np.linalg.solve(sk * np.eye(4) - ShipAndMass.A, ShipAndMass.B))[0, 0]
                  for sk in s])
    expected = float(np.min(2.0 * np.abs(1.0 + L) / np.abs(1.0 - L)))
    assert design_margins(ShipAndMass, d)["thrust_x"]["disk_margin"] == pytest.approx(expected, rel=1e-9)


def test_linear_reports_fly_the_filter():
    """vhatb-ship, N = 4: the linear gust table and the robustness evaluation of a rolled-off
    design run the filter (1e4 rad/s: the plain design's numbers; 0.3 rad/s: the sampled loop
    on [x; u_(k-1)], whose radius the robustness reports)."""
    from tetherdyn.control.design import design_for_scenario
    from tetherdyn.control.performance import SampledPlant, linear_gust_response
    from tetherdyn.control.robustness import evaluate_plant
    from tetherdyn.control.rolloff import sampled_closed_loop
    from tetherdyn.scenarios.loader import load_scenario

    sc = load_scenario("vhatb-ship", {"tether.elements": 4, "control.estimator.enabled": True,
                                      "control.integral.enabled": False})
    lm, plain = design_for_scenario(sc)
    designs = {}
    for corner in (1.0e4, 0.3):
        sc.control.estimator.rolloff = corner
        designs[corner] = design_for_scenario(sc, linear_model=lm)[1]
    base = evaluate_plant(lm, plain, 1.0)
    fast, slow = (evaluate_plant(lm, designs[c], 1.0) for c in (1.0e4, 0.3))
    for key in ("sampled_radius", "disk_margin"):
        assert fast[key] == pytest.approx(base[key], rel=1e-4)
    d = designs[0.3]
    p = SampledPlant.from_linear_model(lm, 1.0)
    Ad = d.rolloff.sampled(1.0)
    for case in base["gusts"]:
        for key in ("stress_increase_Pa", "lean_m"):  # the out-of-plane stress is zero to first order
            assert fast["gusts"][case]["closed"][key] == pytest.approx(
                base["gusts"][case]["closed"][key], rel=1e-3, abs=1e-6)
        u = np.zeros(2)

        def law(dx):  # written out: u_k = A_d u_(k-1) + (I - A_d)(-K dx)
            nonlocal u
            u = Ad @ u - (np.eye(2) - Ad) @ d.K @ dx
            return u

        by_hand = linear_gust_response(lm, law, case, p)
        unfiltered = linear_gust_response(lm, d.K, case, p)
        got = slow["gusts"][case]["closed"]
        seen = {"in-plane": ("altitude_deviation_m", "stress_increase_Pa"), "out-of-plane": ("lean_m",)}[case]
        for key in (*seen, "thrust_change_N"):
            assert got[key] == pytest.approx(by_hand[key], rel=1e-9)
            assert abs(got[key] / unfiltered[key] - 1.0) > 1e-5
    radius = np.max(np.abs(np.linalg.eigvals(sampled_closed_loop(p.Phi, p.Gamma_u, d.K, d.rolloff, 1.0))))
    assert slow["sampled_radius"] == radius < 1.0
