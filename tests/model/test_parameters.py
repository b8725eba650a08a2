"""Derived coefficients: the damping-ratio rules of eqs. 3.5-3.7 against the model's modes."""
from __future__ import annotations

import math

import numpy as np
import pytest

from scenario_factory import hanging_chain
from tetherdyn.model.build import build_model
from tetherdyn.model.parameters import rotational_stiffness, sample_damping_coefficient
from tetherdyn.numerics.differences import SparseDifferentiator
from tetherdyn.scenarios.schema.tether import BendingRule
from tetherdyn.solvers.steady import solve_steady


def _first_axial_mode(model, q_eq):
    """(omega_n, zeta) of the lowest mode whose shape is mainly vertical."""
    n = model.n_dof
    y = np.concatenate([q_eq, np.zeros(n)])
    jac = SparseDifferentiator(model.jacobian_sparsity(), np.full(2 * n, 1e-4), 1e-7)(
        lambda x: model.rhs(0.0, x), y).toarray()
    values, vectors = np.linalg.eig(jac)
    z_dofs = model.dof[model.dof[:, 2] >= 0, 2]
    vertical = np.array([np.linalg.norm(v[z_dofs]) / np.linalg.norm(v[:n]) for v in vectors.T])
    candidates = [(abs(lam), lam) for lam, share in zip(values, vertical)
                  if share > 0.99 and lam.imag > 0]
    lam = min(candidates, key=lambda c: c[0])[1]
    return abs(lam), -lam.real / abs(lam)


@pytest.mark.parametrize("zeta", [0.01, 0.05])
def test_default_sample_ratio_is_the_first_axial_mode_of_the_tether(zeta):
    """No sample mass: the given ratio is that of the tether's own first axial mode."""
    model = build_model(hanging_chain(tether={"axial_damping_ratio": zeta, "elements": 30}))
    st = solve_steady(model)
    omega, measured = _first_axial_mode(model, st.q)
    tp = model.tether
    c = math.sqrt(tp.axial_rigidity / tp.mass_per_length)
    assert omega == pytest.approx(math.pi / 2 * c / tp.length, rel=2e-3)  # fixed-free rod
    assert measured == pytest.approx(zeta, rel=2e-3)


def test_sample_mass_rule_is_eq_3_6():
    ea, length, mass, zeta = 2.0e6, 3.0, 40.0, 0.03
    ba = sample_damping_coefficient(zeta, ea, length, mass, 1.0)
    k_s = ea / length
    assert ba == pytest.approx(2 * zeta * math.sqrt(k_s * mass) * length, rel=1e-14)
    # the dashpot's damping ratio on that one-degree-of-freedom sample is zeta
    assert (ba / length) / (2 * math.sqrt(k_s * mass)) == pytest.approx(zeta, rel=1e-14)


def test_cantilever_rule_sums_eq_3_20():
    ei, n, ell = 7.0, 9, 0.3
    total = sum((j - 1) * (2 * n - j) for j in range(1, n + 1))
    expected = 3 * ei * total / (2 * n**3 * ell)
    assert rotational_stiffness(ei, n, ell, BendingRule.cantilever) == pytest.approx(expected, rel=1e-14)
    assert rotational_stiffness(ei, n, ell, BendingRule.simple) == pytest.approx(ei / ell)
