"""One error hierarchy: "no steady state" is one type wherever it is met, the input
errors stay ScenarioErrors (exit 2), and a broken study case fails loudly."""
from __future__ import annotations

import pytest

from scenario_factory import tethered_balloon
from tetherdyn.errors import (
    DesignError,
    IntegrationError,
    LinearisationError,
    ScenarioError,
    SteadyStateError,
    TetherdynError,
)
from tetherdyn.model.build import build_model
from tetherdyn.solvers.linearize import linearize
from tetherdyn.solvers.steady import solve_steady


def test_the_hierarchy_keeps_the_old_except_sites_working():
    assert issubclass(SteadyStateError, IntegrationError)
    assert issubclass(LinearisationError, ScenarioError) and issubclass(DesignError, ScenarioError)
    for kind in (ScenarioError, IntegrationError, SteadyStateError, LinearisationError, DesignError):
        assert issubclass(kind, TetherdynError)
    err = SteadyStateError("no steady state to start from: x", time=0.0)
    assert str(err) == "no steady state to start from: x" and err.quantity == "steady state"


def _unsolved():
    """A U-shaped line given one Newton iteration: no steady state (tests/test_steady.py)."""
    model = build_model(tethered_balloon(balloon=None, top={"kind": "pinned", "position": [80.0, 0, 0]},
                                         tether={"elements": 10}))
    st = solve_steady(model, max_iterations=1)
    assert not st.converged
    return model, st


def test_linearising_without_a_steady_state_raises_steady_state_error():
    model, st = _unsolved()
    with pytest.raises(SteadyStateError, match="no steady state to linearise about"):
        linearize(model, steady=st)


def test_a_run_from_a_steady_state_that_does_not_exist_raises_steady_state_error(monkeypatch):
    from tetherdyn.solvers import simulate as sim_mod

    model, st = _unsolved()
    monkeypatch.setattr(sim_mod, "solve_steady", lambda m: st)
    with pytest.raises(SteadyStateError, match="no steady state to start from"):
        sim_mod.initial_state(model)


def test_an_unreachable_altitude_raises_steady_state_error():
    from tetherdyn.analysis.steady_report import length_for_altitude

    sc = tethered_balloon(tether={"elements": 6})
    with pytest.raises(SteadyStateError, match="no tether length found"):  # not in one step
        length_for_altitude(sc, 1.5 * sc.tether.length, tol=1e-9, max_iterations=1)


def test_a_broken_study_case_is_recorded_as_failed_with_its_message(monkeypatch, tmp_path):
    """No "not available": an exception inside a case (here: the control design) is the
    case's recorded failure, with the exception's type and message."""
    from tetherdyn.study import cases, control, runner

    def broken(*args, **kwargs):
        raise ImportError("No module named 'tetherdyn.control.lqr'")

    monkeypatch.setattr(control, "make_controller", broken)
    monkeypatch.setattr("tetherdyn.study.steady_profile.trim", lambda sc: object())
    run = cases.study_runs(True, ["closed"])[0]
    record = runner.execute(run, str(tmp_path))
    assert record["status"] == "error"
    assert "ImportError" in record["message"] and "tetherdyn.control.lqr" in record["message"]
