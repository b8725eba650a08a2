"""The input models side by side (control.comparison) and the gusted-state design (control.cross_wind)."""
from __future__ import annotations

import numpy as np
import pytest
from test_ship_input import ship_case

from scenario_factory import tethered_balloon
from tetherdyn.control.comparison import VARIANTS, compare_inputs
from tetherdyn.control.cross_wind import held_offset
from tetherdyn.errors import ScenarioError
from tetherdyn.model.build import build_model
from tetherdyn.solvers.linearize import linearize
from tetherdyn.solvers.steady import solve_steady

LOW_GUST = {"shape": "one-minus-cosine", "amplitude": 2.0, "altitude": [0.0, 200.0], "taper": 0.0}


@pytest.mark.slow
def test_input_models_side_by_side_on_a_small_ship():
    sc = ship_case()
    variants = {k: VARIANTS[k] for k in ("dp-motion", "thrust-isotropic")}
    variants["dp-motion"] = {"ship": {"input": "motion", "dp": {"natural_frequency": 0.5}}}
    out = compare_inputs(sc, variants=variants, gusts=[("in-plane", 20.0)], after_gust=20.0,
                         gust=LOW_GUST)
    assert [m["input"] for m in out["medians"]] == ["dp-motion", "thrust-isotropic"]
    for row, med in zip(out["rows"], out["medians"]):
        assert row["altitude_reduction_pct"] == med["altitude_reduction_pct"]  # one gust each
        assert row["closed_altitude_deviation_m"] < row["open_altitude_deviation_m"]
        # the reference never asks for more than the limits (the DP loop follows it)
        assert row["closed_ship_speed_fraction"] <= 1.0 + 1e-6
    motion = out["rows"][0]
    assert motion["open_ship_peak_displacement_m_horizontal"] < 0.2  # the DP holds station


def test_unknown_feedback_is_refused_before_any_run():
    for bad in ("kalman", ("full-state", "observer"), ()):
        with pytest.raises(ScenarioError, match="allowed are full-state, output"):
            compare_inputs(ship_case(), feedback=bad)


@pytest.mark.slow
def test_output_feedback_columns_for_both_input_models():
    """vhatb-ship, N = 6, one in-plane gust: each input model gets a full-state and an
    output-feedback row against one shared open loop; the LQG loop reduces the altitude and
    keeps within the ship's limits, and its disk margin is the sampled LQG loop's."""
    from tetherdyn.scenarios.loader import load_scenario

    sc = load_scenario("vhatb-ship", {"tether.elements": 6})
    variants = {k: VARIANTS[k] for k in ("dp-motion", "thrust-isotropic")}
    out = compare_inputs(sc, variants=variants, gusts=[("in-plane", 120.0)], after_gust=120.0,
                         feedback=("full-state", "output"))
    rows = {(r["input"], r["feedback"]): r for r in out["rows"]}
    assert list(rows) == [(i, f) for i in variants for f in ("full-state", "output")]
    assert [(m["input"], m["feedback"]) for m in out["medians"]] == list(rows)
    for name in variants:
        full, lqg = rows[(name, "full-state")], rows[(name, "output")]
        assert lqg["open_altitude_deviation_m"] == full["open_altitude_deviation_m"]  # one open loop
        assert lqg["closed_altitude_deviation_m"] < lqg["open_altitude_deviation_m"]
        assert lqg["closed_ship_speed_fraction"] <= 1.0 + 1e-6
        assert 0.0 < lqg["disk_margin"] < 2.0 and lqg["disk_margin"] != full["disk_margin"]


def _altitude(model, wind):
    st = solve_steady(model, wind_field=wind)
    assert st.converged
    model.rhs_into(0.0, st.state, np.empty_like(st.state), wind)
    return float(model.work.r[-1, 2])


def test_gusted_state_makes_the_cross_wind_effect_first_order():
    """The linear model about the steady state under a held cross-wind w_c predicts the
    steady altitude's sensitivity to the cross-wind (central differences of nonlinear steady
    states at w_c +- 0.05 m/s); about w_c = 0 that sensitivity is zero (even in w_y)."""
    sc = tethered_balloon(environment={"wind": {"profile": "uniform", "speed": 5.0}},
                          balloon={"drag_coefficient": 0.5}, tether={"drag_coefficient": 1.2})
    band = (-np.inf, np.inf)
    gains = {}
    for wc in (0.0, 2.0):
        model = build_model(sc)
        steady_wind = model.wind_field
        model.wind_field = held_offset(steady_wind, 1, wc, band, 0.0)
        lm = linearize(model, "closed-form")
        j = lm.input_names.index("wind_y_full")
        i = lm.output_names.index("balloon_altitude")
        x = np.linalg.solve(lm.A, -lm.B[:, j])
        gains[wc] = float(lm.C[i] @ x + lm.D[i, j])
        eps = 0.05
        fd = (_altitude(build_model(sc), held_offset(steady_wind, 1, wc + eps, band, 0.0))
              - _altitude(build_model(sc), held_offset(steady_wind, 1, wc - eps, band, 0.0))) / (2 * eps)
        if wc > 0:
            assert gains[wc] == pytest.approx(fd, rel=2e-3)
            assert gains[wc] < 0.0  # more relative wind: more drag, the balloon blown down
    assert abs(gains[0.0]) < 1e-6 * abs(gains[2.0])
