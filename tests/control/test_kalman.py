"""Steady-state Kalman filter against closed forms; the delayed estimator's error converges."""
from __future__ import annotations

import math

import numpy as np
import pytest

from tetherdyn.control.kalman import steady_kalman
from tetherdyn.control.lqg import EstimatorState, LqgDesign, advance_step, estimate_step, initial_state
from tetherdyn.control.performance import SampledPlant
from tetherdyn.control.sensors import SensorSet
from tetherdyn.errors import ScenarioError


@pytest.mark.parametrize("a, q, r", [(0.9, 0.5, 2.0), (1.0, 1.0, 1.0), (1.3, 0.1, 4.0)])
def test_scalar_gain_matches_the_closed_form(a, q, r):
    """x+ = a x + w, y = x + v: P = a^2 P r / (P + r) + q, i.e.
    P^2 + (r (1 - a^2) - q) P - q r = 0, and M = P / (P + r)."""
    b = r * (1.0 - a * a) - q
    P = 0.5 * (-b + math.sqrt(b * b + 4.0 * q * r))
    kf = steady_kalman(np.array([[a]]), np.array([[1.0]]), np.array([[q]]), np.array([math.sqrt(r)]))
    assert kf.P[0, 0] == pytest.approx(P, rel=1e-12)
    assert kf.M[0, 0] == pytest.approx(P / (P + r), rel=1e-12)
    assert abs(kf.poles[0]) == pytest.approx(abs(a * r / (P + r)), rel=1e-12) and abs(kf.poles[0]) < 1.0


def test_two_state_gain_satisfies_the_riccati_equation_and_units():
    """Position-measured double integrator (sampled): P solves the filter Riccati equation;
    scaling the measurement unit by s scales M by 1/s and leaves P alone."""
    dt = 0.5
    Phi = np.array([[1.0, dt], [0.0, 1.0]])
    G = np.array([[0.5 * dt * dt], [dt]])
    W = 0.2**2 * G @ G.T
    C = np.array([[1.0, 0.0]])
    kf = steady_kalman(Phi, C, W, np.array([0.1]))
    P, V = kf.P, np.array([[0.01]])
    res = Phi @ P @ Phi.T - Phi @ P @ C.T @ np.linalg.inv(C @ P @ C.T + V) @ C @ P @ Phi.T + W - P
    assert np.max(np.abs(res)) < 1e-12 * np.max(np.abs(P))
    scaled = steady_kalman(Phi, 1000.0 * C, W, np.array([100.0]))  # the same sensor in mm
    np.testing.assert_allclose(scaled.P, P, rtol=1e-9)
    np.testing.assert_allclose(scaled.M * 1000.0, kf.M, rtol=1e-9)


def test_an_unseen_unstable_mode_is_refused():
    Phi = np.diag([1.1, 0.5])
    with pytest.raises(ScenarioError, match="Riccati|not stable"):
        steady_kalman(Phi, np.array([[0.0, 1.0]]), np.eye(2), np.array([1.0]))


def oscillator_lqg(delay: int, dt: float = 0.2) -> LqgDesign:
    """A lightly damped oscillator x'' + 0.02 x' + x = u, position measured, no gain."""
    class Lm:  # the part of the linear-model contract SampledPlant reads
        A = np.array([[0.0, 1.0], [-1.0, -0.02]])
        B = np.array([[0.0], [1.0]])
        n_control = 1

    plant = SampledPlant.from_linear_model(Lm, dt)
    C = np.array([[1.0, 0.0]])
    kf = steady_kalman(plant.Phi, C, 0.05 * plant.Gamma_u @ plant.Gamma_u.T, np.array([0.01]))
    sensors = SensorSet(["ship_position"], np.array([0.01]), np.array([10.0]), np.array([delay * dt]))
    return LqgDesign(design=None, sensors=sensors, Phi=plant.Phi, Gamma=plant.Gamma_u, C=C, H=np.eye(2),
                     C_x=C, plant=plant, kalman=kf, delay=delay, interval=dt)


@pytest.mark.parametrize("delay", [0, 1, 3])
def test_estimate_error_converges_at_the_filter_rate(delay):
    """Noise-free plant from a state the filter does not know: the a priori error on the delayed
    time line obeys e_{j+1} = Phi (I - M C) e_j exactly, and the estimate of the current state
    (carried forward over the delay) converges to it."""
    lqg = oscillator_lqg(delay)
    rng = np.random.default_rng(3)
    x = np.array([1.0, -0.5])
    s = initial_state(lqg)
    history = [x.copy()]
    E = lqg.Phi @ (np.eye(2) - lqg.kalman.M @ lqg.C)
    e0 = None
    errors = []
    for k in range(400):
        y = lqg.C @ x
        xhat, zf = estimate_step(lqg, s, y)
        errors.append(np.linalg.norm(xhat - x))
        if k == delay:
            e0 = history[0] - s.z  # the first a priori error the filter corrects
        u = np.array([0.3 * math.sin(0.05 * k) + 0.1 * rng.standard_normal()])
        s = advance_step(lqg, s, zf, y, u)
        x = lqg.Phi @ x + lqg.Gamma @ u
        history.append(x.copy())
        if k == delay + 50:
            j = k - delay + 1  # z now holds the a priori estimate of x_j
            expected = np.linalg.matrix_power(E, j) @ e0
            np.testing.assert_allclose(history[j] - s.z, expected, atol=1e-12)
    assert errors[-1] < 1e-8 * max(errors[: delay + 1])
    assert isinstance(s, EstimatorState)
