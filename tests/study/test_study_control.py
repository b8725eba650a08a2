"""The study's closed-loop runs share one design per linear model and weighting
(tetherdyn.study.control): the same gain as a fresh design, a new controller each run."""
from __future__ import annotations

import numpy as np

from tetherdyn.scenarios.loader import load_scenario
from tetherdyn.study import cases as C
from tetherdyn.study import control
from tetherdyn.study.steady_profile import trim


def _trim(**changes):
    base, extra = C.base_scenario_name()
    return trim(load_scenario(base, {**extra, "tether.elements": 6, **changes}))


def test_runs_that_differ_in_their_gust_share_one_design(monkeypatch):
    monkeypatch.setattr(control, "_designs", {})
    calls = []
    design = control.design_integral_lqr

    def counted(*args, **kwargs):
        calls.append(1)
        return design(*args, **kwargs)

    monkeypatch.setattr(control, "design_integral_lqr", counted)
    gust = {"shape": "one-minus-cosine", "axis": "x", "amplitude": 10.0, "start": 60.0, "duration": 120.0}
    first, _ = control.make_controller(_trim(**{"environment.gusts": [gust]}), "closed")
    second, _ = control.make_controller(_trim(**{"environment.gusts": [dict(gust, axis="y", duration=30.0)]}),
                                        "closed")
    assert len(calls) == 1  # the gust does not enter the linear model about the trim
    assert first is not second  # each run gets its own controller (integrator, estimator states)
    control.make_controller(_trim(), "cheap-control")
    assert len(calls) == 2  # another weighting is another design

    monkeypatch.setattr(control, "_designs", {})
    fresh, _ = control.make_controller(_trim(), "closed")
    assert len(calls) == 3
    for a, b in ((first, fresh), (second, fresh)):
        np.testing.assert_array_equal(a.K, b.K)


def test_a_changed_plant_gets_its_own_design(monkeypatch):
    monkeypatch.setattr(control, "_designs", {})
    light = control.make_controller(_trim(), "closed")[0]
    heavy = control.make_controller(_trim(**{"base.ship.mass": 3.0e8}), "closed")[0]
    assert len(control._designs) == 2
    assert not np.array_equal(light.K, heavy.K)
