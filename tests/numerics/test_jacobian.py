"""The analytic banded Jacobian of the native integrator against central differences."""
from __future__ import annotations

import numpy as np
import pytest

from scenario_factory import tethered_balloon
from tetherdyn.model.build import build_model
from tetherdyn.numerics.banded import band_half_width
from tetherdyn.numerics.jacobian import acceleration_jacobian_analytic, analytic_jacobian_work
from tetherdyn.solvers.steady import solve_steady


def _dense(band, kb):
    n = band.shape[0]
    out = np.zeros((n, n))
    for i in range(n):
        for j in range(max(0, i - kb), min(n, i + kb + 1)):
            out[i, j] = band[i, j - i + kb]
    return out


def _central(model, t, y):
    n = model.n_dof
    jac = np.zeros((n, 2 * n))
    f1, f2 = np.empty_like(y), np.empty_like(y)
    for col in range(2 * n):
        h = 1e-6 * max(1.0, abs(y[col]))
        yp, ym = y.copy(), y.copy()
        yp[col] += h
        ym[col] -= h
        model.rhs_into(t, yp, f1)
        model.rhs_into(t, ym, f2)
        jac[:, col] = (f1 - f2)[n:] / (2 * h)
    return jac


WINDS = {
    "uniform": {"wind": {"profile": "uniform", "speed": 4.0}},  # constant air density
    "power-law": {"atmosphere": "ussa1976",
                  "wind": {"profile": "power", "reference_speed": 3.0, "exponent": 0.2,
                           "direction_deg": 20.0}},
    "veering-table": {"atmosphere": "ussa1976",
                      "wind": {"profile": "table", "file": "vhatb-veering"}, "wind_scale": 8.0},
}


@pytest.mark.parametrize("bending", [False, True])
@pytest.mark.parametrize("wind", sorted(WINDS))
def test_analytic_jacobian_equals_central_differences(bending, wind):
    """A moving state inside a gust, with drag, dashpots and (optionally) bending, in a
    uniform, power-law or tabulated (veering) wind. The mass matrix is constant (no added
    mass of the tether or the balloon) so the analytic Jacobian has no omitted (dM/dq) a
    term here; the density gradient and the wind shear enter through the drag."""
    sc = tethered_balloon(
        environment={"gusts": [{"shape": "one-minus-cosine", "axis": "y", "amplitude": 2.0,
                                "start": 0.0, "duration": 10.0}]},
        tether={"drag_coefficient": 1.2, "tangential_drag_coefficient": 0.02,
                "axial_damping": 5.0e4, "bending": bending, "outer_diameter": 0.02},
        balloon={"drag_coefficient": 0.4, "added_mass_coefficient": 0.0})
    for key, value in WINDS[wind].items():  # replaces the factory's still-air wind whole
        setattr(sc.environment, key, value)
    model = build_model(sc)
    st = solve_steady(model)
    assert_analytic_matches_differences(model, perturbed(model, st.state), 3.0)


def perturbed(model, state, seed: int = 3):
    """``state`` with seeded random offsets: 0.05 m on positions, 0.2 m/s on velocities."""
    rng = np.random.default_rng(seed)
    return state + np.concatenate([rng.normal(0, 0.05, model.n_dof), rng.normal(0, 0.2, model.n_dof)])


def assert_analytic_matches_differences(model, y, t):
    """The banded analytic d(acc)/dq and d(acc)/dq' at (t, y) equal central differences to
    1e-6 of their largest entry; returns (reach, band half-width, the Jacobian work arrays)."""
    reach = model.coupling_reach()
    kb = band_half_width(model.dof, reach)
    work = analytic_jacobian_work(model.n_nodes, model.n_dof, reach, kb)
    acceleration_jacobian_analytic(t, y, model.kernel_args(), model.dof, reach, kb, work)
    ref = _central(model, t, y)
    n = model.n_dof
    for mine, theirs in ((_dense(work[-2], kb), ref[:, :n]), (_dense(work[-1], kb), ref[:, n:])):
        scale = np.max(np.abs(theirs))
        assert scale > 0
        assert np.max(np.abs(mine - theirs)) < 1e-6 * scale
    return reach, kb, work
