"""LQR design against analytic Riccati solutions; Bryson weights; checks; the K.nc file."""
from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from tetherdyn.control.design_io import load_design, save_design
from tetherdyn.control.lqr import design_lqr, solve_lqr
from tetherdyn.errors import ScenarioError
from tetherdyn.solvers.linearize import LinearModel


def toy_model(A, B, C, D, state_names, input_names, output_names, n_control) -> LinearModel:
    """A hand-made linear model (first-order form only; at rest at the origin)."""
    empty = np.zeros((0, 0))
    return LinearModel(A=A, B=B, C=C, D=D, state_names=state_names, input_names=input_names,
                       output_names=output_names, n_control=n_control, x0=np.zeros(A.shape[0]),
                       y0=np.zeros(C.shape[0]), M=empty, C_damping=empty, K=empty, B_u=empty,
                       B_w=empty, scenario_name="toy", u0=np.zeros(n_control))


def ship_on_water(mass=5.0, damping=0.0) -> LinearModel:
    """m x'' = -c x' + u: states node0.x, node0.vx; output ship_x."""
    A = np.array([[0.0, 1.0], [0.0, -damping / mass]])
    B = np.array([[0.0], [1.0 / mass]])
    return toy_model(A, B, np.array([[1.0, 0.0]]), np.zeros((1, 1)), ["node0.x", "node0.vx"],
                 ["thrust_x"], ["ship_x"], 1)


def double_integrator_riccati(q1, q2, r_tilde):
    """S and K~ of x'' = u~ with Q = diag(q1, q2), R = r~ (hand solution of the 3 Riccati equations)."""
    s12 = math.sqrt(q1 * r_tilde)
    s22 = math.sqrt(r_tilde * (q2 + 2.0 * s12))
    s11 = s12 * s22 / r_tilde
    return np.array([[s11, s12], [s12, s22]]), np.array([[s12, s22]]) / r_tilde


def test_double_integrator_matches_analytic_riccati():
    mass, X, V, U = 5.0, 2.0, 0.5, 3.0
    d = design_lqr(ship_on_water(mass), {"ship_displacement": X, "ship_speed": V, "thrust": U})
    # thrust u = mass u~: R~ = R mass^2 ... in u~ units R~ = (1/U^2) mass^2
    S_ref, K_tilde = double_integrator_riccati(1 / X**2, 1 / V**2, mass**2 / U**2)
    np.testing.assert_allclose(d.S, S_ref, rtol=1e-9)
    np.testing.assert_allclose(d.K, K_tilde * mass, rtol=1e-9)
    # closed loop s^2 + k2 s + k1 = 0 with k = K~
    ref = np.roots([1.0, K_tilde[0, 1], K_tilde[0, 0]])
    np.testing.assert_allclose(np.sort_complex(d.poles), np.sort_complex(ref), rtol=1e-9)
    assert d.max_real_pole < 0
    assert d.cost_outputs == ["ship_x", "ship_vx"]
    np.testing.assert_allclose(d.cost_weights, [1 / X**2, 1 / V**2])
    np.testing.assert_allclose(d.thrust_weights, [1 / U**2])


def test_scalar_plant_with_feedthrough_matches_analytic():
    """x' = a x + b u, z = c x + d u (cross term N): S from the scalar Riccati equation."""
    a, b, c, dd, Z, U, effort = 0.3, 2.0, 1.5, 0.4, 2.0, 5.0, 3.0
    plant = toy_model(np.array([[a]]), np.array([[b]]), np.array([[c]]), np.array([[dd]]), ["s"],
                  ["thrust_x"], ["balloon_altitude"], 1)
    d = design_lqr(plant, {"altitude": Z, "thrust": U, "effort": effort})
    w = 1 / Z**2
    Q, N, R = c * c * w, c * dd * w, dd * dd * w + effort / U**2
    a_bar, q_bar = a - b * N / R, Q - N * N / R
    s = R * (a_bar + math.sqrt(a_bar**2 + b * b * q_bar / R)) / b**2
    np.testing.assert_allclose(d.S[0, 0], s, rtol=1e-10)
    np.testing.assert_allclose(d.K[0, 0], (b * s + N) / R, rtol=1e-10)
    np.testing.assert_allclose(d.poles[0], a - b * d.K[0, 0], rtol=1e-10)
    assert d.poles[0].real < 0 < a  # an unstable plant stabilised


def test_scipy_fallback_agrees(monkeypatch):
    mass = 5.0
    S_ref, K_tilde = double_integrator_riccati(0.25, 4.0, mass**2 / 9.0)
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0 / mass]])
    Q, R, N = np.diag([0.25, 4.0]), np.array([[1 / 9.0]]), np.zeros((2, 1))
    monkeypatch.setitem(sys.modules, "control", None)  # import control -> ImportError
    K, S, solver = solve_lqr(A, B, Q, R, N)
    assert solver == "scipy"
    np.testing.assert_allclose(S, S_ref, rtol=1e-9)
    np.testing.assert_allclose(K, K_tilde * mass, rtol=1e-9)


def test_unstabilisable_plant_is_refused():
    """An unstable mode the thrust cannot reach: no stabilising gain exists."""
    A = np.array([[0.0, 1.0, 0.0], [0.0, -0.1, 0.0], [0.0, 0.0, 0.2]])
    B = np.array([[0.0], [1.0], [0.0]])
    C = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    plant = toy_model(A, B, C, np.zeros((2, 1)), ["node0.x", "node0.vx", "z"], ["thrust_x"],
                  ["ship_x", "balloon_altitude"], 1)
    with pytest.raises(ScenarioError, match="not stabilisable"):
        design_lqr(plant, {"thrust": 1.0})


def test_marginal_mode_outside_the_cost_is_refused():
    """A drifting ship (eigenvalue 0) whose position no cost term sees."""
    plant = ship_on_water(mass=5.0, damping=1.0)
    plant.state_names = ["pos", "node0.vx"]
    plant.output_names = ["balloon_x"]
    with pytest.raises(ScenarioError, match="not seen by the LQR cost"):
        design_lqr(plant, {"thrust": 1.0})


def test_bad_weights_name_the_key():
    with pytest.raises(ScenarioError, match="altitud"):
        design_lqr(ship_on_water(), {"altitud": 1.0, "thrust": 1.0})


def test_thrust_allowance_needed():
    with pytest.raises(ScenarioError, match="max_thrust"):
        design_lqr(ship_on_water())


def test_design_file_round_trip(tmp_path):
    d = design_lqr(ship_on_water(), {"thrust": 3.0}, max_thrust=None)
    path = save_design(d, tmp_path / "K.nc", "name = 'toy'\n")
    back, toml = load_design(path)
    np.testing.assert_array_equal(back.K, d.K)
    np.testing.assert_array_equal(back.S, d.S)
    np.testing.assert_array_equal(back.poles, d.poles)
    assert back.state_names == d.state_names and back.control_names == d.control_names
    assert back.weights == d.weights and toml == "name = 'toy'\n"
    assert not list(tmp_path.glob(".*tmp"))  # atomic write left no temporary file


def test_design_file_errors(tmp_path):
    with pytest.raises(ScenarioError, match="no tetherdyn results file|No such"):
        load_design(tmp_path / "missing.nc")
    import xarray as xr

    xr.Dataset({"a": ("x", [1.0])}).to_netcdf(tmp_path / "other.nc")
    with pytest.raises(ScenarioError, match="not a tetherdyn LQR design"):
        load_design(tmp_path / "other.nc")
