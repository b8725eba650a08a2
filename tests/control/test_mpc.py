"""MPC (condensed QP, OSQP): the unconstrained law is the discrete LQR, a binding thrust limit
gives the clipped optimum of a one-move problem, and the ship's limits hold in a run."""
from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
from test_lqr import ship_on_water

from tetherdyn.control.closed_loop import ShipLimits
from tetherdyn.control.lqr import design_lqr
from tetherdyn.control.mpc import MpcLaw, build_problem, sampled_cost
from tetherdyn.control.performance import SampledPlant

pytest.importorskip("osqp")
WEIGHTS = {"ship_displacement": 2.0, "ship_speed": 1.0, "thrust": 1.0}
FREE = ShipLimits(1e3, 1e3, 1e3)  # far beyond what the toy asks for


def law(lm, design, limits, horizon, block, dt=0.5) -> MpcLaw:
    plant = SampledPlant.from_linear_model(lm, dt)
    problem = build_problem(design, lm, plant, limits, np.zeros(1), horizon, block)
    return MpcLaw(problem=problem, index=np.arange(2), fallback=design.K, thrust_scale=limits.max_thrust)


def test_unconstrained_mpc_is_the_discrete_lqr():
    """No limit active, no move blocking, terminal cost from the discrete Riccati equation:
    the first move is -K_d x with K_d = (R_d + G^T P G)^-1 (G^T P Phi + N_d^T)."""
    lm = ship_on_water(mass=5.0, damping=1.0)
    design = design_lqr(lm, WEIGHTS)
    dt = 0.5
    plant = SampledPlant.from_linear_model(lm, dt)
    Q, N, R = sampled_cost(design, lm, dt)
    P = sla.solve_discrete_are(plant.Phi, plant.Gamma_u, Q, R, s=N)
    G = plant.Gamma_u
    Kd = np.linalg.solve(R + G.T @ P @ G, G.T @ P @ plant.Phi + N.T)
    mpc = law(lm, design, FREE, horizon=20, block=1, dt=dt)
    for x in ([1.0, 0.0], [-0.3, 0.7], [2.0, -1.0]):
        x = np.array(x)
        np.testing.assert_allclose(mpc.command(x, None), -Kd @ x, rtol=1e-4, atol=1e-6 * np.abs(Kd @ x).max())
    # and the discrete LQR is close to the continuous design's gain at this small interval
    np.testing.assert_allclose(Kd, design.K, rtol=0.2)


def test_binding_thrust_limit_gives_the_clipped_optimum():
    """One move held over the horizon: the QP in the scalar u is a parabola, so its optimum under
    |u| <= U is the unconstrained minimiser clipped to the bound."""
    lm = ship_on_water(mass=5.0, damping=1.0)
    design = design_lqr(lm, WEIGHTS)
    free = law(lm, design, FREE, horizon=10, block=10)
    x = np.array([3.0, 0.0])
    u_free = free.command(x, None)[0]
    U = 0.4 * abs(u_free)
    limited = law(lm, design, ShipLimits(U, 1e3, 1e3), horizon=10, block=10)
    u = limited.command(x, None)[0]
    assert u == pytest.approx(np.clip(u_free, -U, U), rel=1e-5)
    assert limited.log["fallback"] == [False] and limited.log["solve_time"][0] > 0.0


def test_predicted_speed_limit_is_kept():
    """A large displacement asks for a fast return; with a speed limit the predicted speed of
    the first move stays within it (the bound is exact at the first step: v_1 = Phi v_0 + G u)."""
    lm = ship_on_water(mass=5.0, damping=1.0)
    design = design_lqr(lm, WEIGHTS)
    dt = 0.5
    plant = SampledPlant.from_linear_model(lm, dt)
    vmax = 0.2
    mpc = law(lm, design, ShipLimits(1e3, vmax, 1e3), horizon=30, block=3, dt=dt)
    x = np.array([-20.0, 0.0])
    u = mpc.command(x, None)
    v1 = (plant.Phi @ x + plant.Gamma_u @ u)[1]
    assert abs(v1) <= vmax * (1 + 1e-4)
    unlimited = law(lm, design, FREE, horizon=30, block=3, dt=dt).command(x, None)
    assert abs((plant.Phi @ x + plant.Gamma_u @ unlimited)[1]) > 2 * vmax  # the limit did bind
