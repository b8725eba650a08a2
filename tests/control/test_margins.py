"""Margins against textbook loops, the LQR guarantees and closed-loop eigenvalues."""
from __future__ import annotations

import math

import control
import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar
from test_lqr import toy_model

from tetherdyn.control.lqr import design_lqr
from tetherdyn.control.margins import (
    design_margins,
    disk_gain_range,
    disk_phase_margin,
    input_loop,
    loop_at_input_margins,
    siso_margins,
    to_db,
)
from tetherdyn.solvers.linearize import LinearModel


def test_textbook_third_order_loop():
    """L = 1/(s (s+1) (s+2)): phase crossover at sqrt(2) where |L| = 1/6, so GM = 6
    (15.56 dB); the gain crossover solves w^2 (1 + w^2)(4 + w^2) = 1."""
    L = control.ss(control.tf([1.0], [1.0, 3.0, 2.0, 0.0]))
    m = siso_margins(L)
    assert m.gain_margin_upper == pytest.approx(6.0, rel=1e-10)
    assert to_db(m.gain_margin_upper) == pytest.approx(20 * math.log10(6.0), rel=1e-10)
    assert m.gain_margin_lower == 0.0
    wc = brentq(lambda w: w * w * (1 + w * w) * (4 + w * w) - 1.0, 0.1, 1.0, xtol=1e-15)
    pm = math.pi / 2 - math.atan(wc) - math.atan(wc / 2)
    assert m.gain_crossover == pytest.approx(wc, rel=1e-10)
    assert m.phase_margin == pytest.approx(pm, rel=1e-10)
    assert math.degrees(m.phase_margin) == pytest.approx(53.41, abs=0.01)


def test_textbook_loop_disk_margin_independent():
    """Balanced disk margin alpha = min_w |2 (1 + L) / (1 - L)| from the polynomials."""
    L = control.ss(control.tf([1.0], [1.0, 3.0, 2.0, 0.0]))

    def ratio(logw):
        s = 1j * 10.0**logw
        lv = 1.0 / (s * (s + 1) * (s + 2))
        return abs(2 * (1 + lv) / (1 - lv))

    grid = np.linspace(-2, 2, 4001)
    k = int(np.argmin([ratio(x) for x in grid]))
    best = minimize_scalar(ratio, bounds=(grid[k - 1], grid[k + 1]), method="bounded",
                           options={"xatol": 1e-12})
    m = siso_margins(L, np.logspace(-2, 2, 20001))
    assert m.disk_margin == pytest.approx(best.fun, rel=1e-6)
    # python-control's disk-based gain (dB) and phase (deg) margins from the same alpha
    _, dgm, dpm = control.disk_margins(L, np.logspace(-2, 2, 20001))
    lo, hi = disk_gain_range(m.disk_margin)
    assert to_db(min(1 / lo, hi)) == pytest.approx(dgm, rel=1e-6)
    assert math.degrees(disk_phase_margin(m.disk_margin)) == pytest.approx(dpm, rel=1e-6)


def test_integrator_loop():
    """L = 2/s: infinite gain margins, 90 deg phase margin at w = 2, disk margin 2."""
    m = siso_margins(control.ss(control.tf([2.0], [1.0, 0.0])))
    assert m.gain_margin_upper == math.inf and m.gain_margin_lower == 0.0
    assert m.phase_margin == pytest.approx(math.pi / 2, rel=1e-10)
    assert m.gain_crossover == pytest.approx(2.0, rel=1e-10)
    assert m.disk_margin == pytest.approx(2.0, rel=1e-6)
    assert disk_gain_range(2.0) == (0.0, math.inf)


def inverted_pendulum_cart() -> LinearModel:
    """An unstable two-input plant (states node0.x, node0.y, z, node0.vx, node0.vy, vz)."""
    A = np.zeros((6, 6))
    A[:3, 3:] = np.eye(3)
    A[5, 2] = 2.0  # z'' = 2 z + ...: unstable
    A[5, 0] = 0.5
    A[3, 3] = A[4, 4] = -0.1
    B = np.zeros((6, 2))
    B[3, 0] = B[4, 1] = 1.0
    B[5, 0] = -1.0
    C = np.zeros((3, 6))
    C[0, 0] = C[1, 1] = 1.0
    C[2, 2] = 1.0
    return toy_model(A, B, C, np.zeros((3, 2)), ["node0.x", "node0.y", "z", "node0.vx", "node0.vy", "vz"],
                 ["thrust_x", "thrust_y"], ["ship_x", "ship_y", "balloon_altitude"], 2)


def _stable(A):
    return bool(np.max(np.linalg.eigvals(A).real) < 0)


def test_lqr_loops_meet_the_kalman_guarantees():
    """With diagonal R: GM in [1/2, inf), PM >= 60 deg per channel; |1 + L| >= 1 (SISO)."""
    plant = inverted_pendulum_cart()
    d = design_lqr(plant, {"thrust": 1.0, "altitude": 0.2, "ship_displacement": 1.0})
    B = plant.B[:, :2]
    for m in loop_at_input_margins(plant.A, B, d.K):
        assert m.gain_margin_lower <= 0.5 + 1e-9 and m.gain_margin_upper == math.inf
        assert math.degrees(m.phase_margin) >= 60.0 - 1e-6
    margins = design_margins(plant, d)
    assert margins["simultaneous"]["disk_margin"] <= min(margins[c]["disk_margin"] for c in d.control_names) + 1e-9
    # Kalman's return difference on the x channel of the whole loop with y closed
    Lx = input_loop(plant.A, B, d.K, 0)
    omega = np.logspace(-3, 3, 2000)
    g = np.asarray(Lx.frequency_response(omega).complex).reshape(-1)
    assert np.min(np.abs(1 + g)) >= 1.0 - 1e-9


def test_gain_margins_are_where_the_closed_loop_goes_unstable():
    """Scaling one channel's gain (the other closed) by the margin puts a pole on the axis."""
    plant = inverted_pendulum_cart()
    d = design_lqr(plant, {"thrust": 1.0, "altitude": 0.2, "ship_displacement": 1.0})
    B = plant.B[:, :2]
    mx, my = loop_at_input_margins(plant.A, B, d.K)
    # x carries the unstable mode: too little gain destabilises; y only a damped ship
    assert mx.gain_margin_lower > 0.0 and my.gain_margin_lower == 0.0
    for i, m in enumerate((mx, my)):
        lows = [(1.02 * m.gain_margin_lower, True), (0.98 * m.gain_margin_lower, False)] if i == 0 else [(0.01, True)]
        for k, stable in lows + [(50.0, True)]:
            scale = np.ones(2)
            scale[i] = k
            assert _stable(plant.A - B @ np.diag(scale) @ d.K) is stable, (i, k)


def test_decoupled_channels_equal_their_siso_loops():
    """Two independent ships: the loop at input i with the other closed is the SISO loop i."""
    A = np.zeros((4, 4))
    A[0, 2] = A[1, 3] = 1.0
    A[2, 2], A[3, 3] = -0.2, -0.5
    B = np.zeros((4, 2))
    B[2, 0], B[3, 1] = 1.0, 2.0
    K = np.array([[1.0, 0.0, 2.0, 0.0], [0.0, 3.0, 0.0, 0.5]])
    both = loop_at_input_margins(A, B, K)
    for i in range(2):
        Ai = A[np.ix_([i, i + 2], [i, i + 2])]
        alone = siso_margins(control.ss(Ai, B[[i, i + 2], i:i + 1], K[i:i + 1, [i, i + 2]], 0.0))
        assert both[i].phase_margin == pytest.approx(alone.phase_margin, rel=1e-9)
        assert both[i].disk_margin == pytest.approx(alone.disk_margin, rel=1e-9)


@pytest.mark.parametrize("dt", [0, 0.5])
def test_modal_frequency_response_and_disk_margin_match_python_control(dt):
    """The modal-form response and the disk margin from it equal python-control's own
    (its per-frequency solve and ``disk_margins``), continuous and sampled, MIMO."""
    from tetherdyn.control.margins import disk_margin, frequency_response

    rng = np.random.default_rng(3)
    n, m = 12, 2
    A = rng.standard_normal((n, n)) / np.sqrt(n) - 1.5 * np.eye(n)
    if dt:
        A = np.eye(n) + dt * A  # a stable sampled plant
    L = control.ss(A, rng.standard_normal((n, m)), 0.5 * rng.standard_normal((m, n)),
                   np.zeros((m, m)), dt)
    omega = np.logspace(-3, math.log10(0.99 * math.pi / dt) if dt else 2, 400)
    ref = np.asarray(L.frequency_response(omega).complex).transpose(2, 0, 1)
    assert np.allclose(frequency_response(L, omega), ref, rtol=1e-10, atol=1e-12)
    assert disk_margin(L, omega) == pytest.approx(control.disk_margins(L, omega, skew=0.0)[0],
                                                  rel=1e-9)


def test_frequency_response_of_a_defective_matrix():
    """A Jordan block (no eigenvector basis) takes the per-frequency solve: still exact,
    G(s) = 1/(s+1)^2 for the chain x1' = -x1 + x2, x2' = -x2 + u, y = x1."""
    from tetherdyn.control.margins import frequency_response

    L = control.ss([[-1.0, 1.0], [0.0, -1.0]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    omega = np.logspace(-2, 2, 50)
    assert np.allclose(frequency_response(L, omega)[:, 0, 0], 1.0 / (1j * omega + 1.0) ** 2,
                       rtol=1e-12)
