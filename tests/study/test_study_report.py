"""The study report's parts without running the study: the composite strength check against
hand-computed cases, numbers in the prose taken from the scenario, the verdict's ship and
settling checks, the modes tables, and the HTML document (contents, figures, views)."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest

from tetherdyn.scenarios.loader import load_scenario
from tetherdyn.scenarios.schema.tether import WallAllowables
from tetherdyn.study.content import build_report
from tetherdyn.study.facts import band_sentence, scenario_facts, system_sentence, weights_sentence
from tetherdyn.study.strength import governing, strength_ratio, tsai_hill_index
from tetherdyn.study.verdict import summary_lines, verdict

MPA = 1e6
ALLOW = WallAllowables()


# --------------------------------------------------------------------------- strength
@pytest.mark.parametrize("axial, hoop, allowable", [
    (ALLOW.axial_tension, 0.0, ALLOW.axial_tension),
    (-ALLOW.axial_compression, 0.0, ALLOW.axial_compression),
    (0.0, ALLOW.hoop_tension, ALLOW.hoop_tension),
    (0.0, -ALLOW.hoop_compression, ALLOW.hoop_compression)])
def test_uniaxial_stress_at_the_allowable_has_strength_ratio_one(axial, hoop, allowable):
    assert strength_ratio(axial, hoop, ALLOW) == pytest.approx(1.0, rel=1e-12)
    # and under half the allowable the ratio is 2: R = allowable / stress
    assert strength_ratio(0.5 * axial, 0.5 * hoop, ALLOW) == pytest.approx(2.0, rel=1e-12)


def test_tsai_hill_biaxial_hand_case():
    """sigma_a = 420, sigma_h = 280 MPa on X_a = 840, X_h = 560 MPa:
    I = 0.25 - 420*280/840^2 + 0.25 = 1/3 by hand, so R = sqrt(3)."""
    assert tsai_hill_index(420 * MPA, 280 * MPA, ALLOW) == pytest.approx(1.0 / 3.0, rel=1e-12)
    assert strength_ratio(420 * MPA, 280 * MPA, ALLOW) == pytest.approx(math.sqrt(3.0), rel=1e-12)
    # the interaction term relieves a biaxial tension: below the larger uniaxial index
    assert tsai_hill_index(420 * MPA, 280 * MPA, ALLOW) < 0.5


def test_compression_uses_the_compressive_allowable():
    """A compressive axial stress of 70.5 MPa is half the 141 MPa allowable: R = 2, whereas the
    tensile allowable would give 840/70.5."""
    assert strength_ratio(-70.5 * MPA, 0.0, ALLOW) == pytest.approx(2.0, rel=1e-12)


def test_governing_adds_the_gust_increase_where_it_hurts():
    axial = np.array([100.0, 400.0, 200.0]) * MPA
    hoop = np.array([300.0, 0.0, 100.0]) * MPA
    g = governing(axial, hoop, ALLOW, 20 * MPA)
    ratios = strength_ratio(axial + 20 * MPA, hoop, ALLOW)
    assert g["strength_ratio"] == pytest.approx(ratios.min()) and g["index"] == int(np.argmin(ratios))


def test_vhatb_wall_fails_the_creep_rupture_allowance():
    """The steady VHATB wall (492 MPa longitudinal, 323 MPa hoop, the review's hand check)
    by hand: I = 0.343 - 0.225 + 0.333 = 0.451, R = 1.49 < 3."""
    r = float(strength_ratio(492 * MPA, 323 * MPA, ALLOW))
    index = (492 / 840) ** 2 - 492 * 323 / 840**2 + (323 / 560) ** 2
    assert r == pytest.approx(1 / math.sqrt(index), rel=1e-12)
    assert r < ALLOW.required_strength_ratio


# --------------------------------------------------------------------------- numbers from data
def test_prose_numbers_come_from_the_scenario():
    f = scenario_facts(load_scenario("vhatb-ship"))
    text = system_sentence(f)
    assert "20022 m long" in text and "200/100 mm" in text
    assert "100,000 t plus 50,000 t of added mass" in text and "3 MN of thrust" in text
    w = weights_sentence(f)
    assert w.startswith("3 m of altitude, 3 MPa of stress")
    changed = scenario_facts(load_scenario("vhatb-ship", {
        "base.ship.mass": 2.0e8, "tether.length": 21000.0, "control.weights.stress": 7.0e6}))
    assert "200,000 t plus" in system_sentence(changed)
    assert "21000 m long" in system_sentence(changed)
    assert "7 MPa of stress" in weights_sentence(changed)


def test_design_wind_peak_is_read_from_the_wind_profile():
    from tetherdyn.model.build import build_model

    sc = load_scenario("vhatb-ship", {"tether.elements": 4})
    f = scenario_facts(sc, build_model(sc).wind_field)
    assert f["wind_peak_m_s"] == pytest.approx(50.0, rel=1e-6)
    assert f["wind_peak_altitude_m"] == pytest.approx(12000.0, abs=50.0)
    f2 = scenario_facts(sc, build_model(sc).wind_field.scaled(1.2))
    assert "peaking at 60 m/s" in system_sentence(f2)


def test_wall_paragraph_names_the_scenarios_material_and_sources():
    from tetherdyn.study.steady_section import wall_paragraph
    from tetherdyn.study.strength import allowables_of

    allow, origin = allowables_of(load_scenario("vhatb-ship").tether)
    text = wall_paragraph(allow.model_dump(), origin)
    assert "filament-wound aramid/epoxy composite" in text and "R >= 3:" in text
    assert text.endswith(f"from the defaults (tetherdyn.scenarios.schema.tether.WallAllowables): "
                         f"{ALLOW.source}.")
    carbon = {"tether.allowables.material": "carbon/epoxy", "tether.allowables.required_strength_ratio": 2.4,
              "tether.allowables.source": "test coupons of batch 7"}
    allow, origin = allowables_of(load_scenario("vhatb-ship", carbon).tether)
    text = wall_paragraph(allow.model_dump(), origin)
    assert "filament-wound carbon/epoxy composite" in text and "aramid" not in text
    assert "R >= 2.4:" in text and "below 1/2.4 of" in text
    assert text.endswith("from the scenario's [tether.allowables]: test coupons of batch 7.")


# --------------------------------------------------------------------------- verdict
def _study(runs, increase=2.0e6):
    """A minimal study record: a uniform steady wall state and one case."""
    sc = load_scenario("vhatb-ship")
    z = np.linspace(0.0, 2.0e4, 5)
    prof = {"altitude_m": z, "longitudinal_Pa": np.full(5, 200 * MPA), "hoop_Pa": np.full(5, 100 * MPA)}
    prof["strength_ratio"] = strength_ratio(prof["longitudinal_Pa"], prof["hoop_Pa"], ALLOW)
    steady = {"facts": scenario_facts(sc), "allowables": ALLOW.model_dump(),
              "profile": prof, "lift_margin": 1.2, "min_tension_N": 1e6,
              "min_strength_ratio": float(prof["strength_ratio"].min()),
              "min_strength_ratio_altitude_m": 0.0}
    case = {"case": "vhatb-x", "title": "a gust", "plane": "in-plane", "gust_duration_s": 60.0,
            "status": "completed", "open_stress_increase_Pa": increase,
            "closed_stress_increase_Pa": 0.5 * increase, "open_altitude_deviation_m": 10.0,
            "closed_altitude_deviation_m": 5.0}
    return {"steady": steady, "cases": [case], "runs": runs}


def _run(loop, **values):
    base = {"key": f"vhatb-x-T60-{loop}", "case": "vhatb-x", "loop": loop, "status": "completed",
            "gust_duration_s": 60.0, "ship_saturated_fraction": 0.0, "ship_thrust_fraction": 0.4,
            "ship_speed_fraction": 0.2, "ship_speed_axis_m_s": 0.4,
            "ship_acceleration_axis_m_s2": 0.01, "ship_displacement_m": 100.0,
            "cut_short": False, "cut_short_reasons": []}
    return {**base, **values}


def test_verdict_is_safe_when_every_limit_holds():
    study = _study([_run("open"), _run("closed")])
    safe, checks = verdict(study)
    assert safe, checks
    lines = summary_lines(study)
    assert lines[0].startswith("Verdict: SAFE")
    # R of 200/100 MPa plus the 2 MPa gust, by hand
    r = 1 / math.sqrt((202 / 840) ** 2 - 202 * 100 / 840**2 + (100 / 560) ** 2)
    assert any(f"strength ratio {r:.2f} against 3 required" in line for line in lines)


@pytest.mark.parametrize("change, words", [
    ({"ship_saturated_fraction": 0.3}, "saturated in 1 of 1 closed-loop runs (up to 30 %"),
    ({"ship_speed_axis_m_s": 2.5}, "peak ship speed 2.5 m/s (limit 2 m/s: 125 %)"),
    ({"ship_displacement_m": 800.0}, "peak ship displacement 800 m (the design's allowance: 500 m)"),
    ({"cut_short": True, "cut_short_reasons": ["ship still moving away at 1.79 m/s"]},
     "only look safe because they were cut short: vhatb-x-T60-closed (ship still moving away")])
def test_verdict_fails_on_the_ship_or_a_run_cut_short(change, words):
    safe, checks = verdict(_study([_run("open"), _run("closed", **change)]))
    assert not safe
    failed = [text for ok, text in checks if not ok]
    assert len(failed) == 1 and words in failed[0], failed


def test_verdict_checks_the_turbulence_peaks():
    """The largest turbulent peak stress increase of each loop enters the strength check like
    a gust's: a calm one passes, one that brings R below 3 fails, by hand from Tsai-Hill."""
    study = _study([_run("open"), _run("closed")])
    study["turbulence"] = {"loops": {loop: {"runs": 20, "duration_s": 1200.0,
                                            "stress_increase_Pa": {"max": peak}}
                                     for loop, peak in (("open", 120.0 * MPA), ("closed", 1.0 * MPA))}}
    safe, checks = verdict(study)
    failed = [text for ok, text in checks if not ok]
    r = 1 / math.sqrt((320 / 840) ** 2 - 320 * 100 / 840**2 + (100 / 560) ** 2)
    assert r < 3 and not safe and len(failed) == 1
    assert failed[0] == (f"open-loop turbulence (largest peak of 20 runs of 1200 s, +120.00 MPa): "
                         f"strength ratio {r:.2f} (required: at least 3)")
    assert any(ok and t.startswith("closed-loop turbulence") for ok, t in checks)


def test_verdict_fails_on_strength():
    safe, checks = verdict(_study([_run("open"), _run("closed")], increase=300 * MPA))
    assert not safe and any("open-loop worst gust" in t for ok, t in checks if not ok)


# --------------------------------------------------------------------------- settling
def _ship_run(ship_x, altitude_dev, nt=401, duration=400.0, thrust=3.0e6):
    from tetherdyn.io import build_dataset

    t = np.linspace(0.0, duration, nt)
    n = 3
    pos = np.zeros((nt, n, 3))
    pos[:, :, 2] = np.linspace(0.0, 2.0e4, n)
    pos[:, 0, 0] = ship_x(t)
    pos[:, -1, 2] += altitude_dev(t)
    vel = np.gradient(pos, t, axis=0)
    tension = np.full((nt, n - 1), 1e6)
    return build_dataset(time=t, position=pos, velocity=vel, tension=tension,
                         axial_stress=tension / 0.02, bending_stress=np.zeros((nt, n)),
                         base_force=np.zeros((nt, 3)), wind=np.zeros((nt, n, 3)),
                         balloon_position=pos[:, -1], scenario_name="s", scenario_toml="",
                         solver_stats={}, package_version="0",
                         extra_vars={"thrust": (("time", "xyz"), np.tile([thrust, 0.0, 0.0], (nt, 1)),
                                                {"units": "N"})})


def test_settling_flags_a_ship_still_drifting_and_a_growing_response():
    from tetherdyn.analysis.metrics import critical_parameters
    from tetherdyn.scenarios.schema.ends import Ship

    ship = Ship()
    decaying = _ship_run(lambda t: 50 * np.exp(-t / 50) * np.sin(t / 10),
                         lambda t: -10 * np.exp(-t / 40) * np.sin(t / 8))
    m = critical_parameters(decaying, ship)
    assert not m["cut_short"], m["cut_short_reasons"]
    drifting = _ship_run(lambda t: 1.5 * t, lambda t: -10 * np.exp(-t / 40) * np.sin(t / 8))
    m = critical_parameters(drifting, ship)
    assert m["cut_short"] and "ship still moving away at 1.50 m/s" in m["cut_short_reasons"][0]
    growing = _ship_run(lambda t: 0 * t, lambda t: -0.1 * t)
    m = critical_parameters(growing, ship)
    assert m["cut_short"] and m["altitude_deviation_m_end_fraction"] == pytest.approx(1.0)
    # the ship's effort against its limits: 3 MN held is the limit, at every sample
    assert m["ship_thrust_fraction"] == pytest.approx(1.0)
    assert m["ship_saturated_fraction"] == pytest.approx(1.0)
    assert m["ship_speed_fraction"] == pytest.approx(0.0)


def _step(ship_x=None, altitude_dev=None, thrust=1.0e6):
    """A 2 h response to a held wind step (synthetic): by default the ship is pushed 500 m
    downwind and brought back to a station 20 m from the start, and the balloon sinks to a
    new altitude 50 m lower through a decaying oscillation."""
    ship_x = ship_x or (lambda t: 20 + 480 * (t / 300) * np.exp(1 - t / 300) - 20 * np.exp(-t / 300))
    altitude_dev = altitude_dev or (lambda t: -50 * (1 - np.exp(-t / 300))
                                    + 5 * np.exp(-t / 400) * np.sin(t / 60))
    return _ship_run(ship_x, altitude_dev, nt=7201, duration=7200.0, thrust=thrust)


def test_a_held_step_that_settled_at_a_new_constant_is_not_cut_short():
    """The return-to-zero check would call the new altitude unsettled; the hold check does not."""
    from tetherdyn.analysis.metrics import HOLD_FRACTION, critical_parameters, settling
    from tetherdyn.scenarios.schema.ends import Ship

    ds = _step()
    assert settling(ds)["cut_short"]  # the altitude stays at 100 % of its peak
    m = critical_parameters(ds, Ship(), persistent=True)
    assert not m["cut_short"], m["cut_short_reasons"]
    assert m["hold_window_s"] == pytest.approx(1200.0)
    assert m["hold_ship_level_m"] == pytest.approx(20.0, abs=0.01)
    assert m["hold_altitude_level_m"] == pytest.approx(-50.0, abs=0.01)
    assert m["hold_ship_allowed_m"] == pytest.approx(HOLD_FRACTION * m["ship_displacement_m"])
    assert m["hold_ship_drift_m"] < 0.01 and m["hold_altitude_oscillation_m"] < 0.01
    assert m["hold_thrust_fraction"] == pytest.approx(1.0e6 / Ship().max_thrust)


@pytest.mark.parametrize("change, reason, measure, value", [
    # the ship still sails downwind at 5 cm/s: 60 m in the last 20 min
    ({"ship_x": lambda t: 0.05 * t}, "ship drifts 60 m in the last 20 min", "hold_ship_drift_m", 60.0),
    # the balloon still bobs by 10 m about its new altitude
    ({"altitude_dev": lambda t: -50 * (1 - np.exp(-t / 300)) + 10 * np.sin(2 * np.pi * t / 300)},
     "altitude oscillates 10 m in the last 20 min", "hold_altitude_oscillation_m", 10.0),
    ({"thrust": 3.0e6}, "thrust at its limit in the last 20 min", "hold_thrust_fraction", 1.0)])
def test_a_held_step_still_drifting_oscillating_or_saturated_is_cut_short(change, reason, measure, value):
    from tetherdyn.analysis.metrics import critical_parameters
    from tetherdyn.scenarios.schema.ends import Ship

    m = critical_parameters(_step(**change), Ship(), persistent=True)
    assert m["cut_short"] and len(m["cut_short_reasons"]) == 1, m["cut_short_reasons"]
    assert m["cut_short_reasons"][0].startswith(reason), m["cut_short_reasons"]
    assert m[measure] == pytest.approx(value, rel=0.01)


# --------------------------------------------------------------------------- modes tables
def test_mode_tables_put_real_poles_apart_and_hide_round_off_damping():
    from tetherdyn.solvers.modes import ModeSet, mode_tables

    lam = np.array([0.0 + 0.0j, -0.0035 + 0.0j, 1e-17 + 0.3j, -0.01 + 0.5j])
    frac = np.array([[1, 0, 0], [1, 0, 0], [0, 0, 1], [0, 1, 0]], float)
    ms = ModeSet("s", "design wind", lam, np.abs(lam), np.r_[0, 1, -1e-17 / 0.3, 0.01 / abs(lam[3])],
                 ["rigid", "in-plane", "axial", "out-of-plane"], frac,
                 np.zeros((4, 2, 3), complex), np.zeros((2, 3)))
    t = mode_tables(ms)
    assert t.rigid == 1
    assert [r["mode"] for r in t.real] == [2]
    assert t.real[0]["time_constant_s"] == pytest.approx(1 / 0.0035)
    axial = t.oscillatory["axial"]
    assert axial[0]["damping_ratio"] is None and axial[0]["period_s"] == pytest.approx(2 * np.pi / 0.3)
    oop = t.oscillatory["out-of-plane"][0]
    assert oop["damping_ratio"] == pytest.approx(0.01 / abs(lam[3]))
    assert oop["damped_period_s"] == pytest.approx(2 * np.pi / 0.5)
    assert t.oscillatory["in-plane"] == []


def test_mode_classification_of_a_balloon_on_a_light_tether():
    """Still air, no damping: two pendulum modes (in-plane and out-of-plane, period
    2 pi sqrt(M L / F)) and the bounce (axial, period 2 pi sqrt(L M / EA)); every damping ratio
    is round-off."""
    from scenario_factory import tethered_balloon
    from tetherdyn.solvers.modes import mode_tables, modes

    light = {"outer_diameter": 0.004, "wall_density": 970.0, "youngs_modulus": 1.0e11, "elements": 6}
    sc = tethered_balloon(tether=light)
    t = mode_tables(modes(sc, 12, wind="still"))
    rho, g = sc.environment.air_density, sc.environment.gravity
    volume = math.pi * 6.0**3 / 6.0
    mass = 30.0 + 0.5 * rho * volume
    lift = (rho * volume - 30.0) * g
    ea = 1.0e11 * math.pi * 0.004**2 / 4.0
    pendulum = 2 * math.pi * math.sqrt(mass * 100.0 / lift)
    bounce = 2 * math.pi * math.sqrt(100.0 * mass / ea)
    assert t.oscillatory["in-plane"][0]["period_s"] == pytest.approx(pendulum, rel=0.02)
    assert t.oscillatory["out-of-plane"][0]["period_s"] == pytest.approx(pendulum, rel=0.02)
    assert t.oscillatory["axial"][0]["period_s"] == pytest.approx(bounce, rel=0.02)
    assert t.oscillatory["axial"][0]["shares"]["axial"] > 0.99
    assert all(r["damping_ratio"] is None for rows in t.oscillatory.values() for r in rows)
    assert t.real == []


# --------------------------------------------------------------------------- document
def test_report_has_contents_anchors_and_zoomable_figures(tmp_path):
    from tetherdyn.study.report import anchor, write_report

    png = tmp_path / "f.png"
    from tetherdyn.plotting.study import plot_reductions

    plot_reductions([{"label": "a", "altitude_reduction_pct": 50.0, "stress_reduction_pct": 40.0}],
                    {"in-plane": 65.0}, png)
    blocks = [("h", 2, "Summary"), ("verdict", "**Verdict: SAFE**"), ("h", 3, "Sub part"),
              ("img", str(png), "a figure"), ("table", ["a", "b"], [[1.0, math.nan]])]
    md, page = write_report(blocks, tmp_path, "T")
    text = page.read_text()
    assert "<nav class='toc'>" in text and f"href='#{anchor('Sub part')}'" in text
    assert f"id='{anchor('Sub part')}'" in text and "click for full size" in text
    assert "- [Summary](#summary)" in md.read_text()
    assert re.search(r"<td>-</td>", text)  # NaN prints as '-'


def test_bode_text_names_the_linear_models_bands():
    bands = {"wind_x_full": [None, None], "wind_y_full": [None, None],
             "wind_x_jet": [1.0e4, 1.4e4], "wind_y_jet": [1.0e4, 1.4e4],
             "wind_x_top": [1.8e4, None], "wind_y_top": [1.8e4, None]}
    assert band_sentence(bands) == ("full: every altitude; jet: 10.0-14.0 km; "
                                            "top: above 18.0 km")


def test_build_report_from_a_synthetic_study(tmp_path):
    """The whole document from a study record with synthetic runs: every section, the ship
    and settling checks in the summary, the figures and the 3-D view embedded."""
    from plotting.test_plotting import ship_run
    from tetherdyn.analysis.metrics import critical_parameters
    from tetherdyn.io import write_dataset
    from tetherdyn.scenarios.schema.ends import Ship

    ds = ship_run(nt=21)
    runs = []
    for loop in ("open", "closed"):
        path = write_dataset(ds, tmp_path / f"vhatb-in-plane-jet-T60-{loop}.nc")
        runs.append({"key": path.stem, "case": "vhatb-in-plane-jet", "title": "in-plane jet gust",
                     "loop": loop, "status": "completed", "gust_duration_s": 60.0, "file": str(path),
                     **critical_parameters(ds, Ship())})
    study = _study(runs)
    study["cases"][0]["case"] = "vhatb-in-plane-jet"
    study["cases"][0].update(altitude_reduction_pct=50.0, stress_reduction_pct=50.0)
    s = study["steady"]
    n = s["profile"]["altitude_m"].size
    s["profile"].update(axial_Pa=s["profile"]["longitudinal_Pa"], bending_Pa=np.zeros(n))
    row = {"value": 0.2, "balloon_altitude_m": 2e4, "downwind_offset_m": 1.5e3,
           "blowdown_angle_top_deg": 0.1, "top_tension_N": 1.1e7,
           "max_longitudinal_stress_Pa": 4.9e8, "min_strength_ratio": 1.5}
    s["sensitivity"] = {"balloon drag coefficient": [row, dict(row, value=0.45, balloon_altitude_m=19990.0)]}
    s["modes"] = {"status": "ok", "rigid": 2, "real": [{"mode": 3, "kind": "in-plane", "time_constant_s": 284.0}],  # noqa: E501
                  "oscillatory": {"in-plane": [], "out-of-plane": [], "axial": [
                      {"mode": 15, "damped_period_s": 22.3, "period_s": 22.3, "damping_ratio": None,
                       "shares": {"in-plane": 0.4, "out-of-plane": 0.0, "axial": 0.6}}]}}
    omega = np.logspace(-3, 0, 20).tolist()
    s["frequency_response"] = {"status": "ok", "omega_rad_s": omega, "bands": {"wind_x_full": [None, None]},
                               "panels": [{"output": "balloon_altitude", "unit": "m", "channels": ["wind_x_full"],  # noqa: E501
                                           "open": [[1.0] * 20], "closed": [[0.5] * 20]}]}
    s.update(scenario="vhatb-ship", overrides={}, allowables_source="the defaults",
             balloon_altitude_m=2e4, downwind_offset_m=1.5e3, still_air_altitude_m=2.01e4,
             blowdown_angle_chord_deg=4.3, blowdown_angle_top_deg=0.1, blowdown_angle_base_deg=12.0,
             top_tension_N=1.13e7, base_tension_N=4.1e6, max_axial_stress_Pa=4.79e8,
             max_bending_stress_Pa=1e5, max_longitudinal_stress_Pa=4.79e8, max_hoop_stress_Pa=3.1e8,
             base_force_N=[8.7e5, 0.0, 3.6e6], base_force_elevation_deg=76.0,
             trim_thrust_N=[-8.7e5, 0.0, 0.0])
    study.update(mode="quick", elements=10, workers=1, cost_study=[])
    figs = build_report(study, tmp_path)
    md = (tmp_path / "report.md").read_text()
    page = (tmp_path / "report.html").read_text()
    for heading in ("## Contents", "## Summary", "Strength of the composite wall", "System modes",
                    "Oscillatory modes: axial", "Overdamped (real) poles", "Frequency responses",
                    "Ship effort against its limits", "Tether shapes and 3-D views",
                    "Comparison with the thesis"):
        assert heading in md, heading
    # the synthetic response has not settled by the end of the run
    assert "every run settled" not in md and "cut short" in md
    assert "(full: every altitude)" in md  # the bands come from the linear model
    assert "Long-run behaviour under a persistent wind change:** no closed-loop run" in md  # from the data
    assert study["summary"][0].startswith("Verdict: NOT SAFE")
    assert "Plotly.react" in page and page.count("class=\"tetherdyn-view\"") == 1
    assert set(figs) >= {"stress_profile", "sensitivity", "bode", "history:vhatb-in-plane-jet",
                         "shape:vhatb-in-plane-jet:closed", "reductions"}
    assert (tmp_path / "views" / "vhatb-in-plane-jet.html").exists()


def test_long_run_sentence_comes_from_the_step_record():
    """The verdict's long-run line reads the closed-loop step run: its length, whether it holds
    a new constant (and why not), the measures against their allowed sizes, its peaks."""
    from tetherdyn.analysis.metrics import critical_parameters
    from tetherdyn.scenarios.schema.ends import Ship
    from tetherdyn.study.verdict import _long_run

    head = {"shape": "step", "loop": "closed", "status": "completed", "case": "vhatb-step",
            "title": "step of the whole profile", "sim_duration_s": 7200.0}
    m = critical_parameters(_step(), Ship(), persistent=True)
    line = _long_run({"runs": [{**head, **m}]})
    assert "run for 7200 s: settled at a new constant: over the last 20 min" in line, line
    assert "the ship holds a station 20 m from the start" in line
    assert (f"each allowed {m['hold_ship_allowed_m']:.2g} m = 5 % of its "
            f"{m['ship_displacement_m']:.3g} m peak") in line
    assert "the balloon an altitude 50 m below the start" in line
    assert f"5 % of its {m['altitude_deviation_m']:.3g} m peak" in line
    assert "the thrust stays at most 33 % of its limit (allowed: below 100 %)." in line
    drifting = critical_parameters(_step(ship_x=lambda t: 0.05 * t), Ship(), persistent=True)
    line = _long_run({"runs": [{**head, **drifting}]})
    assert "NOT settled (ship drifts 60 m in the last 20 min (allowed 18 m, 5 % of its 360 m peak))" in line
    assert "no closed-loop run" in _long_run({"runs": [dict(head, loop="open")]})


def test_hardest_case_for_the_ship_breaks_ties_at_the_thrust_limit():
    """Many runs reach 100 % thrust: the hardest is then the one saturated longest."""
    runs = [_run("open"), _run("closed", ship_thrust_fraction=1.0, ship_saturated_fraction=0.1),
            _run("closed", key="vhatb-y-T480-closed", ship_thrust_fraction=1.0,
                 ship_saturated_fraction=0.2, ship_speed_fraction=0.9)]
    line = next(x for x in summary_lines(_study(runs)) if x.startswith("Hardest case"))
    assert line == ("Hardest case for the ship: vhatb-y-T480-closed, thrust 100 % of the limit "
                    "(20 % of the samples saturated), speed 90 %")


def test_worst_gust_at_the_edge_of_its_search_says_so():
    from tetherdyn.study.turbulence_section import worst_gust_blocks

    def entry(duration, span, bound=None):
        return {"objective": "stress_increase_Pa", "value": 5e6, "gust_duration_s": duration,
                "profile": "full", "axis": "x", "placement": {}, "searched_durations_s": span,
                "at_bound": bound}

    study = {"worst_gust": {"status": "ok", "durations_s": [11.1, 767.0], "evaluations": 10,
                            "folder": "w", "worst": {"stress/open": entry(2567.0, [11.1, 2567.0], "upper"),
                                                     "stress/closed": entry(21.3, [11.1, 767.0])}}}
    text = " ".join(b[1] for b in worst_gust_blocks(study) if b[0] == "p")
    assert "Searched beyond the range: stress/open over 11.1-2567 s." in text
    assert "may lie beyond it (the response still grows with the duration there): " \
           "stress/open (2567 s, the upper end)." in text
    assert "stress/closed" not in text
    study["worst_gust"]["worst"] = {"stress/closed": entry(21.3, [11.1, 767.0])}
    text = " ".join(b[1] for b in worst_gust_blocks(study) if b[0] == "p")
    assert "beyond" not in text and "end of the extended" not in text


def test_cost_table_names_the_nominal_weighting_and_drops_a_constant_pole_column():
    from tetherdyn.study.content import cost_blocks

    row = {"case": "vhatb-in-plane-jet", "weighting": "closed", "altitude_reduction_pct": 45.0,
           "stress_reduction_pct": 46.0, "ship_displacement_m": 199.0, "ship_speed_m_s": 1.45,
           "ship_acceleration_m_s2": 0.019, "thrust_change_N": 3.84e6, "max_real_pole": -6.09e-5,
           "margins": "disk 1.35"}
    rows = [row, dict(row, weighting="cheap-control")]
    (_, head, table), (_, text) = cost_blocks(rows)
    assert [r[1] for r in table] == ["nominal", "cheap-control"]
    assert "max Re(pole) [1/s]" not in head and "Re = -6.09e-05 1/s" in text
    (_, head, table), = cost_blocks([row, dict(row, max_real_pole=-1e-3)])
    assert "max Re(pole) [1/s]" in head and table[1][head.index("max Re(pole) [1/s]")] == -1e-3


def test_comparison_names_the_swept_drag_and_an_unlimited_thrust():
    from tetherdyn.control.comparison import UNLIMITED_THRUST
    from tetherdyn.study.runs_section import comparison_blocks

    study = _study([_run("open"), _run("closed")])
    study["steady"]["sensitivity"] = {"balloon drag coefficient": [{"value": v} for v in (0.15, 0.2, 0.7)]}
    study["cost_study"] = []
    study["cases"][0].update(altitude_reduction_pct=50.0, stress_reduction_pct=50.0)
    m = {"input": "ideal-motion", "plane": "in-plane", "altitude_reduction_pct": 46.0,
         "stress_reduction_pct": 51.0, "closed_ship_peak_thrust_N_horizontal": 4.02e6,
         "max_thrust_N": UNLIMITED_THRUST, "closed_ship_peak_speed_m_s_horizontal": 1.77,
         "closed_ship_peak_acceleration_m_s2_horizontal": 0.0238,
         "closed_ship_peak_displacement_m_horizontal": 368.0}
    study["input_models"] = {"medians": [m, dict(m, input="dp-motion", max_thrust_N=3e6)]}
    blocks = comparison_blocks(study)
    assert "balloon drag coefficient swept over 0.15-0.7" in blocks[1][1]
    table = next(b for b in blocks if b[0] == "table" and b[1][0] == "input model")
    assert [r[4] for r in table[2]] == ["4.02 / none (motion commanded)", "4.02 / 3"]


def test_table_numbers_keep_their_whole_digits():
    """Durations and forces of four to six digits read as whole numbers, not 2.57e+03."""
    from tetherdyn.study.report import fmt

    assert [fmt(v) for v in (2571.87, -1234.4, 999.4, 11.107, 0.01234, 2.2e9, 1e6)] == \
        ["2572", "-1234", "999", "11.1", "0.0123", "2.2e+09", "1e+06"]
    assert fmt(float("nan")) == "-" and fmt(None) == "-" and fmt("x") == "x"
