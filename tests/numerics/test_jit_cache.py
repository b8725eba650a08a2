"""The numba cache check, the compile notice and the compile time kept out of the
real-time factor (tetherdyn.jit_cache, issue 16 target 2)."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest
from numba import njit

from tetherdyn import load_scenario, simulate
from tetherdyn.jit_cache import RUN_KERNELS, Stopwatch, cold_kernels, compile_notice


def _cold_env(tmp_path) -> dict:
    return {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}


def test_empty_cache_is_found_cold(tmp_path):
    """With an empty cache folder every main kernel is cold, and the notice says so
    with an estimate; nothing is compiled to find out (only imports)."""
    code = ("from tetherdyn.jit_cache import RUN_KERNELS, compile_notice; "
            "print(compile_notice(RUN_KERNELS))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=_cold_env(tmp_path), timeout=120, check=True).stdout
    assert f"{len(RUN_KERNELS)} of {len(RUN_KERNELS)} not in the cache" in out
    assert "about" in out and " s " in out


def test_kernels_in_use_are_not_cold():
    """After a run in this process its kernels are loaded: no notice."""
    simulate(load_scenario("vhatb", {"simulation.duration": 1.0, "tether.elements": 4}))
    assert cold_kernels(RUN_KERNELS) == []
    assert compile_notice(RUN_KERNELS) is None


def test_stopwatch_keeps_compilation_apart():
    """A function compiled inside the stopwatch's span counts as compile time, not wall."""

    @njit  # a new function: compiled here, never cached
    def square_sum(n):
        s = 0.0
        for i in range(n):
            s += i * i
        return s

    watch = Stopwatch.start()
    assert square_sum(10) == 285.0
    wall, compiled = watch.split()
    assert compiled > 0.0 and wall >= 0.0
    assert Stopwatch.start().split()[1] == 0.0  # nothing compiled since


def test_summary_reports_compile_time_and_rtf_without_it():
    result = simulate(load_scenario("vhatb", {"simulation.duration": 2.0, "tether.elements": 4}))
    s = result.summary
    assert s["compile_s"] >= 0.0
    assert s["real_time_factor"] == pytest.approx(s["simulated_s"] / s["wall_time_s"])


@pytest.mark.slow
def test_cold_run_says_it_compiles_and_rtf_excludes_it(tmp_path):
    """A first run with an empty cache prints the notice before the progress bar, and its
    summary gives the compile time apart: rtf = simulated / (wall without compiling)."""
    import json

    proc = subprocess.run([sys.executable, "-m", "tetherdyn.cli", "run", "vhatb", "--duration", "10",
                           "--json", "--out", str(tmp_path / "v.nc")], capture_output=True, text=True,
                          env=_cold_env(tmp_path), timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.startswith("tetherdyn: compiling the numba kernels")
    summary = json.loads(proc.stdout)["summary"]
    assert summary["compile_s"] > 0.0
    assert summary["real_time_factor"] == pytest.approx(summary["simulated_s"] / summary["wall_time_s"])


def test_cache_folder_is_keyed_by_every_kernel_module(tmp_path):
    """The cache folder changes when any module that defines kernels changes (numba alone
    would keep a caller's stale code after an edit of an inlined callee's file), and not
    when a module without kernels does."""
    from tetherdyn.kernel_cache import cache_key, kernel_sources

    (tmp_path / "physics").mkdir()
    callee = tmp_path / "physics" / "balloon.py"
    callee.write_text("from numba import njit\n\n@njit\ndef drag(u):\n    return u * u\n")
    plain = tmp_path / "cli.py"
    plain.write_text("def main():\n    return 0\n")
    assert kernel_sources(tmp_path) == [callee]
    key = cache_key(tmp_path)
    plain.write_text("def main():\n    return 1\n")
    assert cache_key(tmp_path) == key
    callee.write_text(callee.read_text().replace("u * u", "u * abs(u)"))
    assert cache_key(tmp_path) != key


def test_the_package_points_numba_at_the_keyed_folder(tmp_path):
    """Importing tetherdyn sets numba's cache folder to the keyed one, under a user's
    NUMBA_CACHE_DIR when given."""
    code = ("import tetherdyn.physics.tether, numba.core.config as c; "
            "from tetherdyn.kernel_cache import cache_key; print(c.CACHE_DIR); print(cache_key())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=_cold_env(tmp_path), timeout=120, check=True).stdout.split()
    assert out[0] == str(tmp_path / "numba-cache" / f"tetherdyn-{out[1]}")


def test_a_child_process_finds_its_parents_kernels(tmp_path, monkeypatch):
    """A process started from one that imported tetherdyn (a CLI subprocess, a worker)
    inherits the keyed NUMBA_CACHE_DIR and must use that same folder, not a new one nested
    in it (which would compile every kernel again); another checkout's key sits beside it."""
    from tetherdyn.kernel_cache import cache_key, keyed_cache_dir

    code = "import tetherdyn, os; print(os.environ['NUMBA_CACHE_DIR'])"
    env = _cold_env(tmp_path)
    parent = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            env=env, timeout=120, check=True).stdout.strip()
    child = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env={**env, "NUMBA_CACHE_DIR": parent}, timeout=120,
                           check=True).stdout.strip()
    assert child == parent == str(tmp_path / "numba-cache" / f"tetherdyn-{cache_key()}")
    other = tmp_path / "other" / "physics"
    other.mkdir(parents=True)
    (other / "drag.py").write_text("from numba import njit\n\n@njit\ndef f(u):\n    return u\n")
    monkeypatch.setenv("NUMBA_CACHE_DIR", parent)
    assert keyed_cache_dir(other.parent) == tmp_path / "numba-cache" / f"tetherdyn-{cache_key(other.parent)}"
