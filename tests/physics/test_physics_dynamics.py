"""Dynamic checks: energy conservation, hanging-chain modes, symmetry, failure capture."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import special

from scenario_factory import hanging_chain, tethered_balloon
from tetherdyn.errors import IntegrationError
from tetherdyn.model.build import build_model
from tetherdyn.solvers.simulate import simulate
from tetherdyn.solvers.steady import solve_steady
from tetherdyn.validation.modal import axis_modes


def total_energy(model, r, v) -> float:
    """Kinetic (with the balloon's added mass) + gravity + buoyancy + strain + bending [J].

    Constant air density, taut elements, tether added mass zero (test conditions).
    """
    g = model.gravity
    rho = model.atmosphere.params[1]
    tp = model.tether
    mass = model.node_mass.copy()
    if model.balloon is not None:
        mass[-1] += model.balloon.added_mass_coefficient * rho * model.balloon.volume
    kinetic = 0.5 * np.sum(mass * np.sum(v * v, axis=1))
    gravity = np.sum(model.node_mass * g * r[:, 2])
    z_mid = 0.5 * (r[1:, 2] + r[:-1, 2])
    buoyancy = -rho * g * tp.outer_area * np.sum(model.l0 * z_mid) if tp.buoyancy else 0.0
    if model.balloon is not None:
        buoyancy -= rho * g * model.balloon.volume * r[-1, 2]
    d = np.diff(r, axis=0)
    length = np.linalg.norm(d, axis=1)
    strain = 0.5 * np.sum(model.k * (length - model.l0) ** 2)
    e = d / length[:, None]
    beta = np.arccos(np.clip(np.sum(e[:-1] * e[1:], axis=1), -1.0, 1.0))
    bending = 0.5 * np.sum(model.kb[1:-1] * beta**2)
    return kinetic + gravity + buoyancy + strain + bending


def test_energy_is_conserved_without_drag_and_damping():
    sc = tethered_balloon(
        tether={"length": 20.0, "elements": 8, "youngs_modulus": 2.0e7, "bending": True,
                "outer_diameter": 0.02, "slack": False},
        simulation={"solver": "dop853", "rtol": 1e-11, "atol_position": 1e-13,
                    "output_interval": 0.5})
    model = build_model(sc)
    st = solve_steady(model)
    r_eq = st.positions
    e_eq = total_energy(model, r_eq, np.zeros_like(r_eq))
    # lateral kick of the balloon and a bend in the middle of the tether
    r0 = r_eq.copy()
    r0[:, 0] += 0.5 * np.sin(np.pi * r_eq[:, 2] / r_eq[-1, 2])
    v0 = np.zeros_like(r0)
    v0[-1, 1] = 0.3
    y0 = model.pack(r0, v0)
    # pendulum period of the balloon on its tether, ~2 pi sqrt(m_eff L / T)
    b = model.balloon
    rho = sc.environment.air_density
    m_eff = b.mass + b.added_mass_coefficient * rho * b.volume
    period = 2 * math.pi * math.sqrt(m_eff * sc.tether.length / st.tension[-1])
    result = simulate(sc, duration=20 * period, model=model, y0=y0)
    ds = result.dataset
    energies = np.array([total_energy(model, r, v) for r, v in
                         zip(ds["position"].values, ds["velocity"].values)])
    swing = energies[0] - e_eq
    assert swing > 1e-3
    assert np.max(np.abs(energies - energies[0])) < 1e-6 * swing


def test_hanging_chain_frequencies_match_bessel_zeros():
    sc = hanging_chain()
    model = build_model(sc)
    st = solve_steady(model)
    assert st.converged, st.message
    f = axis_modes(model, st.q, "x", 2).frequency
    tp = model.tether
    g_eff = model.gravity * (1 - sc.environment.air_density * tp.outer_area / tp.mass_per_length)
    theory = special.jn_zeros(0, 2) / 2 * math.sqrt(g_eff / sc.tether.length) / (2 * math.pi)
    np.testing.assert_allclose(f, theory, rtol=1e-2)
    # lumped-chain discretisation error is O(1/N^2): well below 1% at N = 40
    assert np.all(np.abs(f / theory - 1) < 3e-3)


def test_gust_along_y_is_the_x_gust_rotated():
    """Steady wind along x plus a gust along y, against wind along y plus a gust along -x."""
    gust = {"shape": "one-minus-cosine", "amplitude": 2.0, "start": 1.0, "duration": 4.0}
    common = dict(tether={"drag_coefficient": 1.2}, balloon={"drag_coefficient": 0.4},
                  simulation={"duration": 8.0, "output_interval": 0.5})
    a = simulate(tethered_balloon(environment={
        "wind": {"profile": "uniform", "speed": 3.0}, "gusts": [{**gust, "axis": "y"}]}, **common))
    b = simulate(tethered_balloon(environment={
        "wind": {"profile": "uniform", "speed": 3.0, "direction_deg": 90.0},
        "gusts": [{**gust, "axis": "x", "amplitude": -2.0}]}, **common))
    pa, pb = a.dataset["position"].values, b.dataset["position"].values
    rotated = np.stack([-pa[..., 1], pa[..., 0], pa[..., 2]], axis=-1)
    assert np.max(np.abs(pa[..., 1])) > 0.1  # the gust moved it out of plane
    np.testing.assert_allclose(pb, rotated, atol=1e-4)


def test_failed_run_keeps_partial_results_and_names_time_and_node():
    """A violent gust tears the tether: the error says when and where, samples are kept."""
    sc = tethered_balloon(
        environment={"gusts": [{"shape": "step", "axis": "x", "amplitude": 300.0,
                                "start": 2.0, "duration": 0.5}]},
        balloon={"drag_coefficient": 0.5},
        simulation={"duration": 20.0, "output_interval": 0.25})
    with pytest.raises(IntegrationError) as info:
        simulate(sc)
    err = info.value
    assert err.time is not None and err.time > 2.0
    assert err.node is not None
    assert "t = " in str(err) and "node" in str(err)
    ds = err.partial.dataset
    assert ds.attrs["status"] == "failed"
    assert ds.sizes["time"] >= 8  # the samples before the gust are kept
    assert np.all(np.isfinite(ds["position"].values))
