"""Newton vs Lagrange: the production accelerations equal those of the energy method.

Both models with a balloon at the top, the base fixed at the origin, drag of the
tether (normal and tangential) and the balloon in a sheared wind, weight, buoyancy,
the balloon's added mass; for the extensible tether also the axial springs,
dashpots (Rayleigh dissipation) and rotational springs. Conditions the Lagrangian
derivation needs (docs/energy-method.md): constant air density, no tether added
mass (normal-only, configuration-dependent), all elements stretched (no slack).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from scenario_factory import tethered_balloon
from tetherdyn.energy import PARAMETERS, lagrangian_system
from tetherdyn.model.build import build_model

STATES = 100
TOLERANCE = 1e-9
WIND = {"profile": "power", "reference_speed": 5.0, "reference_altitude": 10.0, "exponent": 1.0,
        "direction_deg": 30.0}


def production_model(kind: str, n: int):
    tether = {"model": "inextensible" if kind == "chain" else "extensible", "elements": n,
              "length": 10.0 * n, "outer_diameter": 0.02, "wall_density": 1000.0,
              "drag_coefficient": 1.2, "tangential_drag_coefficient": 0.1,
              "added_mass_coefficient": 0.0, "buoyancy": True}
    if kind == "extensible":
        tether.update(youngs_modulus=3.2e7, axial_damping=100.0, bending=True,
                      flexural_rigidity=500.0)
    sc = tethered_balloon(tether=tether, balloon={
        "diameter": 3.0, "envelope_mass": 3.0, "gas_mass": 2.0, "drag_coefficient": 0.4,
        "added_mass_coefficient": 0.5})
    sc.environment.wind = WIND  # validated on assignment; replaces the still air
    return build_model(sc)


def parameters(model) -> np.ndarray:
    """The derivation's parameter vector (PARAMETERS order) of a production model."""
    tp, b, env = model.tether, model.balloon, model.scenario.environment
    wind = env.wind
    shear = wind.reference_speed / wind.reference_altitude
    psi = math.radians(wind.direction_deg)
    extensible = tp.axial_rigidity < math.inf
    values = dict(
        l=tp.element_length, mu=tp.mass_per_length, g=model.gravity, rho=env.air_density,
        d=tp.outer_diameter, cdn=tp.drag_coefficient, cdt=tp.tangential_drag_coefficient,
        vol=b.volume, area=b.frontal_area, mb=b.mass, cdb=b.drag_coefficient,
        cab=b.added_mass_coefficient, sx=shear * math.cos(psi), sy=shear * math.sin(psi),
        k=tp.element_stiffness if extensible else 0.0, c=tp.element_damping if extensible else 0.0,
        kb=tp.rotational_stiffness)
    return np.array([values[name] for name in PARAMETERS])


def random_directions(rng, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Polar angles 0.3..1.2 rad (rising, leaning links), any azimuth."""
    return rng.uniform(0.3, 1.2, n), rng.uniform(-math.pi, math.pi, n)


def chain_state(rng, n: int) -> tuple[np.ndarray, np.ndarray]:
    theta, phi = random_directions(rng, n)
    q = np.column_stack([theta, phi]).ravel()
    return q, rng.normal(0.0, 0.3, 2 * n)  # rad, rad/s


def extensible_state(rng, n: int, ell: float) -> tuple[np.ndarray, np.ndarray]:
    theta, phi = random_directions(rng, n)
    e = np.column_stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)])
    stretched = ell * rng.uniform(1.001, 1.03, n)
    r = np.cumsum(e * stretched[:, None], axis=0)
    return r.ravel(), rng.normal(0.0, 1.0, 3 * n)  # m, m/s


def relative_error(a, b) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def chain_tensions(system, model, r, v, acc, p) -> np.ndarray:
    """Link tensions [N] from Newton's law on each node, top down, with the Lagrangian
    accelerations: M_i a_i = F_i + T_i e_i - T_{i-1} e_{i-1}."""
    force = system.applied_forces(r, v, p)
    mass = model.node_mass.copy()
    mass[-1] += model.balloon.added_mass_coefficient * p[PARAMETERS.index("rho")] * model.balloon.volume
    e = np.diff(r, axis=0) / p[PARAMETERS.index("l")]
    tension = np.zeros(model.n_nodes - 1)
    pull = np.zeros(3)  # T_i e_i of the link above node i
    for i in range(model.n_nodes - 1, 0, -1):
        tension[i - 1] = e[i - 1] @ (force[i] + pull - mass[i] * acc[i])
        pull = tension[i - 1] * e[i - 1]
    return tension


@pytest.mark.parametrize("n", [2, 3, 4])
@pytest.mark.parametrize("kind", ["chain", "extensible"])
def test_newton_equals_lagrange(kind, n):
    model = production_model(kind, n)
    system = lagrangian_system(kind, n)
    p = parameters(model)
    rng = np.random.default_rng(1000 * n + len(kind))
    nd = model.n_dof
    worst = worst_tension = 0.0
    for _ in range(STATES):
        if kind == "chain":
            q, u = chain_state(rng, n)
        else:
            q, u = extensible_state(rng, n, model.tether.element_length)
        qdd = system.accelerations(q, u, p)
        r, v = system.node_positions(q, p), system.node_velocities(q, u, p)
        expected = system.node_accelerations(q, u, qdd, p)[1:]
        y = model.pack(r, v)
        np.testing.assert_allclose(y[:nd], r[1:].ravel(), rtol=0, atol=1e-12 * model.tether.length)
        acc = model.rhs(0.0, y)[nd:].reshape(-1, 3)
        worst = max(worst, relative_error(acc, expected))
        if kind == "chain":
            tension = chain_tensions(system, model, r, v, np.vstack([np.zeros(3), expected]), p)
            worst_tension = max(worst_tension, relative_error(model.work.tension, tension))
    assert worst < TOLERANCE, f"max relative acceleration error {worst:.2e}"
    assert worst_tension < TOLERANCE, f"max relative tension error {worst_tension:.2e}"


def test_derivation_has_the_loads_it_claims():
    """Guard against a vacuous comparison: every load term moves the accelerations."""
    model = production_model("extensible", 3)
    system = lagrangian_system("extensible", 3)
    p = parameters(model)
    q, u = extensible_state(np.random.default_rng(7), 3, model.tether.element_length)
    base = system.accelerations(q, u, p)
    for name in ("k", "c", "kb", "cdn", "cdt", "cdb", "cab", "sx", "rho"):
        changed = p.copy()
        changed[PARAMETERS.index(name)] *= 1.5
        assert relative_error(system.accelerations(q, u, changed), base) > 1e-6, name
