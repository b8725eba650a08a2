"""Sweeps that run: local cluster against a real `dask scheduler` + two `dask worker`
processes (bit for bit), resume, failed runs kept, the reused start equal to simulate(), and
Ctrl-C ending the workers."""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest
import xarray as xr

from tetherdyn.control.run_scenario import run
from tetherdyn.scenarios.loader import load_scenario
from tetherdyn.sweep import design, spec
from tetherdyn.sweep.execute import ClusterOptions, run_sweep, run_task
from tetherdyn.sweep.reuse import simulate_reusing
from tetherdyn.sweep.store import Store

BIN = Path(sys.executable).parent
CHAIN = {"tether.elements": 6, "simulation.duration": 3.0, "simulation.output_interval": 0.05}


def chain_tasks():
    points = design.grid([spec.parse_vary("environment.gusts[0].duration=0.5,1.0,1.7"),
                          spec.parse_vary("environment.gusts[0].axis=x,y")])
    return spec.resolve(spec.SweepSpec("hanging-chain", points, CHAIN))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_workers(address: str, n: int, timeout: float = 120.0) -> None:
    from distributed import Client

    with Client(address, timeout="60s") as client:
        client.wait_for_workers(n, timeout=timeout)


@pytest.fixture
def dask_cluster(tmp_path):
    """A `dask scheduler` and two `dask worker` processes (one thread each) on free ports."""
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    log = open(tmp_path / "dask.log", "w")
    procs = [subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--dashboard-address", ":0", "--no-show"], stdout=log, stderr=log, env=env)]
    try:
        for _ in range(2):
            procs.append(subprocess.Popen([str(BIN / "dask"), "worker", address, "--nthreads", "1",
                                           "--nworkers", "1", "--no-dashboard",
                                           "--local-directory", str(tmp_path / "dask-worker")],
                                          stdout=log, stderr=log, env=env))
        wait_for_workers(address, 2)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        log.close()


@pytest.mark.slow  # two clusters started and stopped: ~1-2 min on 2 busy cores
def test_local_and_remote_cluster_give_the_same_results_bit_for_bit_and_resume(tmp_path, dask_cluster):
    tasks = chain_tasks()
    local, remote = Store(tmp_path / "local"), Store(tmp_path / "remote")
    records, ran = run_sweep(tasks, local, ClusterOptions(workers=2), progress=False)
    assert ran == len(tasks) and all(r.status == "completed" for r in records)
    local.write_outputs(records)
    remote_records, _ = run_sweep(tasks, remote, ClusterOptions(scheduler=dask_cluster), progress=False)
    remote.write_outputs(remote_records)
    a = xr.load_dataset(local.folder / "sweep.nc")
    b = xr.load_dataset(remote.folder / "sweep.nc")
    assert a.sizes == {"run": 6, "time": 61}
    for name in ("altitude_deviation", "stress_increase", "stress_increase_Pa", "altitude_deviation_m"):
        np.testing.assert_array_equal(a[name].values, b[name].values)
    assert np.all(a["stress_increase_Pa"].values > 0)
    assert list(a["environment.gusts[0].axis"].values) == ["x", "y"] * 3
    assert (local.folder / "metrics.csv").read_text().splitlines()[0].startswith(
        "run_id,status,environment.gusts[0].duration,environment.gusts[0].axis,altitude_deviation_m")
    # resume: nothing is run again; a lost run is run alone
    again, ran = run_sweep(tasks, local, ClusterOptions(workers=1), progress=False)
    assert ran == 0 and [r.metrics for r in again] == [r.metrics for r in records]
    local.path(tasks[3].run_id).unlink()
    _, ran = run_sweep(tasks, local, ClusterOptions(scheduler=dask_cluster), progress=False)
    assert ran == 1
    assert not list(tmp_path.glob("**/*.tmp"))


def test_a_failed_run_is_stored_with_its_message_and_what_was_computed(tmp_path):
    tearing = [{"shape": "step", "axis": "x", "amplitude": 300.0, "start": 0.1, "duration": 0.2}]
    tasks = spec.resolve(spec.SweepSpec("lab-balloon", [{"environment.gusts": tearing}],
                                        {"simulation.duration": 0.5}))
    record = run_task(tasks[0])
    assert record.status == "failed" and "strain" in record.message
    assert 0 < record.time[-1] < 0.3 and np.isfinite(record.metrics["stress_increase_Pa"])
    store = Store(tmp_path)
    store.save(record)
    assert store.finished(record.run_id).message == record.message  # kept; not run again


@pytest.mark.parametrize("closed", [False, pytest.param(True, marks=pytest.mark.slow)])
def test_the_reused_start_gives_simulate_bit_for_bit(closed):
    def scenario(T):
        gust = {"shape": "one-minus-cosine", "axis": "y", "amplitude": 5.0, "start": 20.0, "duration": T}
        return load_scenario("vhatb-ship", {"tether.elements": 5, "simulation.duration": 120.0,
                                            "control.enabled": closed, "environment.gusts": [gust]})

    for T in (22.0, 40.0):  # the second reuses the first's start (and design)
        a, b = run(scenario(T)).dataset, simulate_reusing(scenario(T)).dataset
        for name in ("position", "velocity", "max_longitudinal_stress", "tension"):
            np.testing.assert_array_equal(a[name].values, b[name].values)
        if closed:
            np.testing.assert_array_equal(a["thrust"].values, b["thrust"].values)


def test_turbulence_seeds_share_the_start_and_give_simulate_bit_for_bit():
    """A Monte Carlo over seeds solves the steady state once: the seeds share the start key,
    and the run reusing the first seed's start is simulate()'s."""
    from tetherdyn.sweep.reuse import start_key  # noqa: PLC0415

    def scenario(seed):
        return load_scenario("vhatb", {"tether.elements": 5, "simulation.duration": 30.0,
                                       "environment.gusts": [], "environment.turbulence.seed": seed})

    assert start_key(scenario(0)) == start_key(scenario(1)) != start_key(
        load_scenario("vhatb", {"tether.elements": 6, "environment.turbulence.seed": 1}))
    simulate_reusing(scenario(0))
    a, b = run(scenario(1)).dataset, simulate_reusing(scenario(1)).dataset
    for name in ("position", "velocity", "max_longitudinal_stress", "tension"):
        np.testing.assert_array_equal(a[name].values, b[name].values)


@pytest.mark.slow  # a local cluster started, busy, then interrupted
def test_ctrl_c_stops_the_sweep_and_its_workers_and_keeps_finished_runs(tmp_path):
    out = tmp_path / "out"
    cmd = [str(BIN / "tetherdyn"), "sweep", "hanging-chain", "--set", "tether.elements=20",
           "--set", "simulation.duration=400.0", "--vary", "environment.gusts[0].duration=" +
           ",".join(f"{0.5 + 0.1 * i:.1f}" for i in range(12)), "--out", str(out), "--workers", "2"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and len(psutil.Process(proc.pid).children(recursive=True)) < 2:
            time.sleep(0.5)
        time.sleep(8.0)  # the workers are busy with runs
        workers = psutil.Process(proc.pid).children(recursive=True)
        assert len(workers) >= 2
        os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
        started = time.monotonic()
        _, err = proc.communicate(timeout=60)
        stopped = time.monotonic() - started
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, err
    assert "the same command resumes" in err and "Traceback" not in err
    gone, alive = psutil.wait_procs(workers, timeout=10)
    assert not alive, f"workers left running {stopped:.1f} s after Ctrl-C"
    assert not list(out.glob("**/*.tmp"))
    finished = list((out / "runs").glob("*.npz")) if (out / "runs").exists() else []
    assert all(Store(out).finished(p.stem) is not None for p in finished)
