"""Bad files named inside a scenario: exit code 2, the key, the value, no traceback."""
from __future__ import annotations

import pytest

from tetherdyn.cli import main
from tetherdyn.errors import ScenarioError
from tetherdyn.scenarios import load_scenario

SCENARIO = """
name = "bad-file"
[environment]
wind = {{ profile = "table", file = "{wind}" }}
[tether]
length = 10.0
outer_diameter = 0.01
wall_density = 1000.0
youngs_modulus = 1e9
[balloon]
diameter = 2.0
envelope_mass = 0.5
[base]
kind = "{base}"
{motion}
"""


def _run(tmp_path, capsys, **fields):
    text = SCENARIO.format(**{"wind": "vhatb-design", "base": "fixed", "motion": "", **fields})
    path = tmp_path / "bad.toml"
    path.write_text(text)
    code = main(["run", str(path), "--out", str(tmp_path / "out.nc"), "--no-progress"])
    return code, capsys.readouterr().err


def test_missing_wind_table(tmp_path, capsys):
    code, err = _run(tmp_path, capsys, wind="no-such-table.csv")
    assert code == 2
    assert "environment.wind" in err and "no-such-table.csv" in err
    assert "Traceback" not in err


def test_wind_table_with_unsorted_altitudes(tmp_path, capsys):
    (tmp_path / "w.csv").write_text("altitude_m,speed_m_s\n0,1\n100,2\n50,3\n")
    code, err = _run(tmp_path, capsys, wind="w.csv")
    assert code == 2
    assert "w.csv" in err and "Traceback" not in err


def test_missing_motion_table(tmp_path, capsys):
    code, err = _run(tmp_path, capsys, base="prescribed",
                     motion='motion = { kind = "table", file = "absent.csv" }')
    assert code == 2
    assert "base.motion.file" in err and "absent.csv" in err


# --------------------------------------------------------------------------- motion tables
SECRET = "s3cr3t-content"  # must never be echoed back


@pytest.mark.parametrize("content, where", [
    (b"", "empty"),
    (b"time_s,x_m,y_m\n", "data row"),
    (b"time_s,x_m,y_m\n0,0,0\n1,0\n", "line 3"),
    (b"time_s,x_m,y_m\n0,0,0\n1,0,\xff\xfe\n", "not UTF-8"),
    (b"time_s,x_m,y_m\n0,0,0\n1,nan,0\n", "line 3, column x_m"),
    (f"time_s,x_m,y_m\n0,0,0\n1,{SECRET},0\n".encode(), "line 3, column x_m"),
    (f"time_s,{SECRET},y_m\n0,0,0\n1,1,0\n".encode(), "line 1"),
])
def test_bad_motion_table(tmp_path, capsys, content, where):
    (tmp_path / "m.csv").write_bytes(content)
    code, err = _run(tmp_path, capsys, base="prescribed",
                     motion='motion = { kind = "table", file = "m.csv" }')
    assert code == 2, err
    assert "base.motion.file" in err and "m.csv" in err and where in err
    assert SECRET not in err and "Traceback" not in err


# --------------------------------------------------------------------------- initial state files
def _result_file(path, n_nodes=21, length=10.0, attrs=None, **changes):
    """A minimal result file: a straight vertical tether of ``length`` at rest."""
    import numpy as np
    import xarray as xr

    from tetherdyn.scenarios.loader import scenario_to_toml

    z = np.linspace(0.0, length, n_nodes)
    pos = np.zeros((2, n_nodes, 3))
    pos[:, :, 2] = z
    data = {"position": (("time", "node", "xyz"), pos), "velocity": (("time", "node", "xyz"), np.zeros_like(pos))}  # noqa: E501
    data.update(changes)
    ds = xr.Dataset({k: v for k, v in data.items() if v is not None}, coords={"xyz": ["x", "y", "z"]})
    base = load_scenario("lab-balloon", {"tether.length": length})
    ds.attrs.update({"scenario_toml": scenario_to_toml(base), **(attrs or {})})
    ds.to_netcdf(path)
    return path


def _initial(tmp_path, capsys, maker):
    f = tmp_path / "start.nc"
    maker(f)
    code = main(["run", "lab-balloon", "--set", "tether.length=10.0", "--set", f'simulation.initial="from {f}"',  # noqa: E501
                 "--out", str(tmp_path / "out.nc"), "--no-progress", "--duration", "0.01"])
    return code, capsys.readouterr().err


def _nan_positions(path):
    import numpy as np

    pos = np.zeros((1, 21, 3))
    pos[0, 5, 1] = np.nan
    _result_file(path, position=(("time", "node", "xyz"), pos), velocity=(("time", "node", "xyz"), np.zeros_like(pos)))  # noqa: E501


def _truncated(path):
    _result_file(path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


@pytest.mark.parametrize("maker, expected", [
    (lambda p: p.write_bytes(b""), "not a readable netCDF"),
    (_truncated, "netCDF"),
    (lambda p: p.write_text(f"{SECRET}\n"), "not a readable netCDF"),
    (lambda p: _result_file(p, velocity=None), "'velocity'"),
    (lambda p: _result_file(p, position=(("time", "node", "xyz"), __import__("numpy").zeros((0, 21, 3))),
                            velocity=(("time", "node", "xyz"), __import__("numpy").zeros((0, 21, 3)))), "no sample"),  # noqa: E501
    (_nan_positions, "node 5"),
    (lambda p: _result_file(p, length=20.0), "another scenario"),
])
def test_bad_initial_file(tmp_path, capsys, maker, expected):
    code, err = _initial(tmp_path, capsys, maker)
    assert code == 2, err
    assert "simulation.initial" in err and "start.nc" in err and expected in err
    assert SECRET not in err and "Traceback" not in err
    assert not (tmp_path / "out.nc").exists()


# --------------------------------------------------------------------------- gain and weights files
def test_missing_gain_file_is_reported_under_its_key(tmp_path):
    with pytest.raises(ScenarioError) as info:
        load_scenario("vhatb-ship", {"control.gain_file": str(tmp_path / "K.nc")})
    assert "control.gain_file" in str(info.value) and "base.motion" not in str(info.value)


def test_gain_file_missing_a_variable(tmp_path):
    import numpy as np
    import xarray as xr

    from tetherdyn.control.design_io import FILE_KIND, load_design

    path = tmp_path / "K.nc"
    xr.Dataset({"S": (("state", "state_in"), np.eye(2))}, attrs={"kind": FILE_KIND}).to_netcdf(path)
    with pytest.raises(ScenarioError) as info:
        load_design(path)
    assert "'K'" in str(info.value) and "K.nc" in str(info.value)


@pytest.mark.parametrize("text, expected", [
    ("altitude = -1.0\n", "altitude = -1.0: must be >= 1e-06"),
    ("[control.weights]\nstress = \"big\"\n", "stress = 'big': must be a number"),
    ("colour = 1\n", "colour: unknown key"),
    ("altitude = = 1\n", "TOML syntax error"),
])
def test_bad_weights_file(tmp_path, capsys, text, expected):
    path = tmp_path / "w.toml"
    path.write_text(text)
    code = main(["control", "vhatb-ship", "--weights", str(path), "--out", str(tmp_path / "K.nc")])
    err = capsys.readouterr().err
    assert code == 2 and expected in err and "w.toml" in err
    assert "validation error" not in err and "pydantic" not in err and "Traceback" not in err
