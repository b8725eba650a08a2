"""The command line: in-process through ``main([...])`` and once as a subprocess."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from tetherdyn.cli import main
from tetherdyn.cli.registry import COMMANDS
from tetherdyn.errors import ScenarioError, TetherdynError
from tetherdyn.scenarios import builtin_text

BUILTINS = ["aerostat", "hanging-chain", "lab-balloon", "vhatb"]

BAD_SCENARIO = """\
name = "bad"

[tether]
length = 10.0
outer_diameter = 0.01
wall_density = 1000.0
youngs_modulus = 1.0e9
elements = 0

[balloon]
diameter = 2.0
envelope_mass = 0.5
"""


def test_scenarios_lists_every_builtin(capsys):
    from tetherdyn.scenarios import list_builtin

    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    names = [line.split()[0] for line in out.splitlines() if line.strip()]
    assert names == [name for name, _ in list_builtin()]
    assert set(BUILTINS) <= set(names)


def test_scenarios_list_json(capsys):
    assert main(["scenarios", "list", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(BUILTINS) <= {d["name"] for d in doc}
    assert all(d["description"] for d in doc)


def test_scenarios_show_prints_parseable_toml(capsys):
    assert main(["scenarios", "show", "vhatb"]) == 0
    out = capsys.readouterr().out
    data = tomllib.loads(out)
    assert data["name"] == "vhatb"
    assert out.rstrip("\n") == builtin_text("vhatb").rstrip("\n")


def test_scenarios_show_json(capsys):
    assert main(["scenarios", "show", "lab-balloon", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["name"] == "lab-balloon"
    assert tomllib.loads(doc["toml"])["name"] == "lab-balloon"


def test_scenarios_show_unknown_name(capsys):
    assert main(["scenarios", "show", "nope"]) == 2
    err = capsys.readouterr().err
    assert "nope" in err and "vhatb" in err and "Traceback" not in err


def test_scenarios_show_needs_a_name(capsys):
    assert main(["scenarios", "show"]) == 2
    assert "NAME" in capsys.readouterr().err


def test_bad_scenario_file_exit_2(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(BAD_SCENARIO, encoding="utf-8")
    assert main(["run", str(path), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "tether.elements = 0" in err and ">= 1" in err
    assert "Traceback" not in err


def test_bad_override_exit_2(capsys):
    assert main(["run", "vhatb", "--no-progress", "--set", "tether.colour=red"]) == 2
    err = capsys.readouterr().err
    assert "tether.colour" in err and "unknown key" in err


def test_missing_scenario_file_exit_2(tmp_path, capsys):
    assert main(["run", str(tmp_path / "nowhere.toml")]) == 2
    err = capsys.readouterr().err
    assert "nowhere.toml" in err and "not found" in err


def test_plot_missing_file_exit_2(tmp_path, capsys):
    assert main(["plot", str(tmp_path / "nothing.nc")]) == 2
    assert "nothing.nc" in capsys.readouterr().err


def test_unknown_subcommand_exit_2(capsys):
    assert main(["fly"]) == 2
    err = capsys.readouterr().err
    assert "fly" in err and "Traceback" not in err


def test_no_subcommand_exit_2(capsys):
    assert main([]) == 2


def test_help_exit_0(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    for name in ("scenarios", "run", "plot"):
        assert name in out


def test_every_command_has_json():
    for name in COMMANDS:
        assert COMMANDS[name].json_option, name


def test_subprocess_bad_scenario_and_list(tmp_path):
    """One real process: the module entry point, exit codes and no traceback."""
    path = tmp_path / "bad.toml"
    path.write_text(BAD_SCENARIO, encoding="utf-8")
    cmd = [sys.executable, "-m", "tetherdyn.cli"]
    bad = subprocess.run(cmd + ["run", str(path), "--no-progress"], capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2
    assert "tether.elements" in bad.stderr and "Traceback" not in bad.stderr
    ok = subprocess.run(cmd + ["scenarios"], capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0, ok.stderr
    assert set(BUILTINS) <= {line.split()[0] for line in ok.stdout.splitlines()}
    unknown = subprocess.run(cmd + ["fly"], capture_output=True, text=True, timeout=120)
    assert unknown.returncode == 2 and "Traceback" not in unknown.stderr


# --------------------------------------------------------------------------- run plumbing
# The simulator is replaced by a fake here: these tests check the CLI's wiring (overrides,
# progress callback, output file, summary, exit codes), not the physics.
class _FakeResult:
    def __init__(self, status="completed", message=""):
        self.dataset = {"fake": True}
        self.status = status
        self.message = message
        self.summary = {"solver": "fake", "max_top_tension_N": 12.5}


def _install_fakes(monkeypatch, simulate):
    import types

    import tetherdyn.io.checkpoint  # noqa: F401  (the real package first: run imports it)

    written = []
    run_mod = types.ModuleType("tetherdyn.control.run_scenario")
    run_mod.run = lambda scenario, gain_file=None, **options: simulate(scenario, **options)
    io_mod = types.ModuleType("tetherdyn.io.results")
    io_mod.write_dataset = lambda ds, path: written.append((ds, path)) or path
    sim_mod = types.ModuleType("tetherdyn.solvers.simulate")
    sim_mod.simulate = simulate
    monkeypatch.setitem(sys.modules, "tetherdyn.control.run_scenario", run_mod)
    monkeypatch.setitem(sys.modules, "tetherdyn.solvers.simulate", sim_mod)
    monkeypatch.setitem(sys.modules, "tetherdyn.io.results", io_mod)
    # the fakes compile nothing: no compile notice, whatever the state of the numba cache
    monkeypatch.setattr("tetherdyn.cli.commands.run.announce_compile", lambda kernels, tell=None: None)
    return written


def test_run_wiring_with_fake_simulator(monkeypatch, tmp_path, capsys):
    seen = {}

    def simulate(scenario, progress=None):
        seen["scenario"] = scenario
        for t in (0.0, 1.0, 2.0):
            progress(t, scenario.simulation.duration)
        return _FakeResult()

    written = _install_fakes(monkeypatch, simulate)
    out = tmp_path / "r.nc"
    code = main(["run", "hanging-chain", "--duration", "2", "--set", "tether.elements=8",
                 "--out", str(out), "--json"])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "completed" and doc["solver"] == "fake"
    assert doc["output"] == str(out) and doc["summary"]["max_top_tension_N"] == 12.5
    assert seen["scenario"].simulation.duration == 2.0
    assert seen["scenario"].tether.elements == 8
    assert written == [({"fake": True}, out)]


def test_run_default_output_and_human_summary(monkeypatch, tmp_path, capsys):
    written = _install_fakes(monkeypatch, lambda scenario, progress=None: _FakeResult())
    monkeypatch.chdir(tmp_path)
    assert main(["run", "lab-balloon", "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "max_top_tension_N" in out and "fake" in out
    assert written[0][1] == Path("results") / "lab-balloon.nc"


def test_run_integration_failure_writes_partial_beside_and_exits_1(monkeypatch, tmp_path, capsys):
    from tetherdyn.errors import IntegrationError

    def simulate(scenario, progress=None):
        raise IntegrationError("step size collapsed", time=12.5, node=3,
                               quantity="tension is NaN", partial=_FakeResult("failed", "x"))

    written = _install_fakes(monkeypatch, simulate)
    out = tmp_path / "partial.nc"
    assert main(["run", "vhatb", "--no-progress", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "t = 12.5 s" in err and "node 3" in err and "tension is NaN" in err
    assert "Traceback" not in err
    assert written and written[0][1] == tmp_path / "partial.failed.nc"  # never over --out


def test_integration_error_message():
    from tetherdyn.errors import IntegrationError, TetherdynError

    err = IntegrationError("reduce the time step", time=3.0, node=7, quantity="velocity is inf")
    assert isinstance(err, TetherdynError) and err.partial is None
    text = str(err)
    assert "t = 3 s" in text and "node 7" in text and "velocity is inf" in text
    assert "reduce the time step" in text


# --------------------------------------------------------------------------- registry
def test_registry_adds_a_command(monkeypatch, capsys):
    from tetherdyn.cli import registry

    registry.load_command_modules()  # the real commands register in the real table first
    monkeypatch.setattr(registry, "COMMANDS", dict(registry.COMMANDS))

    @registry.command("hello", "say hello", lambda p: p.add_argument("--who", default="world"))
    def cmd_hello(args):
        print("hello", args.who, "json" if args.json else "text")
        return 0

    assert main(["hello", "--who", "you", "--json"]) == 0
    assert capsys.readouterr().out.strip() == "hello you json"
    with pytest.raises(ValueError, match="twice"):
        registry.command("hello", "again")(cmd_hello)


def test_command_modules_are_discovered(monkeypatch, tmp_path, capsys):
    """A module in tetherdyn.cli.commands registers its command without editing the parser."""
    import types

    from tetherdyn.cli import registry

    registry.load_command_modules()  # the real commands register in the real table first
    (tmp_path / "greet.py").write_text(
        "from tetherdyn.cli.registry import command\n"
        "@command('greet', 'greet someone')\n"
        "def cmd_greet(args):\n"
        "    print('greetings')\n"
        "    return 0\n",
        encoding="utf-8",
    )
    package = types.ModuleType("tetherdyn.cli.commands")
    package.__path__ = [str(tmp_path)]
    monkeypatch.setitem(sys.modules, "tetherdyn.cli.commands", package)
    monkeypatch.delitem(sys.modules, "tetherdyn.cli.commands.greet", raising=False)
    monkeypatch.setattr(registry, "COMMANDS", dict(registry.COMMANDS))
    try:
        assert main(["greet"]) == 0
        assert capsys.readouterr().out.strip() == "greetings"
    finally:
        sys.modules.pop("tetherdyn.cli.commands.greet", None)


# --------------------------------------------------------------------------- output paths
def _output_cases(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("keep me")
    return afile, {
        "a folder": (str(tmp_path), "is a folder, not a file"),
        "parent is a file": (str(afile / "x.nc"), "is a file, not a folder"),
        "empty": ("", "an empty path"),
        "name too long": (str(tmp_path / ("x" * 300)), "longer than 255 bytes"),
    }


@pytest.mark.parametrize("argv", [
    ["run", "lab-balloon", "--no-progress", "--out"],
    ["linearize", "lab-balloon", "--out"],
    ["steady", "lab-balloon", "--out"],
    ["control", "vhatb-ship", "--out"],
])
@pytest.mark.parametrize("case", ["a folder", "parent is a file", "empty", "name too long"])
def test_bad_output_file_is_refused_before_computing(tmp_path, capsys, monkeypatch, argv, case):
    afile, cases = _output_cases(tmp_path)
    value, problem = cases[case]
    monkeypatch.setattr("tetherdyn.scenarios.loader.scenario_to_toml",
                        lambda s: pytest.fail("computing started"), raising=True)
    assert main(argv + [value]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and problem in err and "Traceback" not in err
    assert afile.read_text() == "keep me"


@pytest.mark.parametrize("argv, option", [
    (["study", "vhatb", "--quick", "--out"], "--out"),
    (["steady", "lab-balloon", "--plot"], "--plot"),
    (["control", "vhatb-ship", "--plots"], "--plots"),
])
def test_bad_output_folder_is_refused(tmp_path, capsys, argv, option):
    afile, _ = _output_cases(tmp_path)
    assert main(argv + [str(afile)]) == 2
    err = capsys.readouterr().err
    assert option in err and "is a file, not a folder" in err and str(afile) in err


def test_plot_output_folder_and_corrupt_file(tmp_path, capsys):
    bad = tmp_path / "bad.nc"
    bad.write_text("s3cr3t, not netCDF")
    assert main(["plot", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.nc" in err and "netCDF" in err and "s3cr3t" not in err and "Traceback" not in err
    assert main(["plot", str(bad), "--out", str(bad)]) == 2
    assert "is a file, not a folder" in capsys.readouterr().err


def test_default_output_stays_in_results(monkeypatch, tmp_path, capsys):
    written = _install_fakes(monkeypatch, lambda scenario, progress=None: _FakeResult())
    monkeypatch.chdir(tmp_path)
    assert main(["run", "lab-balloon", "--no-progress", "--set", 'name="../../escaped"']) == 2
    assert "name = '../../escaped'" in capsys.readouterr().err
    assert main(["run", "lab-balloon", "--no-progress", "--set", 'name="a\x00b"']) == 2
    assert written == []


def test_readonly_folder_is_refused(tmp_path, capsys):
    import os

    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        if os.access(folder, os.W_OK) and os.geteuid() == 0:
            pytest.skip("root writes into read-only folders")
        assert main(["steady", "lab-balloon", "--out", str(folder / "s.nc")]) == 2
        assert "not writable" in capsys.readouterr().err
    finally:
        folder.chmod(0o755)


# --------------------------------------------------------------------------- exit codes
def test_internal_error_has_its_own_exit_code(monkeypatch, capsys):
    from tetherdyn import cli

    def boom(scenario, progress=None):
        raise ZeroDivisionError("oops")

    _install_fakes(monkeypatch, boom)
    assert main(["run", "lab-balloon", "--no-progress"]) == cli.EXIT_INTERNAL == 3
    err = capsys.readouterr().err
    assert "internal error (a bug in tetherdyn): ZeroDivisionError: oops" in err
    assert "--traceback" in err and "Traceback" not in err
    assert main(["--traceback", "run", "lab-balloon", "--no-progress"]) == 3
    assert "Traceback" in capsys.readouterr().err
    monkeypatch.setenv("TETHERDYN_TRACEBACK", "1")
    assert main(["run", "lab-balloon", "--no-progress"]) == 3
    assert "Traceback" in capsys.readouterr().err


def test_keyboard_interrupt_exits_130_in_one_line(monkeypatch, capsys):
    def interrupted(scenario, progress=None):
        raise KeyboardInterrupt

    _install_fakes(monkeypatch, interrupted)
    assert main(["run", "lab-balloon", "--no-progress"]) == 130
    err = capsys.readouterr().err
    assert err.strip() == "tetherdyn: interrupted by SIGINT"


class _NoSteadyState(TetherdynError):
    """An error class added after the CLI was written: a computation with no result."""


class _BadKey(ScenarioError):
    """A new kind of bad input."""


@pytest.mark.parametrize("error, code", [
    (_NoSteadyState("no steady state: Newton stalled at 3e-2"), 1),
    (_BadKey("tether.colour = 'red': not a key"), 2),
    (FileNotFoundError(2, "No such file or directory", "gone.nc"), 2),
    (KeyError("x"), 3),
])
def test_exit_codes_follow_the_error_class(monkeypatch, capsys, error, code):
    """main maps by class: a subclass added later gets its parent's code, one line, no traceback."""
    def fail(scenario, progress=None):
        raise error

    _install_fakes(monkeypatch, fail)
    assert main(["run", "lab-balloon", "--no-progress"]) == code
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.startswith("tetherdyn: ")
    if code in (1, 2):
        assert len(err.strip().splitlines()) == 1


def test_sigterm_exits_143_in_one_line(monkeypatch, capsys):
    import os
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signal handlers can only be set in the main thread")

    def terminated(scenario, progress=None):
        os.kill(os.getpid(), signal.SIGTERM)
        pytest.fail("SIGTERM did not stop the command")

    _install_fakes(monkeypatch, terminated)
    previous = signal.getsignal(signal.SIGTERM)
    assert main(["run", "lab-balloon", "--no-progress"]) == 143
    assert capsys.readouterr().err.strip() == "tetherdyn: interrupted by SIGTERM"
    assert signal.getsignal(signal.SIGTERM) is previous  # restored after the command


def test_a_broken_command_module_fails_loudly(monkeypatch, tmp_path, capsys):
    """A command module that cannot be imported is a bug: exit 3 naming it, never skipped."""
    import types

    from tetherdyn.cli import registry

    registry.load_command_modules()  # the real commands register in the real table first
    (tmp_path / "broken.py").write_text("import tetherdyn.no_such_module\n", encoding="utf-8")
    package = types.ModuleType("tetherdyn.cli.commands")
    package.__path__ = [str(tmp_path)]
    monkeypatch.setitem(sys.modules, "tetherdyn.cli.commands", package)
    monkeypatch.setattr(registry, "COMMANDS", dict(registry.COMMANDS))
    try:
        assert main(["scenarios"]) == 3
        assert "tetherdyn.no_such_module" in capsys.readouterr().err
    finally:
        sys.modules.pop("tetherdyn.cli.commands.broken", None)


def _fake_result(path, times=(0.0, 1.0, 2.0)):
    import numpy as np
    import xarray as xr

    n = len(times)
    series = {k: (("time",), np.ones(n)) for k in ("top_tension", "base_tension", "max_axial_stress",
                                                    "max_longitudinal_stress")}
    pos = np.zeros((n, 3, 3))
    pos[:, :, 2] = [0.0, 1.0, 2.0]
    xr.Dataset({"position": (("time", "node", "xyz"), pos), **series},
               coords={"time": list(times), "xyz": ["x", "y", "z"]}).to_netcdf(path)
    return path


@pytest.mark.parametrize("times, expected", [(["99"], "outside the run"), (["nan"], "finite"),
                                             (["1", "inf"], "finite")])
def test_plot_times_outside_the_run(tmp_path, capsys, times, expected):
    source = _fake_result(tmp_path / "r.nc")
    assert main(["plot", str(source), "--times", *times, "--out", str(tmp_path / "p")]) == 2
    err = capsys.readouterr().err
    assert "--times" in err and expected in err and "Traceback" not in err


def test_plot_foreign_netcdf(tmp_path, capsys):
    import xarray as xr

    path = tmp_path / "other.nc"
    xr.Dataset({"temperature": (("t",), [1.0, 2.0])}).to_netcdf(path)
    assert main(["plot", str(path)]) == 2
    assert "has no variable 'time'" in capsys.readouterr().err
