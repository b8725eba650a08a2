"""Linear model: closed form against numerical differences, static gains against steady
states, the mass matrix against the right-hand side, invariance, the small-gust response."""
from __future__ import annotations

import json

import numpy as np
import pytest

from scenario_factory import tethered_balloon
from tetherdyn.analysis.steady_report import steady_state
from tetherdyn.cli import main
from tetherdyn.errors import LinearisationError
from tetherdyn.model.build import build_model
from tetherdyn.scenarios.loader import load_scenario
from tetherdyn.solvers.linearize import LinearModel, compare, linearize
from tetherdyn.solvers.steady import solve_steady

TOL = 1e-6
WIND = {"profile": "uniform", "speed": 5.0}
LOADS = {"drag_coefficient": 1.2, "tangential_drag_coefficient": 0.02,
         "added_mass_coefficient": 1.0, "axial_damping_ratio": 0.05, "elements": 8}
BALLOON = {"drag_coefficient": 0.4, "fluid_inertia": True}


def windy(**changes):
    data = {"environment": {"wind": WIND}, "tether": dict(LOADS), "balloon": dict(BALLOON)}
    for key, value in changes.items():
        data[key] = value if value is None else {**data.get(key, {}), **value}
    return tethered_balloon(**data)


CASES = {
    "balloon-drag": lambda: windy(),
    "bending": lambda: windy(tether={"bending": True, "youngs_modulus": 1e8}),
    "ship": lambda: windy(base={"kind": "ship"}),
    "still-air": lambda: tethered_balloon(tether={"elements": 8, "bending": True}),
    "sagging-line-in-wind": lambda: windy(balloon=None, top={"kind": "pinned",
                                                            "position": [80.0, 0.0, 20.0]}),
    "vhatb": lambda: load_scenario("vhatb", {"tether.elements": 8}),
    "vhatb-veering-ship": lambda: load_scenario("vhatb", {
        "tether.elements": 8, "environment.wind.file": "wind/vhatb-veering.csv",
        "base.kind": "ship"}),
    "aerostat-power-law": lambda: load_scenario("aerostat", {"tether.elements": 8}),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def both_routes(request):
    sc = CASES[request.param]()
    model = build_model(sc)
    st = solve_steady(model)
    assert st.converged, st.message
    return (request.param, model, linearize(model, "numerical", steady=st),
            linearize(model, "closed-form", steady=st))


def test_closed_form_agrees_with_numerical_differences(both_routes):
    name, _, num, closed = both_routes
    agreement = compare(num, closed)
    assert {"A", "B", "C", "D", "M", "K", "C_damping", "B_w"} <= set(agreement)
    for matrix, err in agreement.items():
        assert err["norm"] < TOL and err["entry"] < TOL, (name, matrix, err)


def test_both_routes_give_the_same_slow_eigenvalues(both_routes):
    """The pendulum-like modes rest on the small entries (geometric, drag, buoyancy)."""
    name, _, num, closed = both_routes
    a = np.linalg.eigvals(num.A)
    b = np.linalg.eigvals(closed.A)
    b = b[np.argsort(np.abs(b))]
    slow = b[np.abs(b) > 1e-9 * np.abs(b[-1])][:6]  # leave out a ship's rigid drift
    nearest = np.min(np.abs(a[None, :] - slow[:, None]), axis=1)
    assert np.all(nearest < 1e-6 * np.abs(slow)), (name, slow, nearest)


def test_names_sizes_and_equilibrium(both_routes):
    name, model, _, lm = both_routes
    nd = model.n_dof
    assert lm.state_names == model.state_names() and lm.A.shape == (2 * nd, 2 * nd)
    assert lm.B.shape == (2 * nd, len(lm.input_names)) and lm.C.shape == (len(lm.output_names), 2 * nd)
    ship = model.is_ship
    assert lm.n_control == (2 if ship else 0)
    assert lm.input_names[:lm.n_control] == ["thrust_x", "thrust_y"][:lm.n_control]
    assert lm.input_names[lm.n_control:] == ["wind_x_full", "wind_y_full", "wind_x_jet",
                                             "wind_y_jet", "wind_x_top", "wind_y_top"]
    assert ("ship_x" in lm.output_names) == ship
    model.thrust[:] = 0.0
    model.thrust[:2] = lm.u0 if ship else 0.0
    rate = model.rhs(0.0, lm.x0)
    assert np.max(np.abs(rate[nd:])) < 1e-6 * np.max(np.abs(lm.A[nd:, :nd]))
    rep = steady_state(None, model=model)
    lookup = {"balloon_altitude": rep.positions[-1, 2], "top_tension": rep.tension[-1],
              "base_tension": rep.tension[0], "balloon_x": rep.positions[-1, 0]}
    for key, value in lookup.items():
        assert lm.y0[lm.index("output", key)] == pytest.approx(value, rel=1e-9, abs=1e-9)


@pytest.mark.parametrize("case", ["balloon-drag", "vhatb"])
def test_static_gain_of_a_wind_offset_equals_the_change_of_steady_state(case):
    """D - C A^-1 B for wind_x_full against central differences of steady states whose
    wind speed is offset by +-1e-3 of its largest value (the wind blows along x at all
    heights in both cases, so that is the x offset)."""
    from tetherdyn.environment.wind import WindField

    sc = CASES[case]()
    model = build_model(sc)
    lm = linearize(model, "closed-form")
    col = lm.index("input", "wind_x_full")
    gain = lm.D[:, col] - lm.C @ np.linalg.solve(lm.A, lm.B[:, col])
    steady = model.wind_field.without_gusts()
    assert np.all(steady.table[:, 2] == 0.0) and steady.spec[1] == 1.0
    delta = 1e-3 * float(np.max(steady.table[:, 1]))
    outs = []
    for sign in (1.0, -1.0):
        table = steady.table.copy()
        table[:, 1] += sign * delta
        st = solve_steady(model, wind_field=WindField(steady.spec, table, np.zeros((0, 8))))
        assert st.converged
        outs.append(st)
    names = ["balloon_altitude", "top_tension", "base_tension", "balloon_x"]
    values = [lambda s: s.positions[-1, 2], lambda s: s.tension[-1], lambda s: s.tension[0],
              lambda s: s.positions[-1, 0]]
    for name, value in zip(names, values):
        fd = (value(outs[0]) - value(outs[1])) / (2 * delta)
        assert gain[lm.index("output", name)] == pytest.approx(fd, rel=2e-5), name


def test_mass_matrix_times_acceleration_is_the_force():
    """At any state at rest the right-hand side's acceleration is M^-1 F: checks the M
    that both routes share, away from the equilibrium (so F is not zero)."""
    from tetherdyn.numerics.tangent import mass_matrix

    model = build_model(windy())
    st = solve_steady(model)
    rng = np.random.default_rng(3)
    q = st.q + rng.normal(scale=0.05, size=st.q.size)
    force = model.static_forces(q)
    acc = model.rhs(0.0, np.concatenate([q, np.zeros_like(q)]))[model.n_dof:]
    np.testing.assert_allclose(mass_matrix(model) @ acc, force, rtol=1e-12, atol=1e-12 * np.abs(force).max())


def test_stiffness_turns_with_the_wind():
    """Wind turned by 90 degrees: K' = R K R^T with R the node-wise rotation (x, y) -> (-y, x)."""
    ref = linearize(windy(), "closed-form")
    turned = linearize(windy(environment={"wind": {**WIND, "direction_deg": 90.0}}), "closed-form")
    n = ref.n_dof // 3
    rot = np.kron(np.eye(n), np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]))
    np.testing.assert_allclose(turned.K, rot @ ref.K @ rot.T, atol=1e-9 * np.abs(ref.K).max())
    np.testing.assert_allclose(turned.C_damping, rot @ ref.C_damping @ rot.T,
                               atol=1e-9 * np.abs(ref.C_damping).max())


def test_linear_model_round_trips_through_its_file(tmp_path):
    lm = linearize(windy(base={"kind": "ship"}), "closed-form")
    back = LinearModel.load(lm.save(tmp_path / "linear.nc"))
    for name in ("A", "B", "C", "D", "M", "K", "C_damping", "B_u", "B_w", "B_wdot", "x0", "y0", "u0"):
        np.testing.assert_array_equal(getattr(back, name), getattr(lm, name))
    assert back.input_names == lm.input_names and back.output_names == lm.output_names
    assert back.state_names == lm.state_names and back.n_control == 2
    assert back.wind_bands == lm.wind_bands and back.input_units[0] == "N"


def test_bad_requests_are_refused():
    with pytest.raises(LinearisationError, match="allowed are numerical, closed-form or auto"):
        linearize(windy(), "symbolic")
    with pytest.raises(LinearisationError, match="extensible tether"):
        linearize(windy(tether={"model": "inextensible", "youngs_modulus": None}), "closed-form")
    with pytest.raises(KeyError, match="no output named"):
        linearize(windy(), "closed-form").index("output", "altitude")


def test_linear_response_to_a_small_gust_matches_the_nonlinear_model():
    from tetherdyn.validation.linear_vs_nonlinear import linear_vs_nonlinear_case

    result = linear_vs_nonlinear_case()
    assert result.passed, [c.as_dict() for c in result.checks if not c.passed]
    peak = max(abs(c.theory) for c in result.checks if c.quantity.startswith("peak balloon_x"))
    assert peak > 1e-3  # a visible response, m


def test_linearize_command(capsys, tmp_path):
    out = tmp_path / "lm.nc"
    code = main(["linearize", "lab-balloon", "--set", "tether.elements=6", "--method", "both",
                 "--out", str(out), "--json"])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["method"] == "closed-form" and doc["states"] == 36
    assert all(v["norm"] < TOL for v in doc["agreement"].values())
    assert LinearModel.load(out).output_names == doc["outputs"]
    assert main(["linearize", "lab-balloon", "--method", "symbolic"]) == 2
