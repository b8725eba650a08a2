"""The default tolerances against a converged run on the quantities the study reports: the
peak balloon altitude deviation and the peak increase of the maximum longitudinal stress
(the stress is EA times a strain of order 1e-6 per MPa, so integration noise in the node
positions and velocities shows there first), within 0.1 % on every built-in scenario.

The converged run is the same scenario at rtol = atol_position = 1e-9; that it has converged
is checked by a tenfold looser run agreeing to 1e-6 (fast case) and by a second, independent
integrator (DOP853, slow). Each run covers the gust and two gust durations after it."""
from __future__ import annotations

import importlib

import numpy as np
import pytest

from tetherdyn.scenarios import load_scenario
from tetherdyn.scenarios.loader import list_builtin
from tetherdyn.solvers.simulate import simulate

sim_mod = importlib.import_module("tetherdyn.solvers.simulate")

TIGHT = {"simulation.rtol": 1e-9, "simulation.atol_position": 1e-9}
TOLERANCE = 1e-3  # relative: the 0.1 % the study's conclusions need
# the case: an uncontrolled in-plane gust on the vhatb tether (a ship base, no
# control restarts every second, so the steps grow to the segment limit)
X_GUST = ("vhatb-in-plane-balloon", {"control.enabled": False})


def critical(name: str, overrides: dict) -> dict:
    """Critical parameters of a run covering the gust: with a balloon, the peak altitude
    deviation [m] and the peak increase of the maximum longitudinal stress [Pa]; for the
    chains (no balloon), the peak swing of the free end [m] and the peak stress [Pa] (their
    0.5 m/s gust raises the stress by 1e-6 of its static value, below what either chain
    model resolves: the extensible and the inextensible chain differ by 0.7 % on it)."""
    gust = load_scenario(name).environment.gusts[0]
    duration = min(load_scenario(name).simulation.duration, gust.start + 3 * gust.duration)
    ds = simulate(load_scenario(name, {"simulation.duration": duration, **overrides})).dataset
    stress = ds["max_longitudinal_stress"].values
    if "balloon_altitude" in ds:
        z = ds["balloon_altitude"].values
        return {"altitude deviation": np.max(np.abs(z - z[0])),
                "stress increase": np.max(stress - stress[0])}
    end = ds["position"].values[:, 0, :2]
    return {"swing": np.max(np.hypot(*(end - end[0]).T)), "peak stress": np.max(stress)}


def _assert_close(got: dict, reference: dict, rel: float) -> None:
    for key, ref in reference.items():
        assert abs(ref) > 0.0, key  # the gust does something
        assert got[key] == pytest.approx(ref, rel=rel), key


FAST = "lab-balloon"
SLOW = [n for n, _ in list_builtin() if n != FAST]


def test_defaults_within_a_tenth_of_a_percent_fast():
    reference = critical(FAST, TIGHT)
    _assert_close(critical(FAST, {}), reference, TOLERANCE)
    tenfold_looser = {"simulation.rtol": 1e-8, "simulation.atol_position": 1e-8}
    _assert_close(critical(FAST, tenfold_looser), reference, 1e-6)  # the reference has converged


@pytest.mark.slow
@pytest.mark.parametrize("name", SLOW)
def test_defaults_within_a_tenth_of_a_percent(name):
    _assert_close(critical(name, {}), critical(name, TIGHT), TOLERANCE)


def test_defaults_within_a_tenth_of_a_percent_uncontrolled_x_gust():
    """The issue's case: the stress increase was 0.75 % low at the tolerances of 0.1.0."""
    name, overrides = X_GUST
    _assert_close(critical(name, overrides), critical(name, {**overrides, **TIGHT}), TOLERANCE)


@pytest.mark.slow
def test_converged_reference_agrees_with_dop853():
    """The tight native run is converged: an explicit order-8 integrator agrees."""
    name, overrides = X_GUST
    overrides = {**overrides, "tether.elements": 16, "environment.gusts[0].duration": 20.0}
    native = critical(name, {**overrides, **TIGHT})
    explicit = critical(name, {**overrides, "simulation.solver": "dop853",
                               "simulation.rtol": 1e-10, "simulation.atol_position": 1e-11})
    _assert_close(native, explicit, 1e-5)


def test_tolerances_resolve_the_element_force():
    """atol_q k and atol_v c are atol_position x the characteristic tension (never looser
    than the length-based bounds), so the stress resolution is set by the tether's own
    stiffness and damping."""
    scenario = load_scenario("vhatb-in-plane-balloon")
    model = sim_mod.build_model(scenario)
    sim = scenario.simulation
    atol = sim_mod.absolute_tolerances(model, sim)
    n = model.n_dof
    force = sim.atol_position * sim_mod.characteristic_tension(model)
    assert atol[0] * model.k.max() == pytest.approx(force)
    assert atol[n] * model.c.max() == pytest.approx(force)
    assert atol[0] <= sim.atol_position * model.tether.length
    assert atol[n] <= sim.atol_position * model.tether.length / sim.output_interval
    # the tension scale: the balloon's net lift at 20 km is about its suspended weight
    weight = model.tether.mass_per_length * model.tether.length * model.gravity
    assert weight < sim_mod.characteristic_tension(model) < 2.0 * weight


def test_length_basis_gives_the_coordinate_tolerances_alone():
    """tolerance_basis = "length" (0.1.0's): atol_q = atol L, atol_v = atol L / output
    interval, whatever the stiffness; the default "force" basis is tighter on this tether."""
    scenario = load_scenario("vhatb-in-plane-balloon", {"simulation.tolerance_basis": "length"})
    model = sim_mod.build_model(scenario)
    sim = scenario.simulation
    atol = sim_mod.absolute_tolerances(model, sim)
    n = model.n_dof
    assert np.all(atol[:n] == sim.atol_position * model.tether.length)
    assert np.all(atol[n:] == sim.atol_position * model.tether.length / sim.output_interval)
    force_basis = sim_mod.absolute_tolerances(model, sim.model_copy(update={"tolerance_basis": "force"}))
    assert force_basis[0] < atol[0] and force_basis[n] < atol[n]
