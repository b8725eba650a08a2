"""End forces F_A, F_B (MoorPy/MoorDyn convention) in the steady state and the run results."""
from __future__ import annotations

import math

import numpy as np
import pytest

from scenario_factory import tethered_balloon
from tetherdyn.analysis.steady_report import steady_state
from tetherdyn.model.build import build_model
from tetherdyn.model.end_forces import end_forces
from tetherdyn.solvers.simulate import simulate
from tetherdyn.solvers.steady import solve_steady

WIND = {"profile": "uniform", "speed": 4.0}


def _windy(**changes):
    return tethered_balloon(environment={"wind": WIND}, balloon={"drag_coefficient": 0.4},
                            **changes)


def test_top_force_is_minus_the_balloons_net_force():
    """At rest the balloon node balances its own forces against the tether's: F_B equals
    minus (net lift (rho V - m) g e_z + drag 1/2 rho Cd A |U| U), computed here by hand."""
    sc = _windy(tether={"drag_coefficient": 1.0, "elements": 12})
    rep = steady_state(sc)
    assert rep.converged, rep.message
    model = build_model(sc)
    b, rho = model.balloon, sc.environment.air_density
    balloon = np.array([0.5 * rho * 0.4 * b.frontal_area * 4.0**2, 0.0,
                        (rho * b.volume - b.mass) * model.gravity])
    np.testing.assert_allclose(rep.top_force, -balloon, rtol=1e-9, atol=1e-9 * balloon[2])
    # and it is not the last element's tension: the top node's share of the line's
    # weight, buoyancy and drag makes the difference
    assert abs(np.linalg.norm(rep.top_force) - rep.tension[-1]) > 1e-4 * rep.tension[-1]


def _solved_line(sc):
    """(model, steady state, F_A, F_B, wet weight of the whole line [N]) of a balloon-less line."""
    model = build_model(sc)
    st = solve_steady(model)
    assert st.converged, st.message
    f_a, f_b = end_forces(model, 0.0, st.state)
    tp = model.tether
    wet = (tp.mass_per_length - sc.environment.air_density * tp.outer_area) * model.gravity * tp.length
    return model, st, f_a, f_b, wet


def test_end_forces_of_a_line_between_supports_carry_its_weight():
    """No wind, line between two supports: F_A + F_B = -(w L) e_z (w the wet weight per
    metre), horizontal components equal and opposite (MoorPy's fAV + fBV = -w L)."""
    sc = tethered_balloon(balloon=None, top={"kind": "pinned", "position": [60.0, 0.0, 20.0]},
                          tether={"elements": 16})
    model, st, f_a, f_b, wet = _solved_line(sc)
    tp = model.tether
    np.testing.assert_allclose(f_a + f_b, [0.0, 0.0, -wet], atol=1e-9 * wet)
    assert f_a[0] > 0.0 and f_b[0] < 0.0  # each support is pulled towards the other
    # the line leaves each end along its end element: F_A is T_1 e_1 plus node 0's share
    unit = (st.positions[1] - st.positions[0]) / np.linalg.norm(st.positions[1] - st.positions[0])
    share = np.array([0.0, 0.0, -0.5 * wet / tp.elements])
    np.testing.assert_allclose(f_a, st.tension[0] * unit + share, rtol=1e-9)


def test_run_records_the_end_forces():
    """`tetherdyn run` stores top_force (F_B) beside base_force (F_A); a run started at the
    steady state stays there, so both equal the steady report's at every sample."""
    sc = _windy(tether={"elements": 6}, simulation={"duration": 2.0, "output_interval": 0.5})
    rep = steady_state(sc)
    ds = simulate(sc).dataset
    assert ds["top_force"].attrs["units"] == "N" and ds["top_force"].dims == ("time", "xyz")
    scale = np.linalg.norm(rep.top_force)
    np.testing.assert_allclose(ds["top_force"].values, np.tile(rep.top_force, (5, 1)),
                               atol=1e-6 * scale)
    np.testing.assert_allclose(ds["base_force"].values, np.tile(rep.base_force, (5, 1)),
                               atol=1e-6 * scale)
    assert math.isclose(float(ds["top_force"].values[0, 2]), float(rep.top_force[2]), rel_tol=1e-6)


@pytest.mark.parametrize("clamped", [False, True])
def test_a_clamped_top_counts_both_held_nodes(clamped):
    """With bending and a clamped top both held nodes carry the line: still F_A + F_B = -W."""
    sc = tethered_balloon(balloon=None, top={"kind": "pinned", "position": [50.0, 0.0, 30.0],
                                             "clamped": clamped, "clamp_direction": [-1.0, 0.0, 0.0]},
                          tether={"elements": 12, "bending": True, "youngs_modulus": 1e8})
    model, st, f_a, f_b, wet = _solved_line(sc)
    np.testing.assert_allclose(f_a + f_b, [0.0, 0.0, -wet], atol=1e-8 * wet)
