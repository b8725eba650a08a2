"""The LQR ship controller on the 20 km balloon (vhatb-ship): design, CLI, nonlinear gusts.

The fast tests use 10 elements and 12-minute runs; the slow test repeats the gust
comparison at the scenario's 50 elements and prints the numbers of docs/control.md.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from tetherdyn.cli import main
from tetherdyn.control.closed_loop import compare_open_closed, controller_for
from tetherdyn.control.design import design_for_scenario
from tetherdyn.control.performance import CASES, SampledPlant, gust_scenario
from tetherdyn.errors import ScenarioError
from tetherdyn.scenarios.loader import load_scenario


@pytest.fixture(scope="module")
def small():
    sc = load_scenario("vhatb-ship", {"tether.elements": 10})
    lm, design = design_for_scenario(sc)
    return sc, lm, design


def test_design_is_stable_continuous_and_sampled(small):
    sc, lm, design = small
    assert np.max(design.open_loop_poles.real) > -1e-9  # the free ship drifts: marginal
    assert design.max_real_pole < 0.0
    plant = SampledPlant.from_linear_model(lm, sc.control.interval)
    assert plant.closed_loop_radius(design.K) < 1.0
    assert design.info["riccati_residual"] < 1e-9


def _report(label, result):
    crit = ("altitude_deviation_m", "stress_increase_Pa")
    print(f"\n{label}: open {[result['open'][k] for k in crit]}, closed {[result['closed'][k] for k in crit]}, "
          f"reductions {[round(result[k + '_reduction_pct'], 1) for k in crit]} %, ship "
          f"{result['closed']['ship_peak_displacement_m_horizontal']:.0f} m, "
          f"{result['closed']['ship_peak_speed_m_s_horizontal']:.2f} m/s, "
          f"{result['closed']['ship_peak_thrust_N_horizontal'] / 1e6:.2f} MN")


@pytest.mark.parametrize("case", list(CASES))
def test_feedback_reduces_the_critical_parameters(small, case):
    """Nonlinear runs, open loop (steady thrust held) vs closed loop, a 10 m/s jet gust."""
    sc, lm, design = small
    result = compare_open_closed(gust_scenario(sc, case, duration=720.0), design, interval=sc.control.interval)
    _report(case, result)
    assert result["open"]["altitude_deviation_m"] > 0.0 and result["open"]["stress_increase_Pa"] > 0.0
    # a substantive reduction of both, by a controller within the ship's thrust limit
    assert result["altitude_deviation_m_reduction_pct"] > 30.0
    assert result["stress_increase_Pa_reduction_pct"] > 30.0
    assert result["closed"]["ship_thrust_fraction"] <= 1.0


@pytest.mark.slow
@pytest.mark.parametrize("case", list(CASES))
def test_feedback_reduces_the_critical_parameters_full(case):
    sc = load_scenario("vhatb-ship")
    _, design = design_for_scenario(sc)
    result = compare_open_closed(gust_scenario(sc, case, duration=1200.0), design, interval=sc.control.interval)
    _report(f"{case} (N = {sc.tether.elements})", result)
    assert result["altitude_deviation_m_reduction_pct"] > 30.0
    assert result["stress_increase_Pa_reduction_pct"] > 30.0


def test_control_command_and_run_with_the_gain(tmp_path, capsys):
    gain = tmp_path / "K.nc"
    common = ["vhatb-ship", "--set", "tether.elements=6"]
    assert main(["control", *common, "--out", str(gain), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["max_real_pole"] < 0.0 and gain.is_file()
    assert set(doc["margins"]) == {"thrust_x", "thrust_y", "simultaneous"}
    assert doc["margins"]["thrust_x"]["phase_margin_deg"] >= 60.0 - 1e-6  # LQR guarantee
    weights = tmp_path / "w.toml"
    weights.write_text("[weights]\neffort = 10.0\n", encoding="utf-8")
    assert main(["control", *common, "--weights", str(weights), "--out", str(tmp_path / "K10.nc"), "--json"]) == 0
    cheap = json.loads(capsys.readouterr().out)
    assert cheap["weights"]["effort"] == 10.0 and cheap["gain_norm"] < doc["gain_norm"]
    weights.write_text("[weights]\nefort = 10.0\n", encoding="utf-8")
    assert main(["control", *common, "--weights", str(weights), "--out", str(tmp_path / "K11.nc")]) == 2
    assert "efort" in capsys.readouterr().err
    assert main(["run", *common, "--set", "control.enabled=false", "--controller", str(gain),
                 "--duration", "20", "--no-progress", "--json", "--out", str(tmp_path / "r.nc")]) == 0
    run = json.loads(capsys.readouterr().out)
    assert run["status"] == "completed"
    assert run["summary"]["control_updates"] == 20
    assert 0.0 < run["summary"]["ship_thrust_fraction"] <= 1.0


def test_control_needs_a_ship(capsys):
    assert main(["control", "vhatb", "--set", "tether.elements=6"]) == 2
    assert "ship" in capsys.readouterr().err


def test_gain_of_another_discretisation_is_refused(tmp_path, small):
    from tetherdyn.control.design_io import save_design

    _, _, design = small
    path = save_design(design, tmp_path / "K10.nc")
    with pytest.raises(ScenarioError, match="states do not match"):
        controller_for(load_scenario("vhatb-ship", {"tether.elements": 12}), gain_file=path)
