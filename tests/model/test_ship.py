"""The ship base: coast-down against the analytic solution, thrust balance, steady hold."""
from __future__ import annotations

import math

import numpy as np
import pytest

from scenario_factory import tethered_balloon
from tetherdyn.model.build import build_model
from tetherdyn.solvers.simulate import simulate
from tetherdyn.solvers.steady import solve_steady

# a ship far heavier and more damped than the 100 m tether and its 6 m balloon (~110 kg with
# the added mass), so that their pull is a small perturbation of the coast-down
MASS, C1, C2, V0 = 1.0e8, 2.0e6, 5.0e6, 0.2


def ship_scenario(**ship):
    values = {"mass": MASS, "added_mass": 0.0, "linear_damping": C1, "quadratic_damping": C2,
              **ship}
    return tethered_balloon(base={"kind": "ship", "ship": values},
                            simulation={"duration": 100.0, "output_interval": 1.0,
                                        "solver": "dop853", "rtol": 1e-10, "atol_position": 1e-12})


def coast_down(t):
    """m v' = -(c1 + c2 v) v from v0: v(t) and x(t) in closed form."""
    w = np.exp(-C1 * t / MASS)
    v = C1 * V0 * w / (C1 + C2 * V0 * (1.0 - w))
    x = MASS / C2 * np.log(1.0 + C2 * V0 / C1 * (1.0 - w))
    return x, v


def test_coast_down_matches_analytic():
    sc = ship_scenario()
    model = build_model(sc)
    st = solve_steady(model)
    assert st.converged and np.allclose(st.thrust, 0.0, atol=1e-6)  # still air: nothing to hold
    r, v = st.positions, np.zeros_like(st.positions)
    v[0, 0] = V0
    res = simulate(sc, model=model, y0=model.pack(r, v))
    t = res.dataset["time"].values
    x_ref, v_ref = coast_down(t)
    # the tether's pull on the ship stays below 20 N against a water resistance above
    # C1 v(100 s) ~ 4e4 N: the analytic solution (tether neglected) holds to ~1e-3
    pull = np.abs(res.dataset["base_force"].values[:, :2]).max()
    assert pull < 20.0
    np.testing.assert_allclose(res.dataset["velocity"].values[:, 0, 0], v_ref, rtol=1e-3)
    np.testing.assert_allclose(res.dataset["position"].values[:, 0, 0], x_ref, rtol=1e-3, atol=1e-9)
    assert x_ref[-1] > 5.0  # it did coast


def test_thrust_accelerates_the_ship_by_force_over_mass():
    sc = ship_scenario(added_mass=3.0e7)
    model = build_model(sc)
    y = solve_steady(model).state
    a0 = model.rhs(0.0, y)
    model.thrust[:] = [2.0e5, -1.0e5, 0.0]
    a1 = model.rhs(0.0, y)
    i, j = model.dof[0, 0], model.dof[0, 1]
    nd = model.n_dof
    m = float(model.node_mass[0])
    assert m == pytest.approx(MASS + 3.0e7 + 0.5 * model.tether.mass_per_length * model.tether.element_length)
    assert a1[nd + i] - a0[nd + i] == pytest.approx(2.0e5 / m, rel=1e-12)
    assert a1[nd + j] - a0[nd + j] == pytest.approx(-1.0e5 / m, rel=1e-12)
    assert model.dof[0, 2] < 0  # the ship's vertical is driven


def test_steady_thrust_holds_the_ship_in_wind():
    """In wind the tether pulls the ship downwind; the steady thrust cancels it, and a run
    from the steady state without a controller keeps the ship in place."""
    sc = tethered_balloon(environment={"wind": {"profile": "uniform", "speed": 5.0}},
                          balloon={"drag_coefficient": 0.5}, tether={"drag_coefficient": 1.2},
                          base={"kind": "ship"},
                          simulation={"duration": 30.0, "solver": "dop853", "rtol": 1e-10,
                                      "atol_position": 1e-12})
    model = build_model(sc)
    st = solve_steady(model)
    assert st.converged
    model.nodes(0.0, st.state)
    pull = model.work.force[0]
    assert pull[0] > 0.0  # downwind
    np.testing.assert_allclose(st.thrust[:2], -pull[:2], rtol=1e-12)
    res = simulate(sc)  # initial = steady: the ship is held by the steady thrust
    drift = np.abs(res.dataset["position"].values[:, 0, :2] - st.positions[0, :2]).max()
    assert drift < 1e-6 * sc.tether.length
    assert math.isclose(float(res.model.thrust[0]), float(st.thrust[0]))
