"""Bending: the moment-balance shear forces against -grad of the spring energy,
and k_b (eq. 3.20) against the cantilever's F L^3 / 3EI."""
from __future__ import annotations

import numpy as np
import scipy.sparse.linalg as spla

from scenario_factory import STILL_AIR
from tetherdyn.model.build import build_model
from tetherdyn.numerics.differences import SparseDifferentiator
from tetherdyn.physics.tether import bending_forces, element_geometry
from tetherdyn.scenarios.schema.scenario import Scenario


def bending_energy(r: np.ndarray, kb: np.ndarray) -> complex:
    """U = sum_i 1/2 k_b,i beta_i^2 with beta_i the angle between links i and i+1.

    Written with numpy operations that accept complex input (complex-step gradient).
    """
    d = r[1:] - r[:-1]
    e = d / np.sqrt(np.sum(d * d, axis=1))[:, None]
    cos_beta = np.sum(e[:-1] * e[1:], axis=1)
    beta = np.arccos(cos_beta)
    return 0.5 * np.sum(kb[1:-1] * beta**2)


def test_shear_forces_equal_minus_gradient_of_bending_energy():
    rng = np.random.default_rng(7)
    n_nodes = 9
    kb = rng.uniform(0.5, 2.0, n_nodes)
    kb[[0, -1]] = 0.0
    h = 1e-30
    for _ in range(20):
        # random 3-D polyline with bends up to ~100 degrees and uneven link lengths
        steps = rng.normal(size=(n_nodes - 1, 3)) + np.array([0.0, 0.0, 1.5])
        r = np.vstack([np.zeros(3), np.cumsum(steps, axis=0)])
        length = np.zeros(n_nodes - 1)
        unit = np.zeros((n_nodes - 1, 3))
        element_geometry(r, length, unit)
        force = np.zeros((n_nodes, 3))
        moment = np.zeros(n_nodes)
        bending_forces(length, unit, kb, moment, force)
        grad = np.zeros_like(r)
        for i in range(n_nodes):
            for a in range(3):
                rc = r.astype(complex)
                rc[i, a] += 1j * h
                grad[i, a] = bending_energy(rc, kb).imag / h
        scale = np.max(np.abs(force))
        assert scale > 0.1
        assert np.max(np.abs(force + grad)) < 1e-8 * scale
        # |M_i| = k_b beta_i
        e = unit
        beta = np.arccos(np.clip(np.sum(e[:-1] * e[1:], axis=1), -1, 1))
        np.testing.assert_allclose(moment[1:-1], kb[1:-1] * beta, rtol=1e-12)


def _cantilever(n_elements: int) -> Scenario:
    return Scenario.model_validate({
        "name": "cantilever", "environment": STILL_AIR,
        "tether": {"length": 2.0, "elements": n_elements, "outer_diameter": 0.02,
                   "wall_density": 1e-6, "youngs_modulus": 2.0e11, "bending": True,
                   "drag_coefficient": 0.0, "buoyancy": False, "slack": False},
        "base": {"kind": "fixed", "clamped": True}, "top": {"kind": "free"},
        "simulation": {"initial": "vertical"}})


def test_cantilever_tip_deflection_matches_euler_bernoulli():
    """Clamped base, free tip, small lateral tip force F: deflection F L^3 / (3 EI)."""
    for n_elements in (4, 10, 25):
        sc = _cantilever(n_elements)
        model = build_model(sc)
        from tetherdyn.solvers.steady import straight_configuration
        q0 = model.pack(straight_configuration(model, stretch=0.0))[: model.n_dof]
        tip_x = model.dof[-1, 0]
        tip_force = np.zeros(model.n_dof)
        ei = model.tether.flexural_rigidity
        length = sc.tether.length
        force = 1e-6 * 3.0 * ei / length**2  # tip deflection ~1e-6 L: linear regime
        tip_force[tip_x] = force
        pattern = model.jacobian_sparsity()[model.n_dof:, : model.n_dof]
        jac = SparseDifferentiator(pattern, np.full(model.n_dof, 1e-3), rel_step=1e-6)(
            model.static_forces, q0)
        dq = spla.spsolve(jac.tocsc(), -(model.static_forces(q0) + tip_force))
        deflection = dq[tip_x]
        expected = force * length**3 / (3.0 * ei)
        assert abs(deflection / expected - 1.0) < 1e-6, (n_elements, deflection, expected)
