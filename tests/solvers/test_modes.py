"""Modes of the linear model: hanging chain, tethered-balloon pendulum and bounce, labels,
rigid ship drift, the inextensible chain, plots and the CLI."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from scenario_factory import hanging_chain, tethered_balloon
from tetherdyn.cli import main
from tetherdyn.solvers.modes import modes

J0_ZEROS = (2.404826, 5.520078)
LIGHT = {"length": 100.0, "elements": 20, "outer_diameter": 0.004, "wall_density": 970.0,
         "youngs_modulus": 1.0e11, "drag_coefficient": 0.0, "added_mass_coefficient": 0.0,
         "buoyancy": False, "slack": False}


def test_hanging_chain_modes_are_bessel_pairs_converging_at_second_order():
    """f_n = (j_0n / 4 pi) sqrt(g' / L), g' = g (1 - rho A / mu) with buoyancy; the lumped
    chain's error falls as 1/N^2."""
    errors = []
    for n in (20, 40):
        sc = hanging_chain(tether={"elements": n})
        ms = modes(sc, 4, wind="still")
        tp = sc.tether
        g = sc.environment.gravity * (1.0 - sc.environment.air_density / tp.wall_density)
        theory = np.array([j / (4 * math.pi) * math.sqrt(g / tp.length) for j in J0_ZEROS])
        assert ms.labels == ["in-plane", "out-of-plane"] * 2
        np.testing.assert_allclose(ms.frequency_hz[0::2], ms.frequency_hz[1::2], rtol=1e-9)
        assert np.all(np.abs(ms.damping_ratio) < 1e-9)  # no drag, no axial damping
        errors.append(ms.frequency_hz[0::2] / theory - 1.0)
    ratio = errors[0] / errors[1]
    assert np.all((ratio > 3.5) & (ratio < 4.5)), errors
    assert np.all(np.abs(errors[1]) < [3e-4, 3e-3])


def test_light_tether_pendulum_and_bounce_of_a_balloon():
    """omega_p = sqrt(F / (M L')), omega_b = sqrt(EA / (L M)) with M the balloon's mass plus
    added mass; the tether's mass and weight shift them by ~ mu L / 6M and w L / 4F."""
    sc = tethered_balloon(tether=LIGHT)
    ms = modes(sc, 6, wind="still")
    rho, g = sc.environment.air_density, sc.environment.gravity
    volume = math.pi * 6.0**3 / 6.0
    mass = 30.0 + 0.5 * rho * volume
    lift = (rho * volume - 30.0) * g
    area = math.pi * 0.004**2 / 4.0
    mu, ea = 970.0 * area, 1.0e11 * area
    stretched = 100.0 * (1.0 + lift / ea)
    tol = 1.5 * (mu * 100.0 / (6 * mass) + mu * g * 100.0 / (4 * lift))
    assert ms.labels[:2] == ["in-plane", "out-of-plane"]
    assert ms.natural_frequency[0] == pytest.approx(math.sqrt(lift / (mass * stretched)), rel=tol)
    axial = [k for k, label in enumerate(ms.labels) if label == "axial"]
    assert axial, ms.labels
    bounce = ms.natural_frequency[axial[0]]
    assert bounce == pytest.approx(math.sqrt(ea / (100.0 * mass)), rel=tol)
    assert ms.fractions[axial[0], 2] > 0.99


def test_ship_drift_is_rigid_and_wind_damps_the_rest():
    sc = tethered_balloon(environment={"wind": {"profile": "uniform", "speed": 5.0}},
                          tether={"drag_coefficient": 1.2, "elements": 8},
                          balloon={"drag_coefficient": 0.4}, base={"kind": "ship"})
    ms = modes(sc, 8, wind="design")
    assert ms.labels[:2] == ["rigid", "rigid"]
    assert np.all(ms.damping_ratio[2:] > 0.0)
    assert np.all(ms.natural_frequency[2:] > 1e-6)


def test_inextensible_chain_modes_match_a_stiff_extensible_tether():
    """Numerical route on the chain: its physical modes are the stiff line's; the roots
    of its Baumgarte stabilisation are labelled as such."""
    tether = {"elements": 10, "drag_coefficient": 0.0}
    stiff = modes(tethered_balloon(tether={**tether, "youngs_modulus": 1e13}), 4, wind="still")
    chain = tethered_balloon(tether={**tether, "model": "inextensible", "youngs_modulus": None})
    links = modes(chain, 30, wind="still")
    physical = [k for k, label in enumerate(links.labels) if label != "constraint"][:4]
    assert links.labels.count("constraint") >= 10  # a double root per link (pairs count once)
    np.testing.assert_allclose(links.natural_frequency[physical], stiff.natural_frequency, rtol=1e-5)
    assert [links.labels[k] for k in physical] == stiff.labels


def test_mode_and_steady_plots_are_written(tmp_path):
    from tetherdyn.analysis.steady_report import steady_state
    from tetherdyn.plotting.linear import plot_modes, plot_steady

    sc = tethered_balloon(environment={"wind": {"profile": "uniform", "speed": 3.0}},
                          tether={"elements": 6, "drag_coefficient": 1.2})
    path = plot_modes(modes(sc, 3), tmp_path)
    assert path.name == "modes_design_wind.png" and path.stat().st_size > 10_000
    files = plot_steady(steady_state(sc), tmp_path)
    assert [f.name for f in files] == ["steady_shape.png", "steady_tension.png"]


def test_modes_command(capsys, tmp_path):
    code = main(["modes", "lab-balloon", "--set", "tether.elements=6", "--count", "3", "--json",
                 "--out", str(tmp_path / "m.nc")])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    for condition in ("design wind", "still air"):
        osc = doc[condition]["oscillatory"]
        assert set(osc) == {"in-plane", "out-of-plane", "axial"}
        for kind, rows in osc.items():
            numbers = [row["mode"] for row in rows]
            assert len(rows) == 3 and numbers == sorted(numbers), kind
            assert all(max(row["shares"], key=row["shares"].get) == kind for row in rows)
    # in still air the transverse modes have no damping at all: shown as None, not round-off
    still = doc["still air"]["oscillatory"]
    assert all(row["damping_ratio"] is None for row in still["in-plane"] + still["out-of-plane"])
    assert all(row["damping_ratio"] > 0.0 for row in still["axial"])  # the axial dashpots
    assert all(row["damping_ratio"] > 0.0 for row in doc["design wind"]["oscillatory"]["in-plane"])
    assert (tmp_path / "m_design.nc").is_file() and (tmp_path / "m_still.nc").is_file()
    assert main(["modes", "lab-balloon", "--count", "0"]) == 2
    assert "--count = 0" in capsys.readouterr().err
