"""Results dataset: layout, derived variables, netCDF round trip, atomic writes."""
from __future__ import annotations

import json
import os

import numpy as np
import pytest
import xarray as xr

from tetherdyn.io import build_dataset, netcdf, read_dataset, write_dataset, write_json_atomic

SCENARIO_TOML = '''name = "test – 2 km"
[tether]
length = 2000.0   # m
note = "quotes \\" and unicode µ"
'''


def make_arrays(nt=5, n_el=4, seed=0):
    rng = np.random.default_rng(seed)
    n_nodes = n_el + 1
    return dict(
        time=np.linspace(0.0, 2.0, nt),
        position=rng.normal(size=(nt, n_nodes, 3)),
        velocity=rng.normal(size=(nt, n_nodes, 3)),
        tension=rng.uniform(1e3, 2e3, size=(nt, n_el)),
        axial_stress=rng.uniform(1e6, 2e6, size=(nt, n_el)),
        # signed on purpose: the longitudinal stress uses |bending stress|
        bending_stress=rng.normal(scale=5e5, size=(nt, n_nodes)),
        base_force=rng.normal(size=(nt, 3)),
        wind=rng.normal(size=(nt, n_nodes, 3)),
        balloon_position=rng.normal(size=(nt, 3)),
    )


def make_dataset(arrays=None, **overrides):
    kwargs = dict(
        arrays if arrays is not None else make_arrays(),
        scenario_name="test",
        scenario_toml=SCENARIO_TOML,
        solver_stats={"nfev": 120, "rtol": 1e-8, "method": "Radau", "success": True,
                      "jac": {"nje": 7}},
        package_version="0.1.0",
    )
    kwargs.update(overrides)
    return build_dataset(**kwargs)


def test_layout_coordinates_and_attrs():
    a = make_arrays()
    ds = make_dataset(a, message="ok")
    assert ds["node"].values.tolist() == [0, 1, 2, 3, 4]
    assert ds["element"].values.tolist() == [1, 2, 3, 4]
    assert ds["xyz"].values.tolist() == ["x", "y", "z"]
    assert ds["position"].dims == ("time", "node", "xyz")
    assert ds["tension"].dims == ("time", "element")
    assert ds["bending_stress"].dims == ("time", "node")
    for name in list(ds.data_vars) + list(ds.coords):
        assert "units" in ds[name].attrs, name
        assert "long_name" in ds[name].attrs, name
    assert ds["position"].attrs["units"] == "m"
    assert ds["velocity"].attrs["units"] == "m/s"
    assert ds["tension"].attrs["units"] == "N"
    assert ds["max_longitudinal_stress"].attrs["units"] == "Pa"
    assert ds.attrs["status"] == "completed"
    assert ds.attrs["solver_success"] == 1 and not isinstance(ds.attrs["solver_success"], bool)
    assert ds.attrs["solver_jac_nje"] == 7
    assert ds.attrs["solver_method"] == "Radau"
    assert ds.attrs["created"].endswith("+00:00")


def test_derived_variables_match_their_definitions():
    a = make_arrays(nt=6, n_el=5, seed=3)
    ds = make_dataset(a)
    nt, n_el = a["tension"].shape
    np.testing.assert_array_equal(ds["balloon_altitude"], a["balloon_position"][:, 2])
    np.testing.assert_array_equal(ds["top_tension"], a["tension"][:, n_el - 1])
    np.testing.assert_array_equal(ds["base_tension"], a["tension"][:, 0])
    for i in range(nt):
        assert ds["max_axial_stress"][i] == max(a["axial_stress"][i])
        # element j (1..N) joins nodes j-1 and j
        per_element = [
            a["axial_stress"][i, j - 1]
            + max(abs(a["bending_stress"][i, j - 1]), abs(a["bending_stress"][i, j]))
            for j in range(1, n_el + 1)
        ]
        assert ds["max_longitudinal_stress"][i] == pytest.approx(max(per_element), rel=1e-15)
    # labels are the physical element / node numbers
    assert ds["tension"].sel(element=1).values.tolist() == a["tension"][:, 0].tolist()


def test_round_trip(tmp_path):
    ds = make_dataset(extra_vars={"mode_freq": (("mode",), np.array([0.1, 0.2]),
                                                {"units": "Hz", "long_name": "frequency"})},
                      extra_attrs={"n_elements": 4, "run_id": "abc", "gust": True})
    path = write_dataset(ds, tmp_path / "deep" / "dir" / "run.nc")
    assert path == tmp_path / "deep" / "dir" / "run.nc" and path.is_file()
    back = read_dataset(path)
    assert set(back.data_vars) == set(ds.data_vars)
    for name in list(ds.data_vars) + list(ds.coords):
        np.testing.assert_array_equal(back[name].values, ds[name].values, err_msg=name)
        assert back[name].dims == ds[name].dims
        for key in ("units", "long_name", "description"):
            assert back[name].attrs.get(key) == ds[name].attrs.get(key), (name, key)
    assert back["time"].dtype == np.float64
    assert back["xyz"].values.tolist() == ["x", "y", "z"]
    for key, value in ds.attrs.items():
        assert back.attrs[key] == value, key
    assert back.attrs["scenario_toml"] == SCENARIO_TOML
    assert back.attrs["gust"] == 1 and back.attrs["n_elements"] == 4


def test_read_loads_into_memory_and_closes(tmp_path):
    path = write_dataset(make_dataset(), tmp_path / "run.nc")
    back = read_dataset(path)
    path.unlink()
    assert np.isfinite(back["position"].values).all()
    # the target can be rewritten while the loaded dataset is alive
    write_dataset(back, path)
    xr.testing.assert_identical(read_dataset(path), back)


def test_read_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="missing.nc"):
        read_dataset(tmp_path / "missing.nc")


def _failing_write(ds, path):
    with open(path, "wb") as fh:  # a partial file, then the write fails
        fh.write(b"CDF\x01 partial")
    raise RuntimeError("disk full")


@pytest.mark.parametrize("old_file", [False, True])
def test_write_is_atomic(tmp_path, monkeypatch, old_file):
    target = tmp_path / "run.nc"
    if old_file:
        target.write_bytes(b"old results")
    monkeypatch.setattr(netcdf, "write", _failing_write)
    with pytest.raises(RuntimeError, match="disk full"):
        write_dataset(make_dataset(), target)
    assert os.listdir(tmp_path) == (["run.nc"] if old_file else [])
    if old_file:
        assert target.read_bytes() == b"old results"


def test_write_interrupted_at_rename_leaves_old_file(tmp_path, monkeypatch):
    target = tmp_path / "run.nc"
    target.write_bytes(b"old results")

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_dataset(make_dataset(), target)
    assert os.listdir(tmp_path) == ["run.nc"]
    assert target.read_bytes() == b"old results"


def test_single_sample(tmp_path):
    a = make_arrays(nt=1)
    ds = make_dataset(a, status="interrupted", message="stopped at t = 0 s")
    back = read_dataset(write_dataset(ds, tmp_path / "one.nc"))
    assert back.sizes["time"] == 1
    assert back["max_axial_stress"].shape == (1,)
    assert back["top_tension"].item() == a["tension"][0, -1]
    assert back.attrs["status"] == "interrupted"


def test_no_balloon_and_no_bending(tmp_path):
    a = make_arrays()
    a["balloon_position"] = None
    a["bending_stress"] = None
    ds = make_dataset(a)
    assert "balloon_position" not in ds and "balloon_altitude" not in ds
    assert "bending_stress" not in ds
    np.testing.assert_array_equal(ds["max_longitudinal_stress"], ds["max_axial_stress"])
    back = read_dataset(write_dataset(ds, tmp_path / "chain.nc"))
    assert "balloon_altitude" not in back


@pytest.mark.parametrize("name, shape", [
    ("tension", (5, 5)), ("velocity", (5, 5, 2)), ("bending_stress", (5, 4)),
    ("balloon_position", (4, 3)), ("time", (5, 1)),
])
def test_bad_shape_names_the_argument(name, shape):
    a = make_arrays()
    a[name] = np.zeros(shape)
    with pytest.raises(ValueError, match=name):
        make_dataset(a)


def test_bad_arguments():
    with pytest.raises(ValueError, match="status"):
        make_dataset(status="done")
    with pytest.raises(ValueError, match="tension"):
        make_dataset(extra_vars={"tension": (("time",), np.zeros(5), {})})
    with pytest.raises(ValueError, match="scenario_toml"):
        make_dataset(extra_attrs={"scenario_toml": ""})
    with pytest.raises(TypeError, match="solver_events"):
        make_dataset(solver_stats={"events": [1, 2]})


def test_write_json_atomic(tmp_path, monkeypatch):
    obj = {"n": np.int64(3), "x": np.float32(0.5), "ok": np.bool_(True),
           "v": np.array([[1.0, np.nan], [np.inf, 2.0]]), "t": (1, 2), "p": tmp_path / "a"}
    path = write_json_atomic(obj, tmp_path / "out" / "summary.json")
    assert json.loads(path.read_text()) == {
        "n": 3, "x": 0.5, "ok": True, "v": [[1.0, None], [None, 2.0]], "t": [1, 2],
        "p": str(tmp_path / "a")}

    def interrupted(*args):
        raise OSError("no")

    monkeypatch.setattr(os, "replace", interrupted)
    with pytest.raises(OSError):
        write_json_atomic({"new": 1}, path)
    assert json.loads(path.read_text())["n"] == 3
    assert os.listdir(path.parent) == ["summary.json"]


KILLED_WRITER = """
import sys, time
import xarray as xr
from tetherdyn.io import netcdf, results

def slow(ds, path):
    with open(path, "wb") as fh:  # a big partial file, then the process is killed
        fh.write(b"CDF" + bytes(10 ** 6))
    print("writing", flush=True)
    time.sleep(600)

netcdf.write = slow
results.write_dataset(xr.Dataset(), sys.argv[1])
"""


def _hidden(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_temp_file_of_a_killed_write_is_removed_by_the_next_write(tmp_path):
    """A real SIGKILL during a write leaves its temporary file; the next write into the
    folder removes it (its process is gone) and keeps a live writer's."""
    import signal
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-c", KILLED_WRITER, str(tmp_path / "big.nc")],
                            stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "writing"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=60)
    finally:
        proc.kill()
    left = _hidden(tmp_path)
    assert len(left) == 1 and "big.nc" in left[0] and str(proc.pid) in left[0]
    live = tmp_path / f".other.nc.tetherdyn-partial-{os.getpid()}-0123abcd"
    live.write_bytes(b"being written by this process")
    write_dataset(make_dataset(), tmp_path / "next.nc")
    assert _hidden(tmp_path) == [live.name]
    assert not (tmp_path / "big.nc").exists()


def test_netcdf_write_matches_to_netcdf(tmp_path):
    """tetherdyn's writer (xarray's netCDF4 store, dask hidden) gives the file that
    ``Dataset.to_netcdf`` gives: the same variables, attributes and encodings on reading."""
    ds = make_dataset(extra_vars={"flag": (("time",), np.arange(5) % 2 == 0, {})},
                      extra_attrs={"n_elements": 4, "gust": True})
    ds.to_netcdf(tmp_path / "xarray.nc", engine="netcdf4")
    write_dataset(ds, tmp_path / "ours.nc")
    theirs, ours = (read_dataset(tmp_path / name) for name in ("xarray.nc", "ours.nc"))
    xr.testing.assert_identical(ours, theirs)
    for name in ours.variables:
        assert ({k: repr(v) for k, v in ours[name].encoding.items() if k != "source"}  # NaN fill
                == {k: repr(v) for k, v in theirs[name].encoding.items() if k != "source"}), name


def test_read_and_write_do_not_load_dask(tmp_path):
    """A process that writes and reads a result does not import dask.array or distributed
    (about 1 s of start-up), and can still import dask.array afterwards."""
    import subprocess
    import sys

    pytest.importorskip("dask.array")
    script = """
import sys
import numpy as np, xarray as xr
from tetherdyn.io import read_dataset, write_dataset
ds = xr.Dataset({"a": (("time",), np.arange(3.0))}, coords={"time": np.arange(3.0)})
write_dataset(ds, sys.argv[1])
back = read_dataset(sys.argv[1])
assert float(back["a"].sum()) == 3.0
print(sorted(m for m in ("dask.array", "distributed") if sys.modules.get(m) is not None))
import dask.array
from xarray.namedarray.pycompat import array_type
print(array_type("dask") == (dask.array.Array,))
"""
    out = subprocess.run([sys.executable, "-c", script, str(tmp_path / "r.nc")], capture_output=True,
                         text=True, check=True).stdout.split("\n")
    assert out[0] == "[]" and out[1] == "True", out
