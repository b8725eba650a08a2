"""Results that would mislead are flagged: sampling that misses the end of the run, a
tether or balloon under the surface, a failed run (kept beside, never over, a good file,
with when/where/what), a balloon that cannot lift its tether (said with numbers, before
any steady solve)."""
from __future__ import annotations

import importlib

import numpy as np
import pytest

from tetherdyn.cli import main
from tetherdyn.errors import ScenarioError
from tetherdyn.io.results import read_dataset
from tetherdyn.model.lift import lift_balance
from tetherdyn.scenarios import load_scenario
from tetherdyn.solvers.simulate import simulate

sim_mod = importlib.import_module("tetherdyn.solvers.simulate")


def _lab(**overrides):
    return load_scenario("lab-balloon", {"simulation.duration": 1.0, **overrides})


def test_output_interval_longer_than_the_run_warns_and_keeps_the_end():
    result = simulate(_lab(**{"simulation.output_interval": 10.0}))
    ds = result.dataset
    assert ds["time"].values.tolist() == [0.0, 1.0]
    assert any("output_interval" in w for w in result.summary["warnings"])
    assert "output_interval = 10 s is longer than the run" in ds.attrs["warnings"]


@pytest.mark.parametrize("interval", [0.3, 0.7])
def test_final_time_is_always_sampled(interval):
    """The last sample is the end of the run even when the interval does not divide it,
    and it is the state the integrator ended with."""
    result = simulate(_lab(**{"simulation.output_interval": interval}))
    t = result.dataset["time"].values
    assert t[-1] == 1.0 and np.allclose(np.diff(t[:-1]), interval)
    r_end = result.model.nodes(1.0, result.final_state)[0]
    np.testing.assert_array_equal(result.dataset["position"].values[-1], r_end)
    assert "warnings" not in result.summary and result.dataset.attrs["warnings"] == ""


def test_going_below_the_surface_is_flagged():
    """A balloon too heavy to fly, started vertical: it falls through the floor (z < 0;
    the model has no contact with the surface) and the run says so."""
    result = simulate(_lab(**{"simulation.initial": "vertical", "balloon.payload_mass": 1.0,
                              "simulation.duration": 0.9, "simulation.output_interval": 0.05}))
    assert result.status == "completed"
    [warning] = result.summary["warnings"]
    assert "below the ground/sea surface" in warning and "node" in warning
    assert warning in result.dataset.attrs["warnings"]
    # the reported depth is the lowest free node's
    z = result.dataset["position"].values[:, 1:, 2]
    assert f"z = {z.min():.4g} m" in warning


def test_resting_on_the_surface_is_not_flagged():
    """The hanging chain's free end starts at z = 0 and stretches a little below it."""
    result = simulate(load_scenario("hanging-chain", {"simulation.duration": 0.5}))
    assert result.dataset["position"].values[:, 0, 2].min() < 0.0
    assert "warnings" not in result.summary


def test_failed_run_never_replaces_a_good_file(tmp_path, capsys):
    out = tmp_path / "lab.nc"
    assert main(["run", "lab-balloon", "--duration", "0.5", "--no-progress", "--out", str(out)]) == 0
    good = out.read_bytes()
    tearing_gust = '[{shape="step", axis="x", amplitude=300.0, start=0.1, duration=0.2}]'
    code = main(["run", "lab-balloon", "--duration", "0.5", "--no-progress", "--out", str(out),
                 "--set", f"environment.gusts={tearing_gust}"])
    assert code == 1
    assert out.read_bytes() == good
    failed = read_dataset(tmp_path / "lab.failed.nc")
    assert failed.attrs["status"] == "failed"
    assert 0.1 < failed.attrs["failure_time"] < 0.3 and failed.attrs["failure_node"] >= 1
    assert "strain" in failed.attrs["failure_quantity"]
    assert failed.attrs["failure_message"] == failed.attrs["message"] != ""
    assert str(tmp_path / "lab.failed.nc") in capsys.readouterr().out
    # a later good run clears the stale failure file
    assert main(["run", "lab-balloon", "--duration", "0.5", "--no-progress", "--out", str(out)]) == 0
    assert not (tmp_path / "lab.failed.nc").exists()


def test_balloon_that_cannot_lift_its_tether_is_refused_with_numbers(monkeypatch, capsys):
    def no_newton(model):
        raise AssertionError("the steady solver must not be reached")

    monkeypatch.setattr(sim_mod, "solve_steady", no_newton)
    assert main(["run", "lab-balloon", "--no-progress", "--set", "balloon.payload_mass=0.2"]) == 2
    err = capsys.readouterr().err
    assert "cannot lift its tether" in err and "balloon net lift -1.401 N" in err
    assert "tether weight 0.01754 N" in err and "Traceback" not in err


def test_lift_balance_is_archimedes_at_the_base():
    """Independent numbers for the lab balloon: a 0.5 m sphere of helium at sea level."""
    model = sim_mod.build_model(_lab())
    balance = lift_balance(model)
    volume = np.pi * 0.5 ** 3 / 6
    rho_air, rho_he, g = 1.225, 0.1786 * 273.15 / 288.15, model.gravity  # kg/m^3 at 15 C, 1 atm
    assert balance.buoyancy == pytest.approx(rho_air * volume * g, rel=1e-3)
    assert balance.balloon_weight == pytest.approx((0.012 + rho_he * volume) * g, rel=1e-2)
    tp = model.tether
    displaced = rho_air * tp.outer_area if tp.buoyancy else 0.0
    assert balance.tether_weight == pytest.approx((tp.mass_per_length - displaced) * 2.0 * g, rel=1e-3)
    # just enough payload to make it fail: the check flips where the balance does
    spare = (balance.net_lift - balance.tether_weight) / g
    for payload, fails in ((0.99 * spare, False), (1.01 * spare, True)):
        model = sim_mod.build_model(_lab(**{"balloon.payload_mass": payload}))
        if fails:
            with pytest.raises(ScenarioError, match="cannot lift"):
                sim_mod.check_lift(model)
        else:
            sim_mod.check_lift(model)
