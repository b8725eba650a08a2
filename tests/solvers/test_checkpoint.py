"""Checkpoints: ``simulation.checkpoint_interval`` no longer hangs ``run``, writing them
does not change the trajectory, and a resumed run is bit for bit the uninterrupted one
(the checkpoint holds the whole state the native Radau IIA carries from step to step);
a checkpoint of another scenario is refused with exit 2."""
from __future__ import annotations

import importlib
import subprocess
import sys

import numpy as np
import pytest

from tetherdyn.cli import main
from tetherdyn.io.checkpoint import checkpoint_path, read_checkpoint, scenario_differences
from tetherdyn.io.results import read_dataset
from tetherdyn.scenarios import load_scenario
from tetherdyn.scenarios.loader import scenario_to_toml
from tetherdyn.solvers.simulate import simulate

radau = importlib.import_module("tetherdyn.numerics.radau")

LAB = {"simulation.duration": 12.0, "environment.gusts[0].start": 2.0,
       "simulation.output_interval": 0.1}
DATA = ("position", "velocity", "tension", "wind", "base_force", "max_longitudinal_stress")


@pytest.fixture
def small_chunks(monkeypatch):
    """Return to Python every ~10 steps, so that a short run has many chunk ends."""
    monkeypatch.setattr(radau, "NATIVE_CHUNK_WORK", 600)


def _assert_same_run(a, b):
    assert a.sizes["time"] == b.sizes["time"]
    for name in DATA:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


def test_cli_checkpoint_interval_does_not_hang(tmp_path):
    """The issue's reproducer (it never returned before the fix)."""
    proc = subprocess.run([sys.executable, "-m", "tetherdyn.cli", "run", "lab-balloon", "--duration",
                           "1", "--set", "simulation.checkpoint_interval=0.2", "--no-progress",
                           "--out", str(tmp_path / "lab.nc")], capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "lab.nc").is_file()
    assert not checkpoint_path(tmp_path / "lab.nc").exists()  # removed once the run completed


class _Stop(Exception):
    pass


def _interrupted(scenario, path, t_stop):
    def progress(t, t_end):
        if t > t_stop and path.exists():
            raise _Stop

    with pytest.raises(_Stop):
        simulate(scenario, checkpoint=path, progress=progress)


TURBULENCE = {"environment.turbulence.seed": 2, "environment.turbulence.ramp": 1.0}


@pytest.mark.parametrize("extra", [{}, TURBULENCE], ids=["gust", "gust+turbulence"])
def test_checkpoints_do_not_change_the_run_and_resume_bit_for_bit(tmp_path, small_chunks, extra):
    """A resumed turbulent run regenerates the same field (on the run's initial state)."""
    plain = load_scenario("lab-balloon", {**LAB, **extra})
    checkpointed = load_scenario("lab-balloon", {**LAB, **extra,
                                                 "simulation.checkpoint_interval": 1.0})
    reference = simulate(plain).dataset
    path = tmp_path / "lab.checkpoint.nc"
    full = simulate(checkpointed, checkpoint=path).dataset
    _assert_same_run(full, reference)
    written = read_dataset(path)
    assert written.attrs["status"] == "interrupted" and 0.0 < written.attrs["checkpoint_time"] < 12.0

    path.unlink()
    _interrupted(checkpointed, path, t_stop=6.0)
    checkpoint = read_checkpoint(path, scenario_to_toml(checkpointed))
    assert 1.0 <= checkpoint.time < 12.0
    resumed = simulate(checkpointed, resume=checkpoint, checkpoint=path).dataset
    _assert_same_run(resumed, reference)
    assert resumed.attrs["solver_steps"] == full.attrs["solver_steps"]


def test_cli_resume_continues_and_refuses_another_scenario(tmp_path, small_chunks, capsys):
    out = tmp_path / "lab.nc"
    args = ["run", "lab-balloon", "--no-progress", "--out", str(out), "--checkpoint-interval", "1"]
    sets = [x for k, v in LAB.items() for x in ("--set", f"{k}={v}")]
    scenario = load_scenario("lab-balloon", {**LAB, "simulation.checkpoint_interval": 1.0})
    _interrupted(scenario, checkpoint_path(out), t_stop=5.0)

    assert main([*args, *sets, "--set", "environment.wind.speed=2.0", "--resume"]) == 2
    err = capsys.readouterr().err
    assert "different scenario" in err and "environment.wind.speed" in err
    assert checkpoint_path(out).exists() and not out.exists()

    assert main([*args[:-2], *sets, "--resume"]) == 0  # the interval may differ on a resume
    _assert_same_run(read_dataset(out), simulate(load_scenario("lab-balloon", LAB)).dataset)
    assert not checkpoint_path(out).exists()


def test_resume_without_checkpoint_is_bad_input(tmp_path, capsys):
    assert main(["run", "lab-balloon", "--no-progress", "--out", str(tmp_path / "x.nc"),
                 "--resume"]) == 2
    assert "not found" in capsys.readouterr().err


def test_scenario_differences_ignore_only_the_checkpoint_interval():
    a = scenario_to_toml(load_scenario("lab-balloon"))
    b = scenario_to_toml(load_scenario("lab-balloon", {"simulation.checkpoint_interval": 5.0}))
    c = scenario_to_toml(load_scenario("lab-balloon", {"environment.gusts[0].amplitude": 0.3}))
    assert scenario_differences(a, b) == []
    assert [d.split(":")[0] for d in scenario_differences(a, c)] == ["environment.gusts[0].amplitude"]
