"""A start the integrator cannot step from (non-finite state or derivative) fails at once
with when, where and what, instead of looping forever in compiled code; every step-size
comparison of the native integrator is NaN-safe; a long run stops on Ctrl-C."""
from __future__ import annotations

import importlib
import math
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from tetherdyn.errors import IntegrationError
from tetherdyn.numerics.radau_kernels import NATIVE_NOT_FINITE, SF_H
from tetherdyn.numerics.samples import allocate_recording
from tetherdyn.scenarios import load_scenario
from tetherdyn.solvers.run_output import sample_times
from tetherdyn.solvers.simulate import simulate

sim_mod = importlib.import_module("tetherdyn.solvers.simulate")
radau = importlib.import_module("tetherdyn.numerics.radau")

TD = [sys.executable, "-m", "tetherdyn.cli"]
VERTICAL = ["--duration", "1", "--no-progress", "--set", "simulation.initial=vertical"]


@pytest.mark.parametrize("override, key", [
    ("environment.wind.speed=1e200", "environment.wind.speed"),
    ("environment.gravity=1e308", "environment.gravity"),
])
def test_cli_non_finite_start_is_refused_before_integrating(tmp_path, override, key):
    """The issue's reproducers (before the fixes these never returned): the schema now
    refuses them as bad input, naming the key; the integrator's own guard for starts that
    pass validation is tested below."""
    out = tmp_path / "run.nc"
    proc = subprocess.run([*TD, "run", "lab-balloon", *VERTICAL, "--set", override, "--out", str(out)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 2, proc.stderr
    assert key in proc.stderr and "must be" in proc.stderr
    assert "Traceback" not in proc.stderr and not out.exists()


def _lab(**overrides):
    return load_scenario("lab-balloon", {"simulation.duration": 1.0, **overrides})


def _spoilt_start(spoil):
    """The lab balloon with a start state (positions, velocities) that ``spoil`` edits:
    what a file or a caller may hand the integrator past the scenario's checks."""
    scenario = _lab(**{"simulation.initial": "vertical"})
    model = sim_mod.build_model(scenario)
    y0, _ = sim_mod.initial_state(model)
    r, v = model.nodes(0.0, y0)  # copies
    spoil(r, v)
    return scenario, model, model.pack(r, v)


@pytest.mark.parametrize("spoil, node, quantity", [
    (lambda r, v: v[3].__setitem__(0, np.nan), 3, "velocity node3.vx"),
    (lambda r, v: r[5].__setitem__(2, 1e200), None, "acceleration"),
])
def test_start_with_non_finite_entries(spoil, node, quantity):
    scenario, model, y0 = _spoilt_start(spoil)
    with pytest.raises(IntegrationError) as info:
        simulate(scenario, model=model, y0=y0)
    err = info.value
    assert err.time == 0.0 and quantity in err.quantity
    if node is not None:
        assert err.node == node
    # what was computed (the t = 0 sample) is kept, and the file says when, where, what
    ds = err.partial.dataset
    assert ds.attrs["status"] == "failed" and ds.sizes["time"] == 1
    assert ds.attrs["failure_time"] == 0.0 and ds.attrs["failure_node"] == err.node
    assert quantity in ds.attrs["failure_quantity"]


class _NanAfterFirstUpdate:
    """A controller whose gain has gone bad: finite thrust at t = 0, NaN afterwards."""

    interval = 0.25

    def __init__(self, thrust0):
        self.thrust0 = np.asarray(thrust0, float)

    def thrust(self, t, y):
        return self.thrust0 if t == 0.0 else np.full(3, np.nan)


def test_non_finite_control_thrust_fails_at_the_update():
    scenario = load_scenario("vhatb-ship", {"simulation.duration": 1.0, "tether.elements": 8,
                                            "control.enabled": False})
    model = sim_mod.build_model(scenario)
    y0, _ = sim_mod.initial_state(model)
    with pytest.raises(IntegrationError) as info:
        simulate(scenario, model=model, y0=y0, controller=_NanAfterFirstUpdate(model.thrust.copy()))
    err = info.value
    assert err.time == pytest.approx(0.25) and err.node == 0
    assert "control thrust" in err.quantity
    assert err.partial.dataset.attrs["failure_time"] == pytest.approx(0.25)
    assert "control thrust" in err.partial.dataset.attrs["failure_quantity"]


def _native(scenario):
    model = sim_mod.build_model(scenario)
    y0 = model.pack(sim_mod.straight_configuration(model))
    solver = radau.Radau(model, 1e-6, np.full(2 * model.n_dof, 1e-6), 1.0, 1.5, 1e-3)
    rec = allocate_recording(model, sample_times(0.5, 1.0))
    solver.start(0.0, y0, 1.0)
    return solver, rec


@pytest.mark.parametrize("h", [math.nan, 0.0, -1.0])
def test_native_step_size_comparisons_are_nan_safe(h):
    """Whatever sets the step to NaN, the compiled loop returns a failure code."""
    solver, rec = _native(_lab(**{"simulation.initial": "vertical"}))
    solver.sf[SF_H] = h
    assert solver.advance(1.0, 400, rec) == NATIVE_NOT_FINITE


def test_native_non_finite_error_estimate_ends_in_a_failure():
    """A state that turns NaN inside a step (here: the wind blows up after t = 0) gives a
    failure code, never an endless loop of NaN steps."""
    scenario = _lab(**{"simulation.initial": "vertical"})
    solver, rec = _native(scenario)
    solver.model.wind_field.spec[:] = np.nan  # the kernels read the wind from these arrays
    assert solver.advance(1.0, 400, rec) < 0


def test_chunks_are_bounded_by_work():
    """The compiled loop returns to Python about every NATIVE_CHUNK_WORK / n_dof steps,
    so Ctrl-C is seen promptly on a big model too."""
    small = _native(_lab(**{"simulation.initial": "vertical"}))[0]
    big = _native(_lab(**{"simulation.initial": "vertical", "tether.elements": 400}))[0]
    assert big.chunk * big.model.n_dof <= 2 * radau.NATIVE_CHUNK_WORK
    assert small.chunk <= radau.NATIVE_CHUNK and big.chunk < small.chunk


def test_ctrl_c_stops_a_long_native_run(tmp_path):
    """SIGINT during a long compiled integration: exit 130, no result file, no temp file.
    (The bar is drawn before the libraries load; the signal waits until it has moved.)"""
    out = tmp_path / "long.nc"
    proc = subprocess.Popen([*TD, "run", "lab-balloon", "--duration", "1e7", "--set",
                             "simulation.output_interval=100.0", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        seen = ""
        deadline = time.monotonic() + 600
        while not re.search(r"\| *[1-9][0-9.]*/", seen) and time.monotonic() < deadline:
            char = proc.stderr.read(1)
            assert char, f"the run ended before its bar moved: {seen}"
            seen += char
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130
    assert not any(tmp_path.iterdir())


def test_a_chunk_may_end_between_the_samples_of_one_step(monkeypatch):
    """A long step with many output times in it (the step grows after a gust) is recorded
    over several returns to Python, with the same result as in one go."""
    scenario = _lab(**{"simulation.output_interval": 0.001})
    whole = simulate(scenario).dataset
    calls = []
    advance = radau.Radau.advance

    def counting(self, *args):
        calls.append(self.t)
        return advance(self, *args)

    monkeypatch.setattr(radau, "NATIVE_CHUNK_WORK", 1)  # chunk = NATIVE_CHUNK_MIN evaluations
    monkeypatch.setattr(radau.Radau, "advance", counting)
    chunked = simulate(scenario)
    steps = chunked.summary["steps"]
    assert len(calls) >= 1000 / radau.NATIVE_CHUNK_MIN > 2 * steps
    for name in ("position", "velocity", "tension", "wind"):
        np.testing.assert_array_equal(chunked.dataset[name].values, whole[name].values)
