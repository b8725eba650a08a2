"""Property-based fuzzing of the command line (hypothesis): scenario files, ``--set``
overrides and the files a scenario names (motion tables, initial netCDF files, gain files).

Every generated input must end in exit 0 with a valid result, exit 1 with a failure message
(and, if a file was written, a ``failed`` record), or exit 2 with a named error: never a
traceback, an internal error (exit 3), a hang, a temp file left behind, or a file at
``--out`` lost to a refused input. Cases run in-process through ``cli.main`` on a 3-element
tether for a few hundredths of a second, so each costs milliseconds.

Profiles (``TETHERDYN_FUZZ=fast|long``): ``fast`` (default, part of ``make test``) and
``long`` (``make test-fuzz``).
"""
from __future__ import annotations

import copy
import os
import signal
from pathlib import Path

import numpy as np
import pytest
import tomli_w
import xarray as xr
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from tetherdyn.cli import main

settings.register_profile("fast", max_examples=12, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
settings.register_profile("long", max_examples=400, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
PROFILE = settings.get_profile(os.environ.get("TETHERDYN_FUZZ", "fast"))
HANG_S = 120  # a case that runs longer than this is a hang

BASE = {
    "name": "fuzz",
    "environment": {"atmosphere": "constant", "wind": {"profile": "uniform", "speed": 1.0}},
    "tether": {"length": 10.0, "elements": 3, "outer_diameter": 0.005, "wall_density": 1000.0,
               "youngs_modulus": 1.0e9},
    "balloon": {"diameter": 2.0, "envelope_mass": 0.3},
    "simulation": {"duration": 0.03, "output_interval": 0.01},
}
KEYS = [
    "name", "description", "environment.atmosphere", "environment.air_density", "environment.gravity",
    "environment.temperature_offset", "environment.wind.profile", "environment.wind.speed",
    "environment.wind.direction_deg", "environment.wind.reference_speed", "environment.wind.file",
    "environment.wind_scale", "environment.gusts", "tether.model", "tether.length", "tether.elements",
    "tether.outer_diameter", "tether.inner_diameter", "tether.wall_density", "tether.fluid_density",
    "tether.youngs_modulus", "tether.axial_damping", "tether.axial_damping_ratio", "tether.bending",
    "tether.drag_coefficient", "tether.slack", "balloon.diameter", "balloon.envelope_mass",
    "balloon.gas", "balloon.gas_mass", "balloon.fill_altitude", "balloon.drag_coefficient",
    "base.kind", "base.position", "base.clamped", "base.clamp_direction", "base.motion",
    "top.kind", "top.position", "top.clamped", "simulation.duration", "simulation.output_interval",
    "simulation.initial", "simulation.solver", "simulation.rtol", "simulation.atol_position",
    "control", "colour", "tether.colour",
]
WORDS = ["steady", "vertical", "from start.nc", "uniform", "power", "table", "fixed", "prescribed",
         "ship", "free", "pinned", "balloon", "extensible", "inextensible", "radau", "rk45", "lsoda",
         "helium", "constant", "../../escaped", "/abs/x", "", "a\x00b", "vhatb-design", "m.csv"]
NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-20.0, 20.0),
    st.sampled_from([0.0, -1.0, 1e-300, 1e308, 0.5, 3.0, 1e12]),
)
INTEGERS = st.one_of(st.integers(-3, 8), st.integers(10**5, 10**30))
SCALARS = st.one_of(NUMBERS, INTEGERS, st.booleans(), st.sampled_from(WORDS), st.text(max_size=12))
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.dictionaries(st.sampled_from(["kind", "file", "profile", "amplitude",
                                                             "shape", "speed", "x"]), inner, max_size=3)),
    max_leaves=6,
)


# --------------------------------------------------------------------------- running one case
class Hang(BaseException):
    """Raised by the alarm: not an Exception, so that cli.main does not swallow it."""


def _alarm(signum, frame):
    raise Hang(f"a case ran longer than {HANG_S} s")


def run_case(folder: Path, argv: list[str], capsys, *, out: Path | None = None,
             record: bool = True) -> tuple[int, str]:
    """``main(argv)`` under a hang alarm, then the checks every outcome must pass."""
    precious = None
    if out is not None:
        out.write_bytes(b"an earlier result")
        precious = out.read_bytes()
    before = set(folder.iterdir())
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(HANG_S)
    try:
        code = main(argv)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    captured = capsys.readouterr()
    err = captured.err
    if record:
        event(f"exit {code}")
    assert code in (0, 1, 2), (code, argv, err)
    assert "Traceback" not in err and "internal error" not in err, (argv, err)
    if code != 0:
        assert "error:" in err, (argv, err)
    leftovers = [p for p in set(folder.iterdir()) - before if p.name.startswith(".") or p.suffix == ".tmp"]
    assert not leftovers, leftovers
    if out is not None:
        if code == 2:
            assert out.read_bytes() == precious, "a refused input destroyed the file at --out"
        elif out.read_bytes() != precious:
            ds = xr.load_dataset(out)  # a run's record has a status, a steady state's "converged"
            status = ds.attrs.get("status", "completed" if ds.attrs.get("converged", 1) else "failed")
            assert status in (("completed",) if code == 0 else ("failed", "completed")), ds.attrs
            if code == 0:
                assert np.all(np.isfinite(ds["position"].values))
    return code, err


def _set(data: dict, dotted: str, value) -> None:
    parts = dotted.split(".")
    node = data
    for part in parts[:-1]:
        if not isinstance(node.get(part), dict):
            node[part] = {}
        node = node[part]
    node[parts[-1]] = value


def _drop_none(value):
    if isinstance(value, dict):
        return {k: _drop_none(v) for k, v in value.items() if v is not None}
    if isinstance(value, list):
        return [_drop_none(v) for v in value if v is not None]
    return value


def _write_scenario(folder: Path, data: dict) -> Path:
    path = folder / "case.toml"
    path.write_text(tomli_w.dumps(_drop_none(data)), encoding="utf-8")
    return path


def _run_argv(path: Path, out: Path, *extra: str) -> list[str]:
    return ["run", str(path), "--out", str(out), "--no-progress", "--duration", "0.02", *extra]


# --------------------------------------------------------------------------- the properties
def test_base_case_runs(tmp_path, capsys):
    code, err = run_case(tmp_path, _run_argv(_write_scenario(tmp_path, BASE), tmp_path / "r.nc"), capsys,
                         out=tmp_path / "r.nc", record=False)
    assert code == 0, err


@PROFILE
@given(edits=st.lists(st.tuples(st.sampled_from(KEYS), st.one_of(VALUES, st.none())), min_size=1, max_size=4),
       command=st.sampled_from(["run", "steady"]))
def test_fuzzed_scenario_files(tmp_path_factory, capsys, edits, command):
    folder = tmp_path_factory.mktemp("scenario")
    data = copy.deepcopy(BASE)
    for key, value in edits:
        _set(data, key, value)  # None: the key is dropped on writing
    path, out = _write_scenario(folder, data), folder / "r.nc"
    argv = _run_argv(path, out) if command == "run" else ["steady", str(path), "--out", str(out)]
    run_case(folder, argv, capsys, out=out)


@PROFILE
@given(text=st.text(max_size=200), cut=st.integers(0, 400))
def test_fuzzed_scenario_text(tmp_path_factory, capsys, text, cut):
    """Arbitrary text spliced into a valid file: TOML errors name the line, never crash."""
    folder = tmp_path_factory.mktemp("text")
    valid = tomli_w.dumps(BASE)
    path = folder / "case.toml"
    path.write_text(valid[:cut] + text + valid[cut:], encoding="utf-8", errors="surrogatepass")
    run_case(folder, _run_argv(path, folder / "r.nc"), capsys, out=folder / "r.nc")


RAW_VALUES = st.one_of(st.text(max_size=30), st.sampled_from(
    ["1e308", "inf", "nan", "-inf", "true", "0", "-1", '"2.0"', '"../x"', "[1, 2]", "[0, 0, 0]",
     "{a = 1}", "[[[[[[1]]]]]]", '"from start.nc"', "1e-300", '""']))


@PROFILE
@given(sets=st.lists(st.tuples(st.sampled_from(KEYS + ["tether..length", "[0]", "gusts[9].x"]), RAW_VALUES),
                     min_size=1, max_size=3))
def test_fuzzed_set_overrides(tmp_path_factory, capsys, sets):
    folder = tmp_path_factory.mktemp("set")
    path, out = _write_scenario(folder, BASE), folder / "r.nc"
    extra = [arg for key, value in sets for arg in ("--set", f"{key}={value}")]
    run_case(folder, _run_argv(path, out, *extra), capsys, out=out)


CELLS = st.sampled_from(["0", "1", "0.5", "-2", "1e3", "nan", "inf", "abc", "", " ", "1e400", "1_0",
                         "0x10", "\u00e9", "2.", ".5"])
HEADERS = st.sampled_from(["time_s,x_m,y_m", "time_s,x_m,y_m,z_m", "time_s,x_m", "x_m,time_s,y_m",
                           "time_s,x_m,y_m,w", "time_s,time_s,y_m", "# comment", ""])


VALID_MOTION = st.lists(st.tuples(st.floats(-0.05, 0.05), st.floats(-0.05, 0.05)), min_size=2, max_size=5).map(  # noqa: E501
    lambda xy: [[f"{0.01 * k:g}", f"{x:.4g}", f"{y:.4g}"] for k, (x, y) in enumerate(xy)])


@PROFILE
@given(header=HEADERS, rows=st.one_of(VALID_MOTION, st.lists(st.lists(CELLS, max_size=5), max_size=5)),
       junk=st.one_of(st.just(b""), st.binary(max_size=8)))
def test_fuzzed_motion_tables(tmp_path_factory, capsys, header, rows, junk):
    folder = tmp_path_factory.mktemp("motion")
    body = "\n".join([header, *(",".join(r) for r in rows)]).encode() + junk
    (folder / "m.csv").write_bytes(body)
    data = copy.deepcopy(BASE)
    data["base"] = {"kind": "prescribed", "motion": {"kind": "table", "file": "m.csv"}}
    path, out = _write_scenario(folder, data), folder / "r.nc"
    run_case(folder, _run_argv(path, out), capsys, out=out)


@PROFILE
@given(variables=st.sets(st.sampled_from(["position", "velocity", "time", "other"])),
       n_time=st.integers(0, 2), n_node=st.sampled_from([3, 4, 5]), n_xyz=st.sampled_from([2, 3]),
       value=st.sampled_from([0.0, np.nan, np.inf, 1e200, 0.3]), node=st.integers(0, 4),
       length=st.sampled_from([10.0, 20.0, None]), raw=st.one_of(st.none(), st.binary(max_size=64)))
def test_fuzzed_initial_files(tmp_path_factory, capsys, variables, n_time, n_node, n_xyz, value, node,
                              length, raw):
    from tetherdyn.scenarios.loader import scenario_to_toml
    from tetherdyn.scenarios.schema.scenario import Scenario

    folder = tmp_path_factory.mktemp("initial")
    start = folder / "start.nc"
    if raw is not None:
        start.write_bytes(raw)
    else:
        pos = np.zeros((n_time, n_node, n_xyz))
        pos[:, :, -1] = np.linspace(0.0, 10.0, n_node)
        if n_time:
            pos[-1, min(node, n_node - 1), 0] = value
        arrays = {"position": pos, "velocity": np.zeros_like(pos), "other": np.ones(n_time)}
        ds = xr.Dataset({name: (("time",) if name == "other" else ("time", "node", "xyz"), arrays[name])
                         for name in variables if name in arrays})
        if length is not None:
            other = copy.deepcopy(BASE)
            other["tether"]["length"] = length
            ds.attrs["scenario_toml"] = scenario_to_toml(Scenario.model_validate(other))
        ds.to_netcdf(start)
    data = copy.deepcopy(BASE)
    data["simulation"]["initial"] = "from start.nc"
    path, out = _write_scenario(folder, data), folder / "r.nc"
    run_case(folder, _run_argv(path, out), capsys, out=out)


@PROFILE
@given(variables=st.sets(st.sampled_from(["K", "S", "x0", "u0", "pole_real", "cost_weight"])),
       kind=st.sampled_from(["tetherdyn LQR design", "something else", None]),
       value=st.sampled_from([0.0, np.nan, 1.0]), raw=st.one_of(st.none(), st.binary(max_size=32)))
def test_fuzzed_gain_files(tmp_path_factory, capsys, variables, kind, value, raw):
    folder = tmp_path_factory.mktemp("gain")
    gain = folder / "K.nc"
    if raw is not None:
        gain.write_bytes(raw)
    else:
        dims = {"K": ("control", "state"), "S": ("state", "state_in"), "x0": ("state",),
                "u0": ("control",), "pole_real": ("pole",), "cost_weight": ("cost_output",)}
        sizes = {"control": 2, "state": 4, "state_in": 4, "pole": 4, "cost_output": 2}
        ds = xr.Dataset({n: (dims[n], np.full([sizes[d] for d in dims[n]], value)) for n in variables},
                        attrs={} if kind is None else {"kind": kind})
        ds.to_netcdf(gain)
    data = copy.deepcopy(BASE)
    data["base"] = {"kind": "ship"}
    data["control"] = {"gain_file": "K.nc"}
    path, out = _write_scenario(folder, data), folder / "r.nc"
    run_case(folder, _run_argv(path, out), capsys, out=out)


@pytest.mark.parametrize("argv", [["plot"], ["linearize"], ["steady"]])
def test_commands_on_a_missing_scenario(tmp_path, capsys, argv):
    run_case(tmp_path, argv + [str(tmp_path / "none.toml")], capsys, record=False)


@PROFILE
@given(variables=st.sets(st.sampled_from(["position", "top_tension", "base_tension", "max_axial_stress",
                                          "max_longitudinal_stress", "junk"])),
       n_time=st.integers(0, 3), value=st.sampled_from([0.0, np.nan, np.inf, 1e300]),
       times=st.one_of(st.none(), st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=3)),
       raw=st.one_of(st.none(), st.binary(max_size=64)))
def test_fuzzed_plot_files(tmp_path_factory, capsys, variables, n_time, value, times, raw):
    folder = tmp_path_factory.mktemp("plot")
    source = folder / "r.nc"
    if raw is not None:
        source.write_bytes(raw)
    else:
        pos = np.full((n_time, 3, 3), value)
        data = {"position": (("time", "node", "xyz"), pos), "junk": (("x",), [1.0])}
        data.update({n: (("time",), np.full(n_time, value)) for n in variables if n not in data})
        xr.Dataset({n: data[n] for n in variables}, coords={"time": np.arange(n_time) * 0.5,
                                                            "xyz": ["x", "y", "z"]}).to_netcdf(source)
    argv = ["plot", str(source), "--out", str(folder / "p")]
    if times:
        argv += ["--times", *map(str, times)]
    run_case(folder, argv, capsys)
